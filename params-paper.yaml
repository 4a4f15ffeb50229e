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
    epochs: 500
    batch_size: 128  # ≈ 27 s per epoch on 2 CPU cores (benchmarks/bench_wgan.py)
    lr: 1.0e-4
