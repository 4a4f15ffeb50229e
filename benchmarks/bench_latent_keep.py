"""Table 1 with the GAN's latents off its seams: `evaluate_primitives.latent_keep` swept.

For each value the stage's library call runs on the pipeline's 600 test primitives at the
stage's yaws and latent seeds (planner, planner on the fitted shape, the GAN's random sample,
the critic's and the success ranker's pick of its 32 samples, and the success–coverage study),
with only the latents changed: each image's `n` latents are the lowest-Jacobian-norm share
`keep` of a larger seeded draw (graspwgan.gan.latents). The networks are those of the last
`dvc repro`; the success ranker was trained on samples drawn with keep 1. Writes each run's
whole report to `--out/latent_keep_<keep>.md` and prints one line of headline figures each.

    python benchmarks/bench_latent_keep.py [--keeps 0.5 --keeps 0.25 ...]
        [--out reports/latent_keep]
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import typer

from graspwgan.baselines.ranker import load_ranker
from graspwgan.core.atomic import write_text
from graspwgan.core.params import Params
from graspwgan.gan.sampling import load_critic, load_generator
from graspwgan.objects.datasets import load_split
from graspwgan.reports.table1 import evaluate_primitives, table1_markdown, table1_metrics
from graspwgan.sim.engine import trial_engine

PARAMS = Path(__file__).resolve().parents[1] / "params.yaml"


def headline(metrics: dict, keep: float, seconds: float) -> str:
    """One line: the GAN's random sample and the ranker's pick against the Baseline under
    both protocols, and what the 32 samples cover."""
    diff = metrics["minus_baseline"]

    def cell(method: str) -> str:
        d = diff[method]
        return " / ".join(f"{100 * d[p]['diff']:+.1f} ({100 * d[p]['low']:+.1f} to "
                          f"{100 * d[p]['high']:+.1f})" for p in ("lift", "disturbance"))

    cov, div = metrics.get("coverage", {}), metrics["gan_diversity"]
    n = div.get("samples_per_object", 32)
    return (f"keep {keep:g}: GAN {100 * metrics['gan']['total']:.1f}%, minus Baseline "
            f"{cell('gan')}; ranker's pick {cell('gan_ranked')}; coverage@{n} "
            f"{100 * cov.get(f'coverage_at_{n}', float('nan')):.1f}%, AUC by the critic "
            f"{cov.get('auc', float('nan')):.3f}, pooled by the ranker "
            f"{cov.get('ranked_pooled_auc', float('nan')):.3f}, successful types ratio "
            f"{cov.get('successful_types_ratio', float('nan')):.2f}, types where the reference "
            f"has >= 2 {cov.get('types_per_object_where_reference_has_2', float('nan')):.2f}, "
            f"distinct types {div['types_per_object']:.2f} ({seconds:.0f} s)")


KEEPS = typer.Option([1.0, 0.5, 0.25], help="latent_keep values, one run each")


def main(keeps: list[float] = KEEPS, out: Path = Path("reports/latent_keep")) -> None:
    params = Params.load(PARAMS)
    objects = load_split("primitives", "test")
    generator, _ = load_generator("models/primitives")
    critic = load_critic("models/primitives")
    success = load_ranker("models/success/primitives.pt")
    for keep in keeps:
        run = dataclasses.replace(params, evaluate_primitives=dataclasses.replace(
            params.evaluate_primitives, latent_keep=keep))
        start = time.perf_counter()
        with trial_engine(run.engine):
            records, div = evaluate_primitives(objects, generator, run, progress=False,
                                               critic=critic, success=success)
        seconds = time.perf_counter() - start
        write_text(table1_markdown(records, div), out / f"latent_keep_{keep:g}.md")
        print(headline(table1_metrics(records, div), keep, seconds), flush=True)


if __name__ == "__main__":
    typer.run(main)
