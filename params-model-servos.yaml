# The hand model's own position servos (kp 1 N·m/rad, no integral term) in place of Shadow
# Robot's simulated joint controllers: overrides on top of params.yaml that reproduce the
# reports of before the default moved to Shadow's controllers (graspwgan.sim.servos,
# docs/simulation.md "Finger gains").
# Run it as an experiment: eval "dvc exp run -n model-servos $(graspwgan exp-args params-model-servos.yaml)".
hand:
  noslip_iterations: 0  # no noslip post-solver, as then
  servos: model
planner:
  profile_servos: model    # the planner's grip profiles closed under the same servos
gpd:
  profile_servos: model
model:
  type_from: latent      # the generator's softmax picks the type (no type head then)
  grasp_points:            # where the planner's grasps close under these servos (params.yaml)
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
