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

  label:
    foreach: [primitives]
    do:
      cmd: python -m stages.label --dataset ${item}
      deps:
        - stages/label.py
        - lib/graspwgan/labels.py
        - lib/graspwgan/planner.py
        - lib/graspwgan/grasp.py
        - data/${item}/objects.parquet
      params:
        - label.${item}
        - planner
      outs:
        - data/labels/${item}.parquet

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
