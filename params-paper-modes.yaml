# The default's recipe at the paper's training size: overrides on top of params.yaml.
# 6,608 training primitives labelled with modes (the default's label sets: every candidate
# simulated, 49,036 trials), 16 rotations (436,432 rows); the test split stays the default's
# 600 objects so that Table 1 pairs with the default's. Training keeps the paper-scale profile's
# compute: 34 epochs at batch 128 are the generator steps of its 120 epochs over 123,360 rows.
# Run it as an experiment (1 h 27 min on 2 CPU cores; docs/gan.md, reports/paper_modes/):
# `eval "dvc exp run -n paper-modes $(graspwgan exp-args params-paper-modes.yaml)"`.
prep_primitives:
  n_train: 6608
train_success:
  max_objects: 600     # the ranker's samples: 8 of each of 600 objects, as by default
train:
  primitives:
    epochs: 34
    batch_size: 128
