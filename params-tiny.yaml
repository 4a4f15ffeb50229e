# The tiny profile: the whole DAG in a few minutes on 2 cores, for trying the pipeline or a
# change end to end before a real run (numbers mean nothing at this size). `make tiny` runs it
# as a DVC experiment outside the workspace (`dvc exp run --temp`), so the committed data and
# reports stay as they are; `dvc exp show` lists it. The end-to-end test runs this profile too.
prep_primitives:
  n_train: 6
  n_test_per_shape: 2
augment:
  primitives:
    rotations: 2
    rows_per_shard: 10
  ycb:
    rotations: 2
    rows_per_shard: 10
train:
  primitives:
    epochs: 1
    batch_size: 8
  ycb:
    epochs: 1
    batch_size: 8
simulation:
  workers: 1
evaluate_primitives:
  diversity_samples: 2
  coverage_objects: 3
latent:
  objects_per_shape: 1
  grid: 2
  render_examples: 0
prep_ycb:
  max_objects: 2
  names: [007_tuna_fish_can, 018_plum]
sample_ycb:
  candidates_per_object: 6
  image_rotations: 2
train_ranker:
  epochs: 2
train_success:
  samples_per_image: 2
  ranker:
    epochs: 2
evaluate_ycb:
  yaws_per_object: 1
  timing_repeats: 1
own_objects:           # evaluate_own on a folder of two meshes in millimetres (tests/fixtures)
  fixtures:
    root: tests/fixtures/own_meshes
    scale: 0.001
