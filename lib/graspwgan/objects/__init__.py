"""Where objects come from: seeded primitives, YCB meshes (cleaned, decomposed, resting),
and the objects table of a dataset by name (stages prep_primitives, prep_ycb).
"""

from graspwgan.core.lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "primitives": ["objects_from_table", "sample_primitives"],
    "meshes": ["check_units", "clean_mesh", "decompose", "load_mesh", "rest_pose"],
    "ycb": ["mesh_object", "prep_ycb"],
    "datasets": ["load_objects", "load_split"],
})
