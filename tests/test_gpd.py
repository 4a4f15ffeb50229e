"""GPD-style candidates: antipodal closing across a box's opposite faces; Shadow conversion."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from graspwgan.baselines.gpd import sample_candidates, to_shadow_grasps
from graspwgan.core.config import load_section
from graspwgan.core.grasp import GRASP_TYPES, grasp_type_index, validation_error
from graspwgan.core.params import GpdConfig
from graspwgan.core.rotations import quat_to_mat
from graspwgan.scene.spec import MeshObject
from tests.conftest import PARAMS

SIZE = (0.06, 0.04, 0.08)


@pytest.fixture(scope="module")
def gpd_cfg() -> GpdConfig:
    return load_section(PARAMS, "gpd", GpdConfig)


@pytest.fixture(scope="module")
def box(tmp_path_factory) -> MeshObject:
    mesh = trimesh.creation.box(SIZE)
    path = tmp_path_factory.mktemp("box") / "box.stl"
    mesh.export(path)
    return MeshObject("box", SIZE, 0.1, 1.0, (str(path),), (float(mesh.volume),))


@pytest.fixture(scope="module")
def cands(box, camera, gpd_cfg):
    return sample_candidates(box, camera, gpd_cfg, np.random.default_rng(0))


def test_box_candidates_close_across_opposite_faces(cands):
    assert len(cands) >= 10
    assert np.all(np.diff(cands.score) <= 0)  # best first
    half = np.array(SIZE) / 2
    for i in range(10):
        closing = cands.rotation[i][:, 1]
        face = int(np.argmax(np.abs(closing)))
        assert face in (0, 1), "the top 10 close horizontally, across side faces"
        assert abs(closing[face]) > 0.97, f"candidate {i}: closing axis {closing.round(2)}"
        c1, c2 = cands.contacts[i]
        assert abs(c1[face]) == pytest.approx(half[face], abs=0.005)
        assert abs(c2[face]) == pytest.approx(half[face], abs=0.005)
        assert np.sign(c1[face]) == -np.sign(c2[face])  # opposite faces
        assert cands.width[i] == pytest.approx(SIZE[face], abs=0.01)


def test_shadow_transform_gives_valid_all_finger_grasps(cands, gpd_cfg):
    grasps = to_shadow_grasps(cands, gpd_cfg)
    assert grasps.shape == (len(cands), 11)
    assert all(validation_error(g) is None for g in grasps)
    assert np.all(grasp_type_index(grasps) == GRASP_TYPES.index("all_finger_precision"))
    rot = quat_to_mat(grasps[:, 3:7])
    approach = cands.rotation[:, :, 0]
    np.testing.assert_allclose(-rot[:, :, 1], approach, atol=1e-6)  # palm −Y = approach
    assert np.all(rot[:, 2, 2] <= 1e-9)  # forearm (palm −Z) never points down


def test_no_object_no_candidates(tmp_path, camera, gpd_cfg):
    mesh = trimesh.creation.box((0.06, 0.06, 0.002))  # a sheet: flush with the table
    path = Path(tmp_path) / "sheet.stl"
    mesh.export(path)
    sheet = MeshObject("sheet", (0.06, 0.06, 0.002), 0.01, 1.0, (str(path),),
                       (float(mesh.volume),))
    assert len(sample_candidates(sheet, camera, gpd_cfg, np.random.default_rng(0))) == 0
    assert to_shadow_grasps(sample_candidates(sheet, camera, gpd_cfg,
                                              np.random.default_rng(0)), gpd_cfg).shape == (0, 11)


def test_shadow_candidates_keep_the_hand_above_the_table(box, camera, gpd_cfg):
    from graspwgan.baselines.gpd import hand_lowest_point, shadow_candidates
    cands, grasps = shadow_candidates(box, camera, gpd_cfg, np.random.default_rng(0))
    assert 0 < len(cands) == len(grasps)
    assert np.all(hand_lowest_point(grasps) >= gpd_cfg.shadow_table_clearance)
    np.testing.assert_allclose(grasps, to_shadow_grasps(cands, gpd_cfg))
