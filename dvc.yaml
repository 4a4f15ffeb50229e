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

  label:
    foreach: [primitives]
    do:
      cmd: python -m stages.label --dataset ${item}
      deps:
        - stages/label.py
        - lib/graspwgan/labels.py
        - lib/graspwgan/planner.py
        - lib/graspwgan/trial.py
        - lib/graspwgan/hand.py
        - lib/graspwgan/postures.py
        - lib/graspwgan/evaluation.py
        - data/${item}/objects.parquet
      params:
        - label.${item}
        - planner
        - simulation
        - hand
      outs:
        - data/labels/${item}.parquet
      metrics:
        - reports/metrics/labels_${item}.json:
            cache: false

  augment:
    foreach: [primitives]
    do:
      cmd: python -m stages.augment --dataset ${item}
      deps:
        - stages/augment.py
        - lib/graspwgan/augment.py
        - lib/graspwgan/depth.py
        - lib/graspwgan/scene.py
        - lib/graspwgan/shards.py
        - data/${item}/objects.parquet
        - data/labels/${item}.parquet
      params:
        - camera
        - augment.${item}
      outs:
        - data/shards/${item}

  train:
    foreach: [primitives]
    do:
      cmd: python -m stages.train --dataset ${item}
      deps:
        - stages/train.py
        - lib/graspwgan/wgan.py
        - lib/graspwgan/networks.py
        - lib/graspwgan/shard_data.py
        - lib/graspwgan/shards.py
        - data/shards/${item}
      params:
        - train
        - model
        - camera.near
        - camera.far
      outs:
        - models/${item}/generator.pt
        - models/${item}/critic.pt
        - models/${item}/checkpoint.pt:
            persist: true
            cache: false
      metrics:
        - reports/train/${item}/metrics.json:
            cache: false
      plots:
        - reports/train/${item}/plots/metrics:
            x: step
            cache: false

  evaluate_primitives:
    cmd: python -m stages.evaluate_primitives
    deps:
      - stages/evaluate_primitives.py
      - lib/graspwgan/table1.py
      - lib/graspwgan/report.py
      - lib/graspwgan/superquadric.py
      - lib/graspwgan/planner.py
      - lib/graspwgan/trial.py
      - lib/graspwgan/hand.py
      - lib/graspwgan/postures.py
      - lib/graspwgan/evaluation.py
      - lib/graspwgan/sampling.py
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
