"""The conditional WGAN-GP: networks, the trainer (train@<dataset>), the shard batches it
reads, the heading frame, and sampling grasps from a saved generator.
"""

from graspwgan.core.lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "networks": ["Critic", "Generator"],
    "trainer": ["TrainResult", "save_model", "train"],
    "batches": ["Batch", "ShardDataset"],
    "heading": ["HeadingFrame"],
    "sampling": ["critic_scores", "format_grasps", "load_critic", "load_generator",
                 "sample_grasps", "types_to_one_hot"],
})
