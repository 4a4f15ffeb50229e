"""The methods the GAN is compared with: the hand-engineered planner, the superquadric fit
and the planner on it, the GPD-style sampler and the learned ranker of sample-and-rank.
"""

from graspwgan.core.lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "planner": ["candidate_grasps", "grip_profile", "plan_grasps"],
    "superquadric": ["Superquadric", "fit_superquadric"],
    "fitted_planner": ["fitted_plans"],
    "gpd": ["point_cloud", "sample_candidates", "shadow_candidates"],
    "ranker": ["RankerNet", "load_ranker", "predict", "save_ranker", "train_ranker"],
})
