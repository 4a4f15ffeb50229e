# The pipeline. Each stage is one thin Typer command in stages/; deps name the exact library
# modules it reads, params the dotted keys it uses, so a change reruns only what it affects.
stages:
  prep_primitives:
    cmd: python -m stages.prep_primitives
    deps:
      - stages/prep_primitives.py
      - lib/graspwgan/primitives.py
      - lib/graspwgan/scene.py
    params:
      - primitives
    outs:
      - data/primitives/objects.parquet

  prep_ycb:
    cmd: python -m stages.prep_ycb
    deps:
      - stages/prep_ycb.py
      - lib/graspwgan/ycb.py
      - lib/graspwgan/meshes.py
      - lib/graspwgan/scene.py
    params:
      - prep_ycb
    outs:
      - data/ycb/objects.parquet
      - data/ycb/meshes

  plan_ycb:
    cmd: python -m stages.plan_ycb
    deps:
      - stages/plan_ycb.py
      - lib/graspwgan/ycb_plans.py
      - lib/graspwgan/ycb_candidates.py
      - lib/graspwgan/fitted_planner.py
      - lib/graspwgan/superquadric.py
      - lib/graspwgan/planner.py
      - lib/graspwgan/trial.py
      - lib/graspwgan/hand.py
      - lib/graspwgan/postures.py
      - lib/graspwgan/evaluation.py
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

  # label@primitives / label@ycb. DVC's foreach cannot interpolate a list, so each item names
  # its own inputs in fixed slots (d0..d6, p0..p3; a repeated dep or param is recorded once).
  label:
    foreach:
      primitives:
        d0: lib/graspwgan/planner.py
        d1: lib/graspwgan/trial.py
        d2: lib/graspwgan/hand.py
        d3: lib/graspwgan/postures.py
        d4: lib/graspwgan/evaluation.py
        d5: data/primitives/objects.parquet
        d6: data/primitives/objects.parquet
        p0: label.primitives
        p1: planner
        p2: simulation
        p3: hand
      ycb:
        d0: lib/graspwgan/ycb_labels.py
        d1: lib/graspwgan/ycb_ranker.py
        d2: lib/graspwgan/ranker.py
        d3: models/ranker.pt
        d4: data/ycb/candidates.parquet
        d5: data/ycb/images.npz
        d6: data/ycb/plans.parquet
        p0: label.ycb
        p1: label.ycb
        p2: label.ycb
        p3: label.ycb
    do:
      cmd: python -m stages.label --dataset ${key}
      deps:
        - stages/label.py
        - lib/graspwgan/labels.py
        - ${item.d0}
        - ${item.d1}
        - ${item.d2}
        - ${item.d3}
        - ${item.d4}
        - ${item.d5}
        - ${item.d6}
      params:
        - ${item.p0}
        - ${item.p1}
        - ${item.p2}
        - ${item.p3}
      outs:
        - data/labels/${key}.parquet
      metrics:
        - reports/metrics/labels_${key}.json:
            cache: false

  augment:
    foreach:                   # per-item loader slots, as for label
      primitives:
        d0: lib/graspwgan/primitives.py
        d1: lib/graspwgan/primitives.py
      ycb:
        d0: lib/graspwgan/ycb.py
        d1: data/ycb/meshes
    do:
      cmd: python -m stages.augment --dataset ${key}
      deps:
        - stages/augment.py
        - lib/graspwgan/augment.py
        - lib/graspwgan/datasets.py
        - lib/graspwgan/depth.py
        - lib/graspwgan/scene.py
        - lib/graspwgan/shards.py
        - ${item.d0}
        - ${item.d1}
        - data/${key}/objects.parquet
        - data/labels/${key}.parquet
      params:
        - camera
        - augment.${key}
      outs:
        - data/shards/${key}

  train:
    foreach:                   # i0, i1: the networks train.<dataset>.init_from starts from
      primitives:
        i0: lib/graspwgan/wgan.py
        i1: lib/graspwgan/wgan.py
      ycb:
        i0: models/primitives/generator.pt
        i1: models/primitives/critic.pt
    do:
      cmd: python -m stages.train --dataset ${key}
      deps:
        - stages/train.py
        - lib/graspwgan/wgan.py
        - lib/graspwgan/networks.py
        - lib/graspwgan/shard_data.py
        - lib/graspwgan/shards.py
        - lib/graspwgan/heading.py
        - lib/graspwgan/depth.py
        - data/shards/${key}
        - ${item.i0}
        - ${item.i1}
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

  sample_ycb:
    cmd: python -m stages.sample_ycb
    deps:
      - stages/sample_ycb.py
      - lib/graspwgan/ycb_candidates.py
      - lib/graspwgan/gpd.py
      - lib/graspwgan/planner.py
      - lib/graspwgan/depth.py
      - lib/graspwgan/scene.py
      - lib/graspwgan/trial.py
      - lib/graspwgan/hand.py
      - lib/graspwgan/postures.py
      - lib/graspwgan/evaluation.py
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

  train_ranker:
    cmd: python -m stages.train_ranker
    deps:
      - stages/train_ranker.py
      - lib/graspwgan/ranker.py
      - lib/graspwgan/ycb_ranker.py
      - lib/graspwgan/ycb_candidates.py
      - data/ycb/candidates.parquet
      - data/ycb/images.npz
    params:
      - ranker
      - camera.near
      - camera.far
    outs:
      - models/ranker.pt
    metrics:
      - reports/metrics/ranker.json:
          cache: false

  evaluate_ycb:
    cmd: python -m stages.evaluate_ycb
    deps:
      - stages/evaluate_ycb.py
      - lib/graspwgan/ycb_eval.py
      - lib/graspwgan/ycb_candidates.py
      - lib/graspwgan/ranker.py
      - lib/graspwgan/report.py
      - lib/graspwgan/gpd.py
      - lib/graspwgan/fitted_planner.py
      - lib/graspwgan/superquadric.py
      - lib/graspwgan/planner.py
      - lib/graspwgan/trial.py
      - lib/graspwgan/hand.py
      - lib/graspwgan/postures.py
      - lib/graspwgan/evaluation.py
      - lib/graspwgan/sampling.py
      - lib/graspwgan/heading.py
      - lib/graspwgan/depth.py
      - lib/graspwgan/scene.py
      - lib/graspwgan/ycb.py
      - data/ycb/objects.parquet
      - data/ycb/meshes
      - models/ycb/generator.pt
      - models/ranker.pt
    params:
      - evaluate_ycb
      - camera
      - gpd
      - fitting
      - planner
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

  evaluate_primitives:
    cmd: python -m stages.evaluate_primitives
    deps:
      - stages/evaluate_primitives.py
      - lib/graspwgan/table1.py
      - lib/graspwgan/report.py
      - lib/graspwgan/fitted_planner.py
      - lib/graspwgan/superquadric.py
      - lib/graspwgan/planner.py
      - lib/graspwgan/trial.py
      - lib/graspwgan/hand.py
      - lib/graspwgan/postures.py
      - lib/graspwgan/evaluation.py
      - lib/graspwgan/sampling.py
      - lib/graspwgan/heading.py
      - lib/graspwgan/depth.py
      - lib/graspwgan/scene.py
      - data/primitives/objects.parquet
      - models/primitives/generator.pt
    params:
      - evaluate
      - camera
      - fitting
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

  latent:
    cmd: python -m stages.latent
    deps:
      - stages/latent.py
      - lib/graspwgan/latent.py
      - lib/graspwgan/trial.py
      - lib/graspwgan/hand.py
      - lib/graspwgan/postures.py
      - lib/graspwgan/evaluation.py
      - lib/graspwgan/sampling.py
      - lib/graspwgan/heading.py
      - lib/graspwgan/depth.py
      - data/primitives/objects.parquet
      - models/primitives/generator.pt
    params:
      - latent
      - camera
      - simulation
      - hand
    outs:
      - reports/figures/latent:
          cache: false
    metrics:
      - reports/metrics/latent.json:
          cache: false
