"""The judge: the floating Shadow hand, its fixed postures, one grasp trial, and the
parallel engine that runs many trials with identical results for any worker count.
"""

from graspwgan.core.lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "hand": [
        "HandIndex", "compile_hand_scene", "free_hand", "mount_pose_for_palm", "set_posture_qpos",
    ],
    "postures": ["postures"],
    "trial": ["REASONS", "Trial", "TrialOutcome", "check_grasp", "compiled_model", "run_trial"],
    "engine": ["evaluate_trials", "simulate_table", "trial_engine"],
})
