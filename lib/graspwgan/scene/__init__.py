"""The MuJoCo scene every stage shares: table and object (`spec`) and the depth camera
that ray casts it (`depth`).
"""

from graspwgan.core.lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "spec": ["MeshObject", "PrimitiveObject", "SceneObject", "build_scene_spec"],
    "depth": ["DepthRenderer", "object_points", "ray_directions", "render_depth"],
})
