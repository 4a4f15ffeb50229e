"""The baselines' trials made apart (stages baselines_primitives and baselines_ycb, beside the
training) give the evaluations the records of simulating everything in one call, trial numbers
included; baselines made for another evaluation are refused in one line naming the stage."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest
import torch

from graspwgan.core.errors import InputFileError
from graspwgan.core.params import Params
from graspwgan.gan.networks import Critic, DepthRange, Generator
from graspwgan.reports.baselines import (
    load_primitive_baselines,
    primitive_baselines,
    save_primitive_baselines,
)
from graspwgan.reports.table1 import evaluate_primitives
from graspwgan.scene.spec import PrimitiveObject
from tests.conftest import PARAMS

OBJECTS = [PrimitiveObject("b", "box", (0.05, 0.07, 0.09), 0.19, 1.0),
           PrimitiveObject("c", "cylinder", (0.06, 0.06, 0.1), 0.17, 1.0),
           PrimitiveObject("s", "sphere", (0.06, 0.06, 0.06), 0.07, 1.0),
           PrimitiveObject("w", "box", (0.2, 0.2, 0.05), 0.5, 1.0)]  # no planner grasp


def small(params: Params, **evaluate) -> Params:
    """The repository's params, evaluated small and in this process."""
    cfg = dataclasses.replace(params.evaluate_primitives, coverage_objects=2,
                              diversity_samples=3, **evaluate)
    return dataclasses.replace(params, evaluate_primitives=cfg,
                               simulation=dataclasses.replace(params.simulation, workers=1))


@pytest.fixture(scope="module")
def setup():
    params = small(Params.load(PARAMS))
    depth = DepthRange(params.camera.near, params.camera.far)
    torch.manual_seed(0)
    model = dataclasses.replace(params.model, frame="footprint")
    generator = Generator(model, depth, params.camera).eval()
    return params, generator, Critic(model, depth).eval()


@pytest.fixture(scope="module")
def made(setup):
    """The baselines of OBJECTS, simulated once for the tests below."""
    return primitive_baselines(OBJECTS, setup[0], False)


def _lists(records: pd.DataFrame) -> pd.DataFrame:
    return records.assign(grasp=records["grasp"].map(lambda g: np.asarray(g).tolist()))


def test_baselines_made_apart_give_the_records_of_one_call(setup, made, tmp_path):
    params, generator, critic = setup
    together, div = evaluate_primitives(OBJECTS, generator, params, False, critic)
    save_primitive_baselines(made, tmp_path / "b")
    loaded = load_primitive_baselines(tmp_path / "b")
    apart, div_apart = evaluate_primitives(OBJECTS, generator, params, False, critic,
                                           baselines=loaded)
    pd.testing.assert_frame_equal(_lists(apart), _lists(together))
    assert list(apart["trial"]) == list(range(len(OBJECTS) * 4))  # 2 baselines, 2 GAN
    assert list(apart["method"][:3]) == ["baseline", "baseline_fitting", "gan"]
    assert div_apart == div
    assert len(loaded.references) > 0 and loaded.references["success"].notna().all()


def test_baselines_of_other_yaws_are_refused(setup, made):
    params, generator, critic = setup
    other = small(params, seed=params.evaluate_primitives.seed + 1)
    with pytest.raises(InputFileError, match="objects or yaws.*dvc repro baselines_primitives"):
        evaluate_primitives(OBJECTS, generator, other, False, critic, baselines=made)


def test_references_of_another_coverage_subset_are_refused(setup, made):
    params, generator, critic = setup
    other = small(params)
    other = dataclasses.replace(other, evaluate_primitives=dataclasses.replace(
        other.evaluate_primitives, coverage_objects=3))
    with pytest.raises(InputFileError, match="reference sets.*baselines_primitives"):
        evaluate_primitives(OBJECTS, generator, other, False, critic, baselines=made)


def test_a_missing_baselines_folder_names_its_stage(tmp_path):
    with pytest.raises(FileNotFoundError, match="dvc repro baselines_primitives"):
        load_primitive_baselines(tmp_path / "none")


@pytest.mark.slow
def test_ycb_baselines_made_apart_give_the_records_of_one_call(tmp_path, quick_ycb_objects):
    """The same for the YCB report, on two quick meshes at two yaws each."""
    from graspwgan.baselines.ranker import RankerNet
    from graspwgan.core.config import load_section
    from graspwgan.core.params import RankerConfig
    from graspwgan.reports.ycb import YcbGan, evaluate_ycb
    from graspwgan.reports.ycb_baselines import (
        load_ycb_baselines,
        save_ycb_baselines,
        ycb_baselines,
    )

    objects = quick_ycb_objects
    params = Params.load(PARAMS)
    params = dataclasses.replace(
        params, evaluate_ycb=dataclasses.replace(params.evaluate_ycb, yaws_per_object=2,
                                                 grasps=2, critic_pool=4),
        simulation=dataclasses.replace(params.simulation, workers=1))
    depth = DepthRange(params.camera.near, params.camera.far)
    torch.manual_seed(0)
    gan = YcbGan(Generator(params.model, depth, params.camera).eval(),
                 Critic(params.model, depth).eval())
    ranker = RankerNet(load_section(PARAMS, "train_ranker", RankerConfig)).eval()
    together, scenes = evaluate_ycb(objects, gan, ranker, params, False)
    save_ycb_baselines(ycb_baselines(objects, ranker, params, False), tmp_path / "b")
    made = load_ycb_baselines(tmp_path / "b")
    apart, scenes_apart = evaluate_ycb(objects, gan, ranker, params, False, baselines=made)
    pd.testing.assert_frame_equal(_lists(apart), _lists(together))
    pd.testing.assert_frame_equal(scenes_apart, scenes)
    assert set(made.trials["method"]) <= {"discriminative", "fitted_planner"}
    more = dataclasses.replace(params, evaluate_ycb=dataclasses.replace(
        params.evaluate_ycb, yaws_per_object=3))
    with pytest.raises(InputFileError, match="scenes.*baselines_ycb"):
        evaluate_ycb(objects, gan, ranker, more, False, baselines=made)
