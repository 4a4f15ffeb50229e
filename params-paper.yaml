# Paper-scale profile (Patzelt et al. 2019): overrides on top of params.yaml.
# Run it as an experiment: `make paper` (= eval "dvc exp run -n paper $(graspwgan exp-args params-paper.yaml)").
prep_primitives:
  n_train: 6608
  n_test_per_shape: 1000
label_primitives:      # the paper's 2 grasps per object: the first two that hold, in the
  top_k: 2             # planner's order (modes would simulate every candidate: ~48k trials)
  selection: rank
train_success:
  max_objects: 600     # the ranker's samples: 8 of each of 600 objects, as by default
augment:
  primitives:
    rotations: 16
train:
  primitives:
    epochs: 120      # paper: 500. 123,360 rows at 6,952 samples/s (measured, batch 128, 2 CPU
                     # cores) = ~18 s an epoch; 500 would be 2.5 h of training alone. 120
                     # epochs (116k batches; the default's 45 epochs: 55k) train in 36 min and
                     # the whole run took 1 h 18 min (reports/paper/README.md)
    batch_size: 128
    lr: 2.0e-4       # the default's (paper: 1e-4): fewer steps than the earlier 200 epochs
