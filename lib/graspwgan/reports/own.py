"""evaluate_own@<name>: a folder of your own meshes as test objects of the trained YCB models.

The folder (`own_objects.<name>.root`: *.obj, *.stl, *.ply, any names, x `scale` metres per
unit) is prepared exactly as prep_ycb prepares a YCB mesh (unit check, convex parts, rest pose;
`prep_ycb`'s other settings), every usable mesh becomes a test object, and the YCB evaluation
runs on them unchanged: the YCB GAN, sample-and-rank (GPD + the ranker) and the planner on a
fitted superquadric, best of `evaluate_ycb.grasps` over `evaluate_ycb.yaws_per_object` seeded
scenes, simulated by the same judge. Masses follow `prep_ycb.masses` as for YCB: YCB's published
mass for a file named by its YCB id (e.g. 025_mug.obj), `prep_ycb.density` x volume otherwise.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from graspwgan.core.params import OwnObjectsConfig, Params, PrepYcbConfig
from graspwgan.objects.ycb import folder_sources, objects_from_table, prep_ycb
from graspwgan.reports.ycb import YcbGan, evaluate_ycb, median_timing, time_methods


@dataclass(frozen=True)
class OwnEvaluation:
    objects: pd.DataFrame  # the prepared objects' table, all of split "test"
    skipped: list[tuple[str, str]]  # (mesh, why) for meshes that could not be used
    trials: pd.DataFrame  # one row per simulated grasp, as data/evaluation/ycb_trials
    scenes: pd.DataFrame  # per (method, scene) outcomes, as data/evaluation/ycb_scenes
    timing: dict[str, float]


def own_prep_config(prep: PrepYcbConfig, own: OwnObjectsConfig) -> PrepYcbConfig:
    """prep_ycb's settings, reading every mesh of the folder."""
    n = len(folder_sources(Path(own.root)))
    return dataclasses.replace(prep, source="folder", root=own.root, scale=own.scale, names=(),
                               max_objects=n)


def evaluate_own(name: str, params: Params, gan: YcbGan, ranker, meshes_dir: Path,
                 progress: bool = True) -> OwnEvaluation:
    """Prepare `own_objects.<name>` into `meshes_dir` and evaluate the YCB methods on it (the
    YCB networks `gan`; params sections: own_objects, prep_ycb, evaluate_ycb, camera, gpd,
    fitting, planner, simulation, hand)."""
    cfg = own_prep_config(params.prep_ycb, params.own_objects[name])
    table, skipped = prep_ycb(cfg, meshes_dir, progress)
    table = table.assign(split="test")
    objects = objects_from_table(table, meshes_dir)
    trials, scenes = evaluate_ycb(objects, gan, ranker, params, progress)
    timing = median_timing([time_methods(o, gan.generator, ranker, params.evaluate_ycb,
                                         params.camera, params.gpd) for o in objects])
    return OwnEvaluation(table, skipped, trials, scenes, timing)
