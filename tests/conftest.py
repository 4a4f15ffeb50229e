"""Shared fixtures: the repository's own params, loaded through the real config loader."""

from __future__ import annotations

from pathlib import Path

import pytest

from graspwgan.core.config import load_section
from graspwgan.core.params import CameraConfig

REPO = Path(__file__).resolve().parents[1]
PARAMS = REPO / "params.yaml"


@pytest.fixture(scope="session")
def camera() -> CameraConfig:
    return load_section(PARAMS, "camera", CameraConfig)
