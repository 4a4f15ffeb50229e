# Shadow Robot's simulated joint controllers in place of the hand model's position servos:
# overrides on top of params.yaml (graspwgan.sim.servos, docs/simulation.md "Finger gains").
# Run it as an experiment: eval "dvc exp run -n shadow-servos $(graspwgan exp-args params-shadow-servos.yaml)".
hand:
  servos: shadow
planner:
  profile_servos: shadow   # the planner's grip profiles closed under the same servos
gpd:
  profile_servos: shadow
