"""What the evaluation stages write: Table 1 (evaluate_primitives), the YCB best-of-5 report
(evaluate_ycb), the latent study (latent), success tables with Wilson intervals, and trial
pictures.
"""

from graspwgan.core.lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "tables": ["markdown_grid", "rate_cells", "wilson_interval"],
    "table1": ["evaluate_primitives", "table1_markdown", "table1_metrics"],
    "ycb": ["evaluate_ycb", "ycb_markdown", "ycb_metrics"],
    "own": ["evaluate_own"],
    "latent": ["latent_study"],
    "render": ["render_trial"],
    "replay": ["replay_trial", "stored_trial"],
})
