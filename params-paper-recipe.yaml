# The paper's recipe (Patzelt et al. 2019), as overrides on top of params.yaml: the networks see
# grasps in the world frame, the generator loss is the WGAN-GP loss alone, the YCB GAN is trained
# fresh on the GPD-style labels alone, and rotation augmentation uses the same evenly spaced yaws
# for every object. Combine with params-paper.yaml for the paper's sizes too.
# Run it as an experiment: `eval "dvc exp run -n paper-recipe $(graspwgan exp-args params-paper-recipe.yaml)"`.
label_primitives:      # the planner's 2 best-ranked grasps that hold
  top_k: 2
  selection: rank
label_ycb:
  planned_top_k: 0
augment:
  primitives:
    phase: zero
  ycb:
    phase: zero
train:
  primitives:
    epochs: 160        # the generator steps of the default's 45 epochs over its 3.5x more labels
    frame: world
    symmetry: none
    best_of_many_weight: 0.0
    nearest_label_weight: 0.0
    type_mix_weight: 0.0
    lr_decay: none
    ema_decay: 0.0
    init_from: ""
    survival_head: false # no type head (model.type_from: latent) to weigh
  ycb:
    frame: world
    symmetry: none
    best_of_many_weight: 0.0
    nearest_label_weight: 0.0
    type_mix_weight: 0.0
    lr_decay: none
    ema_decay: 0.0
    init_from: ""
sampling:
  latents: uniform       # an image's latents drawn independently
model:
  type_from: latent      # the generator's softmax picks the type (no type head then)
  # the networks place the palm origin itself, not a grasp point of each type's fingers
  grasp_points: [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
