# Default profile: the whole DAG on 2 CPU cores in minutes.
# Paper scale: `dvc exp run --set-param` with params-paper.yaml values, see README.

primitives:            # stage prep_primitives
  seed: 0
  n_train: 150         # paper: 6608
  n_test_per_shape: 20 # paper: 1000
  box_edge: [0.03, 0.12]          # m, each edge drawn independently
  cylinder_diameter: [0.03, 0.10] # m
  cylinder_height: [0.04, 0.18]   # m
  sphere_diameter: [0.04, 0.11]   # m
  density: 400.0       # kg/m^3
  friction: 1.0        # sliding friction of object and table

camera:                # depth rendering, shared by augment and every stage that sees images
  pos: [0.0, -0.40, 0.45]   # m, world frame
  lookat: [0.0, 0.0, 0.05]  # m
  fovy_deg: 40.0
  width: 32
  height: 32
  near: 0.05           # m along the ray; closer hits read `near`
  far: 1.0             # m along the ray; misses read `far`

augment:               # stage augment@<dataset>
  primitives:
    rotations: 16      # paper: 16, uniform over [-pi, pi)
    rows_per_shard: 20000
