"""Grasp trials and the evaluation engine: the simulator must be right before it judges."""

from __future__ import annotations

import dataclasses
import json
import multiprocessing
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from typer.testing import CliRunner

from graspwgan.baselines.planner import plan_grasps
from graspwgan.cli import app
from graspwgan.core.config import load_section
from graspwgan.core.errors import WorkerPoolError
from graspwgan.core.grasp import make_grasp
from graspwgan.core.params import EngineConfig, HandConfig, PlannerConfig, SimulationConfig
from graspwgan.core.rotations import quat_canonical, quat_to_mat
from graspwgan.scene.spec import PrimitiveObject
from graspwgan.sim.engine import evaluate_trials, trial_engine
from graspwgan.sim.hand import HandIndex, compile_hand_scene
from graspwgan.sim.trial import grasp_type_name, run_trial
from graspwgan.sim.worker import CRASH_ENV
from tests.conftest import PARAMS

TOP_K = 2  # the planner's top 2 per object, as the paper labels (params-paper-recipe.yaml)

BOX = PrimitiveObject("box", "box", (0.05, 0.06, 0.07), 400 * 0.05 * 0.06 * 0.07, 1.0)


@pytest.fixture(scope="module")
def cfgs():
    return (load_section(PARAMS, "hand", HandConfig),
            load_section(PARAMS, "simulation", SimulationConfig),
            load_section(PARAMS, "planner", PlannerConfig))


@pytest.fixture(scope="module")
def box_grasp(cfgs):
    return plan_grasps(BOX, cfgs[2], TOP_K)[0]


def test_palm_frame_matches_docstring(cfgs):
    m = compile_hand_scene(BOX, cfgs[0])
    ix = HandIndex.of(m)
    palm = m.geom("robot0:C_palm0")
    assert palm.bodyid[0] == ix.palm_body
    assert palm.pos[1] - palm.size[1] == pytest.approx(-0.0111, abs=1e-3)  # surface at -y
    assert m.body("robot0:ffknuckle").pos[2] > 0.09  # fingers along +z
    assert m.body("robot0:ffknuckle").pos[0] > 0 > m.body("robot0:lfmetacarpal").pos[0]  # +x


def test_trial_model_leaves_out_only_the_hand_s_visual_meshes(cfgs):
    """What the physics reads is the same with and without the visual shells: masses,
    inertias, the initial state's mass matrix, and the set of geoms that can collide."""
    physics, visual = (compile_hand_scene(BOX, cfgs[0], 0.3, visual=v) for v in (False, True))
    assert physics.nmesh < visual.nmesh and physics.ngeom < visual.ngeom
    for name in ("body_mass", "body_inertia", "body_ipos", "body_iquat", "qpos0", "dof_M0",
                 "dof_invweight0", "body_invweight0"):
        assert np.array_equal(getattr(physics, name), getattr(visual, name)), name
    assert physics.stat.meaninertia == visual.stat.meaninertia

    def colliding(m):
        return [m.geom(i).name for i in range(m.ngeom)
                if m.geom_contype[i] or m.geom_conaffinity[i]]
    assert colliding(physics) == colliding(visual)


def test_a_trial_is_the_same_without_the_visual_meshes(cfgs, box_grasp):
    """The records, to the bit, of a held grasp with its pushes and of a miss."""
    from graspwgan.sim.trial import Trial

    miss = box_grasp.copy()
    miss[0] += 0.03
    for grasp in (box_grasp, miss):
        outs = [repr(Trial(compile_hand_scene(BOX, cfgs[0], 0.0, visual=v), grasp, cfgs[1])
                     .run().as_dict()) for v in (False, True)]
        assert outs[0] == outs[1]


def test_planner_grasp_lifts_box(cfgs, box_grasp):
    out = run_trial(BOX, box_grasp, cfgs[0], cfgs[1])
    assert out.success, out
    assert out.lift_height > cfgs[1].success_lift


def test_same_grasp_20cm_off_is_not_lifted(cfgs, box_grasp):
    g = box_grasp.copy()
    g[0] += 0.20
    out = run_trial(BOX, g, cfgs[0], cfgs[1])
    assert (out.success, out.reason) == (False, "not_lifted")


def test_grasp_below_table_is_start_collision_naming_both_geoms(cfgs, box_grasp):
    g = box_grasp.copy()
    g[2] = -0.03
    out = run_trial(BOX, g, cfgs[0], cfgs[1])
    assert out.reason == "start_collision"
    assert "table and robot0:" in out.detail or "robot0:" in out.detail and "table" in out.detail


