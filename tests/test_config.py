import dataclasses
from dataclasses import dataclass, field
from typing import Literal

import pytest
import yaml

from graspwgan.core.config import bounded, from_dict, load_section, read_yaml
from graspwgan.core.errors import ConfigError
from graspwgan.core.params import CameraConfig, Params, PrimitivesConfig
from graspwgan.core.profiles import exp_args, write_profile
from tests.conftest import PARAMS, REPO


@dataclass(frozen=True)
class Toy:
    lr: float = field(metadata=bounded(gt=0))
    steps: int = field(metadata=bounded(ge=1))
    device: Literal["auto", "cpu"]
    size: tuple[float, ...] = field(metadata=bounded(length=2))


GOOD = {"lr": 1e-4, "steps": 5, "device": "cpu", "size": [1, 2]}


def test_valid_section_loads_with_types():
    toy = from_dict(Toy, GOOD, "toy")
    assert toy.lr == 1e-4 and toy.steps == 5 and toy.size == (1.0, 2.0)


@pytest.mark.parametrize("change, message", [
    ({"lrr": 1.0}, "toy.lrr: unknown parameter"),
    ({"steps": 2.5}, "toy.steps: expected an integer"),
    ({"steps": 0}, "toy.steps: 0 is out of range"),
    ({"lr": -1.0}, "toy.lr: -1.0 is out of range"),
    ({"device": "tpu"}, "toy.device: 'tpu' is not one of"),
    ({"size": [1, 2, 3]}, "toy.size: expected 2 values"),
    ({"lr": "fast"}, "toy.lr: expected a number"),
])
def test_bad_values_name_the_key(change, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(")):
        from_dict(Toy, {**GOOD, **change}, "toy")


def test_missing_key_is_named():
    bad = dict(GOOD)
    del bad["steps"]
    with pytest.raises(ConfigError, match="toy.steps: required parameter is missing"):
        from_dict(Toy, bad, "toy")


def test_repository_params_load():
    load_section(PARAMS, "prep_primitives", PrimitivesConfig)
    load_section(PARAMS, "camera", CameraConfig)


def test_unknown_key_in_params_file(tmp_path):
    data = yaml.safe_load(PARAMS.read_text())
    data["prep_primitives"]["n_trian"] = 3
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match="prep_primitives.n_trian: unknown parameter"):
        load_section(path, "prep_primitives", PrimitivesConfig)


def test_inverted_range_is_rejected(tmp_path):
    data = yaml.safe_load(PARAMS.read_text())
    data["prep_primitives"]["box_edge"] = [0.2, 0.1]
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match="prep_primitives.box_edge"):
        load_section(path, "prep_primitives", PrimitivesConfig)


def test_missing_file_is_named(tmp_path):
    with pytest.raises(ConfigError, match="nope.yaml does not exist"):
        load_section(tmp_path / "nope.yaml", "camera", CameraConfig)


def test_whole_params_file_loads_into_one_root():
    params = Params.load(PARAMS)
    assert params.camera.width == 32 and set(params.train) == {"primitives", "ycb"}
    assert params.label_ycb.planned_top_k == 5


def test_unknown_or_missing_section_is_refused(tmp_path):
    data = yaml.safe_load(PARAMS.read_text())
    data["primitves"] = data.pop("prep_primitives")
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match="primitves: unknown parameter"):
        Params.load(path)
    del data["primitves"]
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match="prep_primitives: required parameter is missing"):
        Params.load(path)


@pytest.mark.parametrize("value", [float("inf"), float("-inf"), float("nan")])
def test_non_finite_numbers_are_refused(tmp_path, value):
    data = yaml.safe_load(PARAMS.read_text())
    data["prep_primitives"]["density"] = value
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match="prep_primitives.density: .* finite"):
        Params.load(path)


def _profile_params(tmp_path, profile: str) -> Params:
    """The repository params with `profile`'s overrides on top, loaded."""
    merged = tmp_path / "params.yaml"
    write_profile(PARAMS, read_yaml(REPO / profile), merged)
    return Params.load(merged)


@pytest.mark.parametrize("profile", ["params-paper.yaml", "params-paper-recipe.yaml",
                                     "params-paper-modes.yaml", "params-model-servos.yaml",
                                     "params-lift-judge.yaml"])
def test_profiles_give_valid_params_through_exp_args(tmp_path, profile):
    args = exp_args(REPO / profile, PARAMS)
    assert args and args[0] == "-S"
    _profile_params(tmp_path, profile)


def test_the_paper_recipe_profile_is_the_papers_loss_and_labels(tmp_path):
    params = _profile_params(tmp_path, "params-paper-recipe.yaml")
    for train in params.train.values():
        assert (train.frame, train.symmetry, train.init_from) == ("world", "none", "")
        assert train.best_of_many_weight == train.nearest_label_weight == train.ema_decay == 0
    assert params.label_ycb.planned_top_k == 0
    assert (params.label_primitives.selection, params.label_primitives.top_k) == ("rank", 2)
    assert all(p == (0.0, 0.0, 0.0) for p in params.model.grasp_points)
    assert params.sampling.latents == "uniform"


def test_the_paper_modes_profile_changes_sizes_not_the_recipe(tmp_path):
    """The profile must read as the default at the paper's training size: the same labels
    rule, test split and loss, or its Table 1 would not pair with the default's."""
    params = _profile_params(tmp_path, "params-paper-modes.yaml")
    default = Params.load(PARAMS)
    assert params.prep_primitives.n_train == 6608
    assert params.label_primitives == default.label_primitives
    assert params.prep_primitives.n_test_per_shape == default.prep_primitives.n_test_per_shape
    ours, theirs = params.train["primitives"], default.train["primitives"]
    assert dataclasses.replace(ours, epochs=0, batch_size=0) == dataclasses.replace(
        theirs, epochs=0, batch_size=0)


def _load_changed(tmp_path, changes: dict[str, dict]) -> Params:
    """The repository params with some keys of some sections changed, loaded."""
    data = yaml.safe_load(PARAMS.read_text())
    for section, values in changes.items():
        data[section].update(values)
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(data))
    return Params.load(path)


def test_labels_that_must_survive_the_pushes_need_the_pushes(tmp_path):
    with pytest.raises(ConfigError, match=r"label_primitives.protocol \(pushes\) needs the pushes"):
        _load_changed(tmp_path, {"label_primitives": {"protocol": "pushes"},
                                 "simulation": {"disturbance": False},
                                 "train_success": {"target": "firm"}})


def test_robust_labels_need_the_modes_selection(tmp_path):
    with pytest.raises(ConfigError, match=r"label_primitives.robust_trials \(2\) needs selection"):
        _load_changed(tmp_path, {"label_primitives": {"robust_trials": 2, "selection": "rank"}})
