# The pipeline. Each stage is one thin Typer command in stages/ over the library lib/graspwgan.
# deps: the stage file, the library's __init__, the package folders the stage runs (its imports,
# transitively; tests/test_dvc_deps.py proves the list is exactly that) and its data. params:
# the dotted keys it reads, so a change reruns what it affects and nothing before it.
# Package map and the stage -> packages -> params table: docs/architecture.md.
stages:
  prep_primitives:
    cmd: python -m stages.prep_primitives
    deps:
      - stages/prep_primitives.py
      - lib/graspwgan/__init__.py
      - lib/graspwgan/core
      - lib/graspwgan/scene
      - lib/graspwgan/objects
    params:
      - prep_primitives
    outs:
      - data/primitives/objects.parquet

  prep_ycb:
    cmd: python -m stages.prep_ycb
    deps:
      - stages/prep_ycb.py
      - lib/graspwgan/__init__.py
      - lib/graspwgan/core
      - lib/graspwgan/scene
      - lib/graspwgan/objects
    params:
      - prep_ycb
    outs:
      - data/ycb/objects.parquet
      - data/ycb/meshes

  sample_ycb:
    cmd: python -m stages.sample_ycb
    deps:
      - stages/sample_ycb.py
      - lib/graspwgan/__init__.py
      - lib/graspwgan/core
      - lib/graspwgan/scene
      - lib/graspwgan/objects
      - lib/graspwgan/sim
      - lib/graspwgan/baselines
      - lib/graspwgan/ycb
      - data/ycb/objects.parquet
      - data/ycb/meshes
    params:
      - sample_ycb
      - camera
      - gpd
      - simulation
      - hand
    outs:
      - data/ycb/candidates.parquet
      - data/ycb/images.npz

  plan_ycb:
    cmd: python -m stages.plan_ycb
    deps:
      - stages/plan_ycb.py
      - lib/graspwgan/__init__.py
      - lib/graspwgan/core
      - lib/graspwgan/scene
      - lib/graspwgan/objects
      - lib/graspwgan/sim
      - lib/graspwgan/baselines
      - lib/graspwgan/ycb
      - data/ycb/objects.parquet
      - data/ycb/meshes
      - data/ycb/images.npz
    params:
      - plan_ycb
      - camera
      - fitting
      - planner
      - simulation
      - hand
    outs:
      - data/ycb/plans.parquet

  train_ranker:
    cmd: python -m stages.train_ranker
    deps:
      - stages/train_ranker.py
      - lib/graspwgan/__init__.py
      - lib/graspwgan/core
      - lib/graspwgan/scene
      - lib/graspwgan/sim
      - lib/graspwgan/baselines
      - lib/graspwgan/ycb
      - data/ycb/candidates.parquet
      - data/ycb/images.npz
    params:
      - train_ranker
      - camera.near
      - camera.far
    outs:
      - models/ranker.pt
    metrics:
      - reports/metrics/ranker.json:
          cache: false

  label_primitives:
    cmd: python -m stages.label_primitives
    deps:
      - stages/label_primitives.py
      - lib/graspwgan/__init__.py
      - lib/graspwgan/core
      - lib/graspwgan/scene
      - lib/graspwgan/objects
      - lib/graspwgan/sim
      - lib/graspwgan/baselines
      - lib/graspwgan/data
      - data/primitives/objects.parquet
    params:
      - label_primitives
      - planner
      - simulation
      - hand
      - model.grasp_points
    outs:
      - data/labels/primitives.parquet
    metrics:
      - reports/metrics/labels_primitives.json:
          cache: false

  label_ycb:
    cmd: python -m stages.label_ycb
    deps:
      - stages/label_ycb.py
      - lib/graspwgan/__init__.py
      - lib/graspwgan/core
      - lib/graspwgan/scene
      - lib/graspwgan/sim
      - lib/graspwgan/baselines
      - lib/graspwgan/data
      - lib/graspwgan/ycb
      - models/ranker.pt
      - data/ycb/candidates.parquet
      - data/ycb/images.npz
      - data/ycb/plans.parquet
    params:
      - label_ycb
    outs:
      - data/labels/ycb.parquet
    metrics:
      - reports/metrics/labels_ycb.json:
          cache: false

  augment:
    foreach:                   # the item: where the dataset's objects table resolves its meshes
      primitives:
        meshes: data/primitives/objects.parquet   # primitives have no meshes: a repeat, kept once
      ycb:
        meshes: data/ycb/meshes
    do:
      cmd: python -m stages.augment --dataset ${key}
      deps:
        - stages/augment.py
        - lib/graspwgan/__init__.py
        - lib/graspwgan/core
        - lib/graspwgan/scene
        - lib/graspwgan/objects
        - lib/graspwgan/data
        - data/${key}/objects.parquet
        - ${item.meshes}
        - data/labels/${key}.parquet
      params:
        - camera
        - augment.${key}
      outs:
        - data/shards/${key}

  train:
    foreach:                   # the item: the networks train.<dataset>.init_from starts from
      primitives:
        init: data/shards/primitives              # fresh weights: a repeat, kept once
      ycb:
        init: models/primitives
    do:
      cmd: python -m stages.train --dataset ${key}
      deps:
        - stages/train.py
        - lib/graspwgan/__init__.py
        - lib/graspwgan/core
        - lib/graspwgan/scene
        - lib/graspwgan/data
        - lib/graspwgan/gan
        - data/shards/${key}
        - ${item.init}
      params:
        - train.${key}
        - model
        - camera
      outs:
        - models/${key}/generator.pt
        - models/${key}/critic.pt
        - models/${key}/checkpoint.pt:
            persist: true
            cache: false
      metrics:
        - reports/train/${key}/metrics.json:
            cache: false
      plots:
        - reports/train/${key}/plots/metrics:
            x: step
            cache: false

  train_success:
    cmd: python -m stages.train_success
    deps:
      - stages/train_success.py
      - lib/graspwgan/__init__.py
      - lib/graspwgan/core
      - lib/graspwgan/scene
      - lib/graspwgan/objects
      - lib/graspwgan/sim
      - lib/graspwgan/baselines
      - lib/graspwgan/data
      - lib/graspwgan/gan
      - data/primitives/objects.parquet
      - models/primitives/generator.pt
    params:
      - train_success
      - sampling
      - camera
      - simulation
      - hand
    outs:
      - models/success/primitives.pt
      - models/success/hold.pt
      - data/evaluation/success_trials.parquet
    metrics:
      - reports/metrics/success.json:
          cache: false

  baselines_primitives:        # Table 1's baselines and coverage references: beside the training
    cmd: python -m stages.baselines_primitives
    meta:
      background: true         # graspwgan repro: at a low CPU priority (graspwgan.pipeline)
    deps:
      - stages/baselines_primitives.py
      - lib/graspwgan/__init__.py
      - lib/graspwgan/core
      - lib/graspwgan/scene
      - lib/graspwgan/objects
      - lib/graspwgan/sim
      - lib/graspwgan/baselines
      - lib/graspwgan/reports
      - data/primitives/objects.parquet
    params:
      - evaluate_primitives.seed
      - evaluate_primitives.coverage_objects
      - camera
      - fitting
      - planner
      - simulation
      - hand
    outs:
      - data/evaluation/baselines_primitives

  baselines_ycb:               # the YCB report's sample-and-rank and fitted planner: beside the training
    cmd: python -m stages.baselines_ycb
    meta:
      background: true
    deps:
      - stages/baselines_ycb.py
      - lib/graspwgan/__init__.py
      - lib/graspwgan/core
      - lib/graspwgan/scene
      - lib/graspwgan/objects
      - lib/graspwgan/sim
      - lib/graspwgan/baselines
      - lib/graspwgan/ycb
      - lib/graspwgan/reports
      - data/ycb/objects.parquet
      - data/ycb/meshes
      - models/ranker.pt
    params:
      - evaluate_ycb.seed
      - evaluate_ycb.yaws_per_object
      - evaluate_ycb.grasps
      - camera
      - gpd
      - fitting
      - planner
      - simulation
      - hand
    outs:
      - data/evaluation/baselines_ycb

  evaluate_primitives:
    cmd: python -m stages.evaluate_primitives
    deps:
      - stages/evaluate_primitives.py
      - lib/graspwgan/__init__.py
      - lib/graspwgan/core
      - lib/graspwgan/scene
      - lib/graspwgan/objects
      - lib/graspwgan/sim
      - lib/graspwgan/baselines
      - lib/graspwgan/data
      - lib/graspwgan/gan
      - lib/graspwgan/reports
      - data/primitives/objects.parquet
      - models/primitives/generator.pt
      - models/primitives/critic.pt
      - models/success/primitives.pt
      - models/success/hold.pt
      - data/evaluation/baselines_primitives
    params:
      - evaluate_primitives
      - sampling
      - train.primitives
      - camera
      - planner
      - simulation
      - hand
    outs:
      - data/evaluation/primitives_trials.parquet
      - reports/table1.md:
          cache: false
      - reports/table1.csv:
          cache: false
    metrics:
      - reports/metrics/primitives.json:
          cache: false

  evaluate_ycb:
    cmd: python -m stages.evaluate_ycb
    deps:
      - stages/evaluate_ycb.py
      - lib/graspwgan/__init__.py
      - lib/graspwgan/core
      - lib/graspwgan/scene
      - lib/graspwgan/objects
      - lib/graspwgan/sim
      - lib/graspwgan/baselines
      - lib/graspwgan/gan
      - lib/graspwgan/ycb
      - lib/graspwgan/reports
      - data/ycb/objects.parquet
      - data/ycb/meshes
      - models/ycb/generator.pt
      - models/ycb/critic.pt
      - models/ranker.pt
      - data/evaluation/baselines_ycb
    params:
      - evaluate_ycb
      - sampling
      - train.ycb.symmetry
      - camera
      - gpd
      - simulation
      - hand
    outs:
      - data/evaluation/ycb_trials.parquet
      - data/evaluation/ycb_scenes.parquet
      - reports/ycb.md:
          cache: false
      - reports/ycb.csv:
          cache: false
    metrics:
      - reports/metrics/ycb.json:
          cache: false

  latent:
    cmd: python -m stages.latent
    deps:
      - stages/latent.py
      - lib/graspwgan/__init__.py
      - lib/graspwgan/core
      - lib/graspwgan/scene
      - lib/graspwgan/objects
      - lib/graspwgan/sim
      - lib/graspwgan/baselines
      - lib/graspwgan/data
      - lib/graspwgan/gan
      - lib/graspwgan/reports
      - data/primitives/objects.parquet
      - models/primitives/generator.pt
      - models/success/hold.pt
    params:
      - latent
      - sampling
      - camera
      - simulation
      - hand
    outs:
      - reports/figures/latent:
          cache: false
    metrics:
      - reports/metrics/latent.json:
          cache: false

  evaluate_own:                # one stage per params.yaml own_objects entry (none by default)
    foreach: ${own_objects}
    do:
      cmd: python -m stages.evaluate_own --name ${key}
      deps:
        - stages/evaluate_own.py
        - lib/graspwgan/__init__.py
        - lib/graspwgan/core
        - lib/graspwgan/scene
        - lib/graspwgan/objects
        - lib/graspwgan/sim
        - lib/graspwgan/baselines
        - lib/graspwgan/gan
        - lib/graspwgan/ycb
        - lib/graspwgan/reports
        - ${item.root}
        - models/ycb/generator.pt
        - models/ycb/critic.pt
        - models/ranker.pt
      params:
        - own_objects.${key}
        - prep_ycb
        - evaluate_ycb
        - sampling
        - train.ycb.symmetry
        - camera
        - gpd
        - fitting
        - planner
        - simulation
        - hand
      outs:
        - data/own/${key}/meshes
        - data/own/${key}/objects.parquet
        - data/own/${key}/trials.parquet
        - reports/own/${key}.md:
            cache: false
        - reports/own/${key}.csv:
            cache: false
      metrics:
        - reports/metrics/own_${key}.json:
            cache: false

  plots:
    cmd: python -m stages.plots
    deps:
      - stages/plots.py
      - lib/graspwgan/__init__.py
      - lib/graspwgan/core
      - lib/graspwgan/scene
      - lib/graspwgan/objects
      - lib/graspwgan/sim
      - lib/graspwgan/baselines
      - lib/graspwgan/gan
      - lib/graspwgan/ycb
      - lib/graspwgan/reports
      - lib/graspwgan/plots
      - data/primitives/objects.parquet
      - data/evaluation/primitives_trials.parquet
      - data/ycb/objects.parquet
      - data/ycb/meshes
      - data/evaluation/ycb_trials.parquet
      - reports/train/primitives/plots/metrics
      - reports/train/ycb/plots/metrics
    params:
      - simulation
      - hand
    plots:
      - reports/plots:
          cache: false