def test_pose_inside_the_object_is_an_approach_collision(cfgs, box_grasp):
    """The hand starts clear, 5 cm back along the palm normal, and on the way in it meets
    the object before the grasp pose: the path collides, whatever a placed hand would do."""
    g = box_grasp.copy()
    g[:3] += quat_to_mat(g[3:7]) @ np.array([0.0, -0.05, 0.0])  # 5 cm deeper, into the box
    out = run_trial(BOX, g, cfgs[0], cfgs[1])
    assert (out.success, out.reason) == (False, "approach_collision"), out
    assert "robot0:" in out.detail and ("object" in out.detail or "table" in out.detail)
    placed = dataclasses.replace(cfgs[1], approach_distance=0.0)
    assert run_trial(BOX, g, cfgs[0], placed).reason == "start_collision"


def test_firm_success_records_how_it_holds(cfgs, box_grasp):
    out = run_trial(BOX, box_grasp, cfgs[0], cfgs[1])
    sim = cfgs[1]
    assert out.success and out.opposed and "th" in out.contacts.split(",")
    assert out.hold_slip <= sim.max_hold_slip and out.final_speed <= sim.max_final_speed
    assert out.disturb_success and out.disturb_fail == ""
    assert 0 < out.disturb_shift <= sim.disturb_max_shift
    pushes = 6 * sim.disturb_time
    assert out.sim_time == pytest.approx(sim.settle_time + sim.approach_time + sim.close_time
                                         + sim.lift_time + sim.hold_time + pushes, abs=0.05)
    quiet = run_trial(BOX, box_grasp, cfgs[0], dataclasses.replace(sim, disturbance=False))
    assert quiet.success and not quiet.disturb_success and quiet.disturb_shift == 0.0


def test_a_strong_push_breaks_the_grip(cfgs, box_grasp):
    strong = dataclasses.replace(cfgs[1], disturb_force=30.0)
    out = run_trial(BOX, box_grasp, cfgs[0], strong)
    assert out.success and not out.disturb_success
    assert out.disturb_fail in {"+x", "-x", "+y", "-y", "+z", "-z"}


def test_hand_friction_is_the_friction_of_hand_contacts(cfgs, box_grasp):
    """With priority 1 a hand contact gets `hand.friction` even when the object's is higher;
    at priority 0 MuJoCo takes the larger of the two and a lower hand value has no effect."""
    def contact_friction(hand_cfg) -> set[float]:
        from graspwgan.sim.trial import Trial, compiled_model

        trial = Trial(compiled_model(BOX, 0.0, hand_cfg), box_grasp, cfgs[1])
        frictions: set[float] = set()

        def grab(name, d):
            obj = trial.ix.object_geoms
            for c in d.contact[: d.ncon]:
                if (c.geom1 in obj) != (c.geom2 in obj) and \
                        {c.geom1, c.geom2} & set(trial.ix.hand_geoms):
                    frictions.add(round(float(c.friction[0]), 3))

        trial.on_moment = grab
        trial.run()
        return frictions

    assert contact_friction(dataclasses.replace(cfgs[0], friction=0.5, priority=1)) == {0.5}
    assert contact_friction(dataclasses.replace(cfgs[0], friction=0.7, priority=1)) == {0.7}
    assert contact_friction(dataclasses.replace(cfgs[0], friction=0.5, priority=0)) == {1.0}


def test_lift_judge_profile_is_the_earlier_judge(tmp_path):
    """params-lift-judge.yaml restores the earlier protocol: placed hand, linear lift, 0.4 s
    hold, lenient success, no pushes; a lagging grasp that the firm judge calls `slipped`
    succeeds there. (The firm side runs with the profile's servos too, so only the judge and
    the physics differ: under Shadow's controllers that grasp holds firmly.)"""
    from graspwgan.core.config import read_yaml
    from graspwgan.core.params import Params
    from graspwgan.core.profiles import write_profile
    from tests.conftest import REPO

    merged = tmp_path / "params.yaml"
    write_profile(PARAMS, read_yaml(REPO / "params-lift-judge.yaml"), merged)
    old = Params.load(merged)
    assert (old.simulation.judge, old.simulation.approach_distance, old.simulation.motion,
            old.simulation.disturbance, old.hand.priority) == ("lift", 0.0, "linear", False, 0)
    assert old.hand.servos == old.planner.profile_servos == "model"
    heavy = PrimitiveObject("c6", "cylinder", (0.06, 0.06, 0.12),
                            600 * np.pi * 0.03**2 * 0.12, 1.0)
    grasp = plan_grasps(heavy, old.planner, 1)[0]
    firm = Params.load(PARAMS).with_servos(old.hand.servos)
    now = run_trial(heavy, grasp, firm.hand, firm.simulation)
    before = run_trial(heavy, grasp, old.hand, old.simulation)
    assert (now.success, now.reason) == (False, "slipped")
    assert before.success and not before.disturb_success


