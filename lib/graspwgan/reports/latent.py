"""The latent-space study (paper Fig. 3): a grid over two latent dimensions mapped to grasps.

For each chosen test object, z varies over a G×G grid in dimensions (a, b) with the other
dimensions fixed; each grid grasp is simulated. The paper describes the map as locally linear
and partitioned into grasp types at z_i = 0; here that is measured:

- local linearity: for grid neighbours, the change of grasp per unit change of z — position
  (m) and approach direction (degrees) — inside a sign region vs across a sign change;
- type separation: purity of grasp types in each sign quadrant (share of its majority type),
  and the share of neighbour type changes that sit on a sign change of z_a or z_b.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspwgan.core.atomic import atomic_file
from graspwgan.core.errors import ConfigError
from graspwgan.core.grasp import GRASP_TYPES, grasp_type_index
from graspwgan.core.params import LatentConfig, Params
from graspwgan.core.progress import console
from graspwgan.gan.sampling import sample_grasps, types_to_one_hot
from graspwgan.reports.render import RenderUnavailableError, render_trial
from graspwgan.reports.table1 import approach_directions
from graspwgan.scene.depth import render_depth
from graspwgan.sim.engine import evaluate_trials


def latent_grid(cfg: LatentConfig, latent_dim: int) -> tuple[np.ndarray, np.ndarray]:
    """Grid latents (G*G, latent_dim), row-major with z_a down rows; and the axis values."""
    if max(cfg.dims) >= latent_dim:
        raise ConfigError(f"latent.dims {cfg.dims} exceed the model's latent_dim {latent_dim}")
    axis = np.linspace(-1.0, 1.0, cfg.grid)
    za, zb = np.meshgrid(axis, axis, indexing="ij")
    z = np.full((cfg.grid * cfg.grid, latent_dim), cfg.fixed_value)
    z[:, cfg.dims[0]] = za.ravel()
    z[:, cfg.dims[1]] = zb.ravel()
    return z, axis


def _neighbour_pairs(g: int) -> list[tuple[int, int, bool]]:
    """(i, j, crosses_sign) for horizontally and vertically adjacent grid cells."""
    axis = np.linspace(-1.0, 1.0, g)
    pairs = []
    for r in range(g):
        for c in range(g):
            if c + 1 < g:
                pairs.append((r * g + c, r * g + c + 1, bool(axis[c] * axis[c + 1] < 0)))
            if r + 1 < g:
                pairs.append((r * g + c, (r + 1) * g + c, bool(axis[r] * axis[r + 1] < 0)))
    return pairs


def latent_metrics(grasps: np.ndarray, grid: int) -> dict[str, float]:
    """Local linearity and type separation of one object's grid of grasps (G*G, 11)."""
    step = 2.0 / (grid - 1)
    app = approach_directions(grasps)
    types = grasp_type_index(grasps)
    within_p, across_p, within_a, across_a = [], [], [], []
    changes, changes_on_sign = 0, 0
    for i, j, crosses in _neighbour_pairs(grid):
        dp = np.linalg.norm(grasps[i, :3] - grasps[j, :3]) / step
        da = np.degrees(np.arccos(np.clip(app[i] @ app[j], -1, 1))) / step
        (across_p if crosses else within_p).append(dp)
        (across_a if crosses else within_a).append(da)
        if types[i] != types[j]:
            changes += 1
            changes_on_sign += crosses
    half = grid // 2
    quadrants = types.reshape(grid, grid)
    purity = [np.bincount(q.ravel(), minlength=len(GRASP_TYPES)).max() / q.size
              for q in (quadrants[:half, :half], quadrants[:half, half:],
                        quadrants[half:, :half], quadrants[half:, half:])]
    return {
        "pos_per_z_within_m": float(np.mean(within_p)),
        "pos_per_z_across_m": float(np.mean(across_p)),
        "approach_per_z_within_deg": float(np.mean(within_a)),
        "approach_per_z_across_deg": float(np.mean(across_a)),
        "quadrant_type_purity": float(np.mean(purity)),
        "type_changes": float(changes),
        "type_changes_on_sign_share": float(changes_on_sign / changes) if changes else 1.0,
    }


