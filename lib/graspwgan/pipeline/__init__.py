"""`graspwgan repro`: the DVC pipeline with independent stages side by side. No stage imports
it, so it is no stage's DVC dependency and changing it reruns nothing.
"""

from graspwgan.core.lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "dag": ["Dag", "parse_dot", "read_dag"],
    "parallel": ["StageFailedError", "StageRun", "repro"],
})