@pytest.mark.parametrize("change", ["nan", "quat", "type", "far", "shape"])
def test_invalid_grasps_are_not_simulated(cfgs, box_grasp, change):
    g = box_grasp.copy()
    if change == "nan":
        g[1] = np.nan
    elif change == "quat":
        g[3:7] *= 1.5
    elif change == "type":
        g[7:] = 0.25
    elif change == "far":
        g[0] = 3.0
    else:
        g = g[:9]
    out = run_trial(BOX, g, cfgs[0], cfgs[1])
    assert (out.reason, out.sim_time) == ("invalid_grasp", 0.0)
    assert out.detail


def test_a_method_that_proposes_no_grasp_counts_for_no_grasp_type(cfgs, box_grasp):
    """A NaN stand-in grasp (a planner that declines the object) is `none`, not the type an
    argmax of NaNs would pick (two_finger_precision), so per-type rates stay honest."""
    no_grasp = np.full(11, np.nan)
    records = evaluate_trials([BOX, BOX], np.stack([box_grasp, no_grasp]), None, cfgs[1],
                              cfgs[0], workers=1)
    assert records["grasp_type"].tolist() == [grasp_type_name(box_grasp), "none"]
    assert records["reason"].iloc[1] == "invalid_grasp"


def test_random_grasps_rarely_succeed(cfgs):
    rng = np.random.default_rng(1)
    wins = 0
    for _ in range(20):
        pos = rng.uniform([-0.12, -0.12, 0.03], [0.12, 0.12, 0.2])
        g = make_grasp(pos, quat_canonical(rng.normal(size=4)), int(rng.integers(4)))
        wins += run_trial(BOX, g, cfgs[0], cfgs[1]).success
    assert wins <= 2


def _batch(cfgs):
    objs = [BOX, PrimitiveObject("s", "sphere", (0.07,) * 3, 400 * np.pi / 6 * 0.07**3, 1.0),
            PrimitiveObject("c", "cylinder", (0.05, 0.05, 0.12), 400 * np.pi * 0.025**2 * 0.12,
                            1.0)]
    pairs = [(o, g) for o in objs for g in plan_grasps(o, cfgs[2], TOP_K)]
    far = pairs[0][1].copy()
    far[0] += 0.2
    pairs += [(BOX, far)]
    return [o for o, _ in pairs], np.array([g for _, g in pairs])


def test_early_stop_gives_full_length_outcomes(cfgs):
    hand, sim, _ = cfgs
    objs, grasps = _batch(cfgs)
    full = dataclasses.replace(sim, early_stop=False)
    for o, g in zip(objs, grasps, strict=True):
        a, b = run_trial(o, g, hand, sim), run_trial(o, g, hand, full)
        assert (a.success, a.reason) == (b.success, b.reason)


def test_one_and_two_workers_identical_and_crash_retried(cfgs, tmp_path, monkeypatch):
    hand, sim, _ = cfgs
    sim = dataclasses.replace(sim, chunk_size=2)
    objs, grasps = _batch(cfgs)
    yaws = np.linspace(0, 1, len(objs))
    one = evaluate_trials(objs, grasps, yaws, sim, hand, workers=1)
    monkeypatch.setenv(CRASH_ENV, f"once:{tmp_path / 'crashed'}")
    two = evaluate_trials(objs, grasps, yaws, sim, hand, workers=2)
    assert (tmp_path / "crashed").exists()  # a worker really died and its chunk was rerun
    assert one.equals(two)
    assert list(one["trial"]) == list(range(len(objs)))


def test_a_pool_that_cannot_start_is_an_error_not_failed_trials(cfgs, monkeypatch):
    """Workers that die before any trial ends must stop the run with one line naming the
    cause, not record every trial as a failure."""
    hand, sim, _ = cfgs
    objs, grasps = _batch(cfgs)
    monkeypatch.setenv(CRASH_ENV, "always")
    sim = dataclasses.replace(sim, chunk_size=1, max_retries=1)
    with pytest.raises(WorkerPoolError, match="finished no trial in 2 attempts"):
        evaluate_trials(objs[:2], grasps[:2], None, sim, hand, workers=2)