def plot_latent_map(grasps: np.ndarray, success: np.ndarray, axis: np.ndarray, title: str,
                    dims: tuple[int, int], path) -> None:
    """Panels over the grid: grasp type, approach azimuth, approach elevation, success; a
    panel that is the same everywhere is named in the title instead."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    g = len(axis)
    app = approach_directions(grasps)
    panels = [
        ("grasp type", grasp_type_index(grasps), ListedColormap(
            ["#1b9e77", "#d95f02", "#7570b3", "#e7298a"]), (-0.5, len(GRASP_TYPES) - 0.5)),
        ("approach azimuth (deg)", np.degrees(np.arctan2(app[:, 1], app[:, 0])), "twilight",
         (-180, 180)),
        ("approach angle below horizontal (deg)",
         np.degrees(np.arcsin(np.clip(-app[:, 2], -1, 1))),
         "viridis", (-90, 90)),
        ("lift success", success.astype(float), ListedColormap(["#bbbbbb", "#2ca02c"]), (0, 1)),
    ]
    shown, constant = split_constant_panels(panels)
    fig, axes = plt.subplots(1, len(shown), figsize=(4 * len(shown), 4.2), squeeze=False)
    extent = (axis[0], axis[-1], axis[-1], axis[0])
    for ax, (name, values, cmap, (lo, hi)) in zip(axes[0], shown, strict=True):
        im = ax.imshow(values.reshape(g, g), cmap=cmap, vmin=lo, vmax=hi, extent=extent)
        ax.axhline(0, color="k", lw=0.8)
        ax.axvline(0, color="k", lw=0.8)
        ax.set_title(name)
        ax.set_xlabel(f"z[{dims[1]}]")
        ax.set_ylabel(f"z[{dims[0]}]")
        bar = fig.colorbar(im, ax=ax, fraction=0.046)
        if name == "grasp type":
            bar.set_ticks(range(len(GRASP_TYPES)))
            bar.set_ticklabels(["2-finger", "3-finger", "all-finger", "power"])
    fig.suptitle(title + (f"\nthe same over the whole grid: {'; '.join(constant)}"
                          if constant else ""))
    fig.tight_layout()
    with atomic_file(path) as tmp:
        fig.savefig(tmp, dpi=90, format="png")
    plt.close(fig)


def split_constant_panels(panels: list[tuple]) -> tuple[list[tuple], list[str]]:
    """The panels whose values vary over the grid, and a 'name = value' note for each one that
    does not: a one-colour panel says nothing its title could not. At least one panel stays."""
    varies = [bool(np.ptp(values) > 1e-6) for _, values, *_ in panels]
    varying = [p for p, v in zip(panels, varies, strict=True) if v]
    constant = [f"{name} = {_panel_value(name, values[0])}"
                for (name, values, *_), v in zip(panels, varies, strict=True) if not v]
    return (varying or panels[:1]), (constant if varying else constant[1:])


def _panel_value(name: str, value: float) -> str:
    if name == "grasp type":
        return GRASP_TYPES[int(value)]
    if name == "lift success":
        return "success" if value else "failure"
    return f"{value:.0f}"


def pick_objects(objects: list, per_shape: int) -> list:
    """The first `per_shape` objects of each shape, in table order."""
    picked, seen = [], {}
    for obj in objects:
        if seen.get(obj.shape, 0) < per_shape:
            picked.append(obj)
            seen[obj.shape] = seen.get(obj.shape, 0) + 1
    return picked


def latent_study(objects: list, generator, params: Params, fig_dir: Path,
                 progress: bool = True) -> tuple[dict, dict[str, np.ndarray]]:
    """Grid grasps of each picked object simulated and plotted; metrics per object and mean
    (params sections: latent, camera, simulation, hand)."""
    cfg, cam, sim_cfg, hand_cfg = params.latent, params.camera, params.simulation, params.hand
    picked = pick_objects(objects, cfg.objects_per_shape)
    z, axis = latent_grid(cfg, generator.cfg.latent_dim)
    images = np.stack([render_depth(o, cam) for o in picked])
    grasps = types_to_one_hot(sample_grasps(generator, images, z=z))
    n = len(z)
    sim = evaluate_trials([o for o in picked for _ in range(n)], grasps.reshape(-1, 11), None,
                          sim_cfg, hand_cfg, progress=progress)
    success = sim["success"].to_numpy().reshape(len(picked), n)
    per_object, grids = {}, {}
    for k, obj in enumerate(picked):
        m = latent_metrics(grasps[k], cfg.grid)
        m["success_rate"] = float(success[k].mean())
        per_object[obj.object_id] = m
        grids[obj.object_id] = grasps[k]
        plot_latent_map(grasps[k], success[k], axis, f"{obj.object_id} ({obj.shape}, "
                        f"{' x '.join(f'{100 * s:.1f}' for s in obj.size)} cm)",
                        tuple(cfg.dims), Path(fig_dir) / f"latent_{obj.object_id}.png")
        per_object[obj.object_id]["rendered"] = render_examples(
            obj, grasps[k], cfg.render_examples, hand_cfg, sim_cfg,
            Path(fig_dir) / f"latent_{obj.object_id}")
    keys = [k for k in next(iter(per_object.values())) if k != "rendered"]
    mean = {k: float(np.mean([m[k] for m in per_object.values()])) for k in keys}
    return {"mean": mean, "objects": per_object}, grids


def example_cells(grasps: np.ndarray, k: int) -> list[int]:
    """Up to `k` grid cells to picture: the first cell of each grasp type, then evenly spaced."""
    types = grasp_type_index(grasps)
    cells = [int(np.argmax(types == t)) for t in np.unique(types)][:k]
    for c in np.linspace(0, len(grasps) - 1, k).astype(int):
        if len(cells) >= k:
            break
        if int(c) not in cells:
            cells.append(int(c))
    return sorted(cells)


def render_examples(obj, grasps: np.ndarray, k: int, hand_cfg, sim_cfg, stem) -> int:
    """Pictures of the trials of a few grid grasps (`<stem>_cell<i>.png`); how many were made.

    Without an OpenGL backend the pictures are skipped with a warning naming the packages to
    install: they illustrate the maps, the numbers do not depend on them.
    """
    made = 0
    for cell in example_cells(grasps, k) if k else []:
        try:
            render_trial(obj, grasps[cell], hand_cfg, sim_cfg, f"{stem}_cell{cell:03d}.png")
            made += 1
        except RenderUnavailableError as exc:
            console.print(f"[yellow]latent: no trial pictures: {exc}")
            break
    return made
