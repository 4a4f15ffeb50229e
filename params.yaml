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
  fovy_deg: 30.0
  width: 32
  height: 32
  near: 0.05           # m along the ray; closer hits read `near`
  far: 1.0             # m along the ray; misses read `far`

augment:               # stage augment@<dataset>
  primitives:
    rotations: 16      # paper: 16, uniform over [-pi, pi)
    rows_per_shard: 20000

label:                 # stage label@<dataset>
  primitives:
    top_k: 2           # paper: the 2 best-ranked planner grasps per object

fitting:               # superquadric fit from the depth image ("Baseline with fitting")
  table_margin: 0.004  # m: back-projected points below this height are the table
  min_points: 8        # fewer object points than this: no fit
  size_bounds: [0.005, 0.15]  # m, half-sizes a1..a3
  eps_bounds: [0.1, 1.9]      # shape exponents eps1, eps2
  box_eps2_max: 0.5    # cross-section exponent below this: square (box)
  sphere_eps1_min: 0.6 # vertical exponent above this (round profile) ...
  sphere_aspect_max: 1.3  # ... and height/width within this ratio: sphere
  robust_scale: 0.002  # soft-L1 scale of the inside-outside residual
