"""Training data: grasp labels per object (label_primitives), rotation augmentation with
re-rendered depth (augment@<dataset>) and the Parquet shard contract.
"""

from graspwgan.core.lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "labels": ["labels_table", "primitive_labels"],
    "augment": ["augment_objects"],
    "shards": [
        "SHARD_SCHEMA", "read_shard_arrays", "shard_paths", "validate_shards", "write_shards",
    ],
})
