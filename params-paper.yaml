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
    epochs: 200      # paper: 500. 97,904 rows at ~5,250 samples/s = ~19 s an epoch on 2 CPU
                     # cores; 500 would be 2.6 h of training alone, 200 (153k generator steps,
                     # 3.5x the default's) keeps the whole run near 1 h 40 min (docs/benchmarks.md)
    batch_size: 128
    lr: 1.0e-4
