"""The latent-space measures respond to the structure they claim to measure."""

import numpy as np
import pytest

from graspwgan.core.errors import ConfigError
from graspwgan.core.grasp import make_grasp
from graspwgan.core.params import LatentConfig
from graspwgan.reports.latent import latent_grid, latent_metrics, split_constant_panels

CFG = LatentConfig(objects_per_shape=1, grid=6, dims=(0, 1), fixed_value=0.0, render_examples=0)


def _grid_grasps(fn):
    z, _ = latent_grid(CFG, 2)
    return np.stack([fn(za, zb) for za, zb in z])


def test_partitioned_linear_map_scores_as_such():
    def fn(za, zb):  # linear position, type set by the sign quadrant
        t = 2 * (za > 0) + (zb > 0)
        return make_grasp([0.02 * za, 0.02 * zb, 0.1], [0, 1, 0, 0], int(t))

    m = latent_metrics(_grid_grasps(fn), CFG.grid)
    assert m["quadrant_type_purity"] == 1.0
    assert m["type_changes_on_sign_share"] == 1.0
    assert m["pos_per_z_within_m"] == pytest.approx(m["pos_per_z_across_m"], rel=1e-6)


def test_jump_at_sign_change_and_mixed_types_are_detected():
    rng = np.random.default_rng(0)

    def fn(za, zb):
        return make_grasp([0.05 * np.sign(za), 0.0, 0.1], [0, 1, 0, 0], int(rng.integers(4)))

    m = latent_metrics(_grid_grasps(fn), CFG.grid)
    assert m["pos_per_z_across_m"] > 10 * m["pos_per_z_within_m"]
    assert m["quadrant_type_purity"] < 0.8
    assert m["type_changes_on_sign_share"] < 0.5


def test_grid_config_is_checked():
    with pytest.raises(ConfigError, match="latent.grid"):
        LatentConfig(1, 5, (0, 1), 0.0, 0)
    with pytest.raises(ConfigError, match="latent_dim"):
        latent_grid(LatentConfig(1, 4, (0, 2), 0.0, 0), 2)


def test_a_one_colour_panel_is_named_in_the_title_not_drawn():
    grid = np.zeros(4)
    panels = [("grasp type", grid + 3, None, (0, 3)), ("approach azimuth (deg)", np.arange(4.0),
              None, (-180, 180)), ("lift success", grid, None, (0, 1))]
    shown, constant = split_constant_panels(panels)
    assert [p[0] for p in shown] == ["approach azimuth (deg)"]
    assert constant == ["grasp type = power", "lift success = failure"]
    shown, constant = split_constant_panels([panels[0], panels[2]])
    assert [p[0] for p in shown] == ["grasp type"] and constant == ["lift success = failure"]
