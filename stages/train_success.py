"""Stage train_success: the success ranker of the primitives GAN's samples, and the hold head
of its type draw, learned from the generator's own samples of the training objects, simulated."""

from pathlib import Path

import numpy as np
import typer

from graspwgan.baselines.ranker import save_ranker
from graspwgan.core.atomic import write_json, write_parquet
from graspwgan.core.params import Params
from graspwgan.core.progress import make_progress, summary
from graspwgan.core.runner import run_app
from graspwgan.gan.holding import hold_head_from_samples, save_hold_head
from graspwgan.gan.sampling import load_generator
from graspwgan.gan.success import fit_success_ranker, simulate_samples, success_config
from graspwgan.objects.datasets import load_split
from graspwgan.sim.engine import trial_engine

app = typer.Typer(add_completion=False)


@app.command(help=__doc__)
def main(params: Path = Path("params.yaml"), model: Path = Path("models/primitives"),
         out: Path = Path("models/success/primitives.pt"),
         hold_out: Path = Path("models/success/hold.pt"),
         metrics_out: Path = Path("reports/metrics/success.json")) -> None:
    p = Params.load(params)
    cfg = success_config(p.train_success, p.camera)
    generator, _ = load_generator(model, sampling=p.sampling)
    objects = load_split("primitives", "train")
    with trial_engine(p.engine):
        data = simulate_samples(objects, generator, cfg, p.camera, p.simulation, p.hand)
    with make_progress() as progress:
        task = progress.add_task("train_success", total=cfg.ranker.epochs)

        def on_epoch(epoch: int, loss: float) -> None:
            progress.update(task, completed=epoch, description=f"train_success loss={loss:.3f}")

        net, metrics = fit_success_ranker(data, cfg, on_epoch)
    hold, metrics["hold_head"] = hold_head_from_samples(generator, data, cfg.validation_share,
                                                        cfg.seed, cfg.hold_head)
    trials = data.trials.assign(grasp=data.trials["grasp"].map(lambda g: np.asarray(g).tolist()))
    write_parquet(trials, "data/evaluation/success_trials.parquet")
    save_ranker(net, out, {"metrics": metrics})
    save_hold_head(hold, hold_out, metrics["hold_head"])
    write_json(metrics, metrics_out)
    lift = 100 * trials["success"].mean()
    held = metrics.get("held_out", {})

    def pct(key: str) -> float:
        return 100 * held.get(key, float("nan"))

    summary(f"train_success: {len(trials)} simulated samples ({lift:.1f}% lift), target "
            f"{cfg.target}; held-out objects: AUC {held.get('auc', float('nan')):.2f}, its pick "
            f"lifts {pct('pick_success'):.1f}% ({pct('pick_success_pushes'):.1f}% with the "
            f"pushes) against {pct('base_rate'):.1f}% ({pct('base_rate_pushes'):.1f}%) for a "
            f"random sample; hold head: held-out AUC "
            f"{metrics['hold_head'].get('held_out_auc', float('nan')):.2f} → {out}, {hold_out}")


if __name__ == "__main__":
    run_app(app)
