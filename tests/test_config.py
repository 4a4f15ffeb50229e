from dataclasses import dataclass, field
from typing import Literal

import pytest
import yaml

from graspwgan.core.config import bounded, from_dict, load_section
from graspwgan.core.errors import ConfigError
from graspwgan.core.params import CameraConfig, PrimitivesConfig
from tests.conftest import PARAMS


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
