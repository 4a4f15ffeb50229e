"""The contracts every stage shares: the grasp vector, rotations, the params schema and
its loader, profiles, atomic outputs, progress display and the error classes.
"""

from graspwgan.core.lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "errors": [
        "ConfigError", "GraspwganError", "InputFileError", "InvalidGraspError", "MeshError",
        "RenderUnavailableError", "ShardDataError", "TrainingDivergedError", "UsageError",
        "exit_code",
    ],
    "params": [
        "AugmentConfig", "CameraConfig", "DATASETS", "EvaluateConfig", "EvaluateYcbConfig",
        "FitConfig", "GpdConfig", "HandConfig", "LabelConfig", "LatentConfig", "ModelConfig",
        "Params", "PlanYcbConfig", "PlannerConfig", "PrepYcbConfig", "PrimitivesConfig",
        "RankerConfig", "SampleYcbConfig", "SimulationConfig", "TrainConfig", "YcbLabelConfig",
    ],
    "config": ["bounded", "from_dict", "load_section", "read_yaml"],
    "profiles": ["apply_overrides", "exp_args", "write_profile"],
    "grasp": [
        "GRASP_DIM", "GRASP_TYPES", "POS", "QUAT", "TYPE", "grasp_type_index", "make_grasp",
        "rotate_grasps_about_z", "validation_error",
    ],
    "rotations": [
        "mat_to_quat", "quat_about_z", "quat_canonical", "quat_conj", "quat_mul", "quat_to_mat",
        "rot_z", "rotate_vec",
    ],
    "atomic": [
        "atomic_dir", "atomic_file", "output_set", "read_parquet", "read_torch", "write_json",
        "write_parquet", "write_text",
        "write_torch",
    ],
    "progress": ["console", "summary", "track"],
    "lifetime": ["die_with_parent", "exit_on_sigterm"],
    "outputs": ["check_stage_outputs", "dvc_stages", "output_paths"],
    "runner": ["run_app"],
    "threads": ["torch_threads"],
})