def test_workers_do_not_rerun_the_main_module(tmp_path):
    """A spawned worker does not run the starting script again (a stage's imports cost ~5 s
    and ~380 MB a worker), so a script without a main guard works, and its top level runs
    once however many pools and workers a `trial_engine` block uses."""
    script = tmp_path / "unguarded.py"
    script.write_text(textwrap.dedent(f"""
        import dataclasses
        from pathlib import Path
        from graspwgan.core.params import Params
        from graspwgan.scene.spec import PrimitiveObject
        from graspwgan.sim.engine import evaluate_trials, trial_engine
        with open("ran", "a") as f:
            f.write("ran\\n")
        p = Params.load({str(PARAMS)!r})
        box = PrimitiveObject("b", "box", (0.05, 0.05, 0.05), 0.1, 1.0)
        sim = dataclasses.replace(p.simulation, chunk_size=1)
        grasps = [[0, 0, 0.2, 1, 0, 0, 0, 1, 0, 0, 0]] * 2
        evaluate_trials([box, box], grasps, None, sim, p.hand, workers=2)
        with trial_engine(p.engine):
            for _ in range(2):
                evaluate_trials([box, box], grasps, None, sim, p.hand, workers=2)
        print("RECORDED")
    """))
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "RECORDED" in proc.stdout
    assert (tmp_path / "ran").read_text() == "ran\n"


def test_a_block_keeps_its_workers_and_stops_them_at_its_end(cfgs):
    """Inside `trial_engine` the calls share one set of workers (each pays no start), and
    none is left once the block ends; the records are the same as without a block."""
    hand, sim, _ = cfgs
    sim = dataclasses.replace(sim, chunk_size=2)
    objs, grasps = _batch(cfgs)
    alone = evaluate_trials(objs, grasps, None, sim, hand, workers=2)
    assert not multiprocessing.active_children()
    with trial_engine(EngineConfig()):
        first = evaluate_trials(objs, grasps, None, sim, hand, workers=2)
        workers = {p.pid for p in multiprocessing.active_children()}
        second = evaluate_trials(objs, grasps, None, sim, hand, workers=2)
        assert {p.pid for p in multiprocessing.active_children()} == workers
    assert len(workers) == 2
    assert not multiprocessing.active_children()
    assert alone.equals(first) and alone.equals(second)


def test_cli_simulate_prints_outcome():
    res = CliRunner().invoke(app, ["simulate", "--shape", "box", "--size", "0.05", "0.06", "0.07",
                                   "--planner-rank", "0"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    assert out["success"] is True and out["reason"] is None


def test_diverging_simulation_is_unstable_not_a_crash(cfgs, box_grasp, monkeypatch):
    """Non-finite after a block of chunks stepped in C: the block is undone and stepped chunk
    by chunk, which finds the chunk that diverged."""
    import graspwgan.sim.blocks as blocks
    import graspwgan.sim.trial as trial

    real_step, real_rollout = trial.mujoco.mj_step, blocks.rollout.rollout

    def diverge(m, d, nstep=1):
        real_step(m, d, nstep=nstep)
        if d.time > 0.3:
            d.qvel[0] = np.nan

    def diverge_block(model, data, *args, **kwargs):
        out = real_rollout(model, data, *args, **kwargs)
        if data[0].time > 0.3:
            data[0].qvel[0] = np.nan
        return out

    monkeypatch.setattr(trial.mujoco, "mj_step", diverge)
    monkeypatch.setattr(blocks.rollout, "rollout", diverge_block)
    out = run_trial(BOX, box_grasp, cfgs[0], cfgs[1])
    assert (out.success, out.reason) == (False, "unstable")
    assert "non-finite" in out.detail


def test_render_key_moments(tmp_path):
    import os
    import subprocess
    import sys

    png = tmp_path / "trial.png"
    cmd = [sys.executable, "-m", "graspwgan.cli", "simulate", "--size", "0.05", "0.06", "0.07",
           "--planner-rank", "0", "--params", str(PARAMS), "--render", str(png)]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120,
                         env={**os.environ, "MUJOCO_GL": "egl"})
    if res.returncode != 0 and "MUJOCO_GL" in res.stderr + res.stdout:
        pytest.skip("no EGL on this machine: " + res.stderr[-200:])
    assert res.returncode == 0, res.stderr
    assert png.stat().st_size > 10_000
