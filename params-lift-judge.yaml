# The earlier judge and physics (before the firm-grasp judge): reproduces the numbers of
# reports/ before that change. Apply with `graspwgan exp-args params-lift-judge.yaml`, e.g.
#   eval "dvc exp run -n lift-judge $(graspwgan exp-args params-lift-judge.yaml)"
# Success was: the object rose 5 cm during a 10 cm lift and touches any hand geom at the end.
hand:
  noslip_iterations: 0  # no noslip post-solver, as then
  friction: 1.0        # hand geoms' own value; with priority 0 MuJoCo takes the larger of two
  priority: 0
  servos: model        # the hand model's position servos, as then (params-model-servos.yaml)
simulation:
  judge: lift
  approach_distance: 0.0   # hand placed at the grasp pose
  motion: linear
  hold_time: 0.4
  disturbance: false
planner:               # the planner of that time: top and side power wraps placed as then, power last
  power_top: true
  power_side_center: [-0.02, 0.06]
  power_side_gap: 0.035
  power_side_depth_max: 1.0
  power_side_top_max: 1.0  # every side wrap at half the object's height
  width_max: [0.06, 0.08, 0.09, 0.12]
  width_pref: [0.03, 0.05, 0.07, 0.08]
  type_prior: [0.1, 0.3, 0.2, -0.3]
  profile_servos: model
gpd:
  profile_servos: model
prep_primitives:
  density: 400.0
prep_ycb:
  masses: density
  density: 400.0
model:
  type_from: latent      # the generator's softmax picks the type (no type head then)
  grasp_points:          # as then: where the planner's grasps closed under the model's servos
    - [0.041, -0.072, 0.117]
    - [0.039, -0.077, 0.123]
    - [0.034, -0.081, 0.127]
    - [-0.040, -0.047, 0.060]
train:                 # no type-mix term then (docs/gan.md)
  primitives:
    type_mix_weight: 0
    survival_head: false # no type head to weigh then
  ycb:
    type_mix_weight: 0
train_success:
  target: firm         # the success ranker learned protocol 1's outcome then
