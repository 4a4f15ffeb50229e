"""The YCB path's stage libraries: simulated GPD-style candidates (sample_ycb), the planner on
fitted superquadrics (plan_ycb), the ranker's training data (train_ranker) and the labels
(label_ycb).
"""

from graspwgan.core.lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "candidates": ["YcbImages", "read_images", "sample_ycb", "write_images"],
    "plans": ["plan_ycb"],
    "ranking": ["fit_ranker", "score_candidates"],
    "labels": ["ycb_labels"],
})
