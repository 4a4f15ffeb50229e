"""What the plots stage draws: PNG figures of training and evaluation, committed with the
reports and declared in dvc.yaml as image plots, so `dvc plots show` (and `dvc plots diff`
across branches) needs no network: training curves, success against object width per method,
failure reasons per method, the grasp-type confusion (planner's label type against the GAN's),
and a gallery of YCB test objects each with its best GAN grasp.
"""

from graspwgan.core.lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "training": ["training_curves"],
    "outcomes": ["failure_reasons", "success_by_width", "type_confusion"],
    "gallery": ["ycb_gallery"],
    "canvas": ["save_figure"],
    "figures": ["all_figures"],
})
