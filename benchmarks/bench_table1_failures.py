"""Where Table 1's grasps fail: success by object width for every method, the GAN's top-1 by
grasp type and shape against the widths its labels hold that type at, and its points against
the Baseline by shape and the type it drew (paired, both protocols).

The 32x32 depth image sees the object at about 1 cm a pixel, so a generator can place a type
on objects a little wider than any of its labels; this says how often that happens and how
those grasps end. Reads the evaluation's records, no simulation (`dvc repro
evaluate_primitives` first):

    python benchmarks/bench_table1_failures.py [--trials data/evaluation/primitives_trials.parquet]
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import typer

from graspwgan.core.grasp import GRASP_TYPES

WIDTHS = [0.0, 0.04, 0.06, 0.075, 0.09, 1.0]  # m: the narrower footprint extent


def with_widths(trials: pd.DataFrame, objects: pd.DataFrame) -> pd.DataFrame:
    """The trials with each object's narrower footprint extent (`width`) and its bin."""
    width = objects.set_index("object_id")[["size_x", "size_y"]].min(axis=1).rename("width")
    out = trials.join(width, on="object_id")
    return out.assign(bin=pd.cut(out["width"], WIDTHS))


def by_width(trials: pd.DataFrame) -> pd.DataFrame:
    """Success (%) per width bin and method, and the objects in each bin."""
    table = 100 * trials.pivot_table(index="bin", columns="method", values="success",
                                     aggfunc="mean", observed=True)
    return table.round(1).assign(objects=trials.groupby("bin", observed=True)["object_id"]
                                 .nunique())


def gan_failures(trials: pd.DataFrame) -> pd.DataFrame:
    """The GAN's top-1 failures per width bin and shape."""
    gan = trials[(trials["method"] == "gan") & ~trials["success"]]
    return gan.pivot_table(index="bin", columns="shape", values="object_id", aggfunc="count",
                           observed=True, fill_value=0)


def types_by_width(trials: pd.DataFrame, labels: pd.DataFrame) -> pd.DataFrame:
    """Per width bin, for the Baseline, the GAN's random sample and the training labels: the
    share of each grasp type (%) and how often the methods' grasps of it succeed (%). The
    random sample's success is these shares times these rates: where it takes a type that
    holds less often than the Baseline's, diversity costs top-1. The Baseline's shares are of
    the grasps it proposes (it declines the widest objects)."""
    rows = []
    for method in ("baseline", "gan"):
        part = trials[(trials["method"] == method) & (trials["grasp_type"] != "none")]
        for (b, kind), group in part.groupby(["bin", "grasp_type"], observed=True):
            total = (part["bin"] == b).sum()
            rows.append({"bin": b, "type": kind, f"{method} share": 100 * len(group) / total,
                         f"{method} success": 100 * group["success"].mean()})
    for (b, kind), group in labels.groupby(["bin", "grasp_type"], observed=True):
        rows.append({"bin": b, "type": kind,
                     "label share": 100 * len(group) / (labels["bin"] == b).sum()})
    table = pd.DataFrame(rows).groupby(["bin", "type"], observed=True).first()
    return table.round(1).astype(object).fillna("-")


def outside_labels(trials: pd.DataFrame, labels: pd.DataFrame) -> pd.DataFrame:
    """The GAN's top-1 per grasp type and shape: trials, success, how many fall outside the
    widths of the training labels of that type and shape (none such: all outside) and how many
    of those succeed, and the commonest failure."""
    gan = trials[trials["method"] == "gan"]
    rows = []
    for (kind, shape), part in gan.groupby(["grasp_type", "shape"]):
        held = labels[(labels["grasp_type"] == kind) & (labels["shape"] == shape)]["width"]
        out = ((part["width"] > held.max()) | (part["width"] < held.min()) if len(held)
               else pd.Series(True, index=part.index))
        fails = part.loc[~part["success"], "reason"]
        rows.append({"grasp_type": kind, "shape": shape, "trials": len(part),
                     "success %": round(100 * part["success"].mean(), 1),
                     "label widths (cm)": (f"{100 * held.min():.1f}-{100 * held.max():.1f}"
                                           if len(held) else "none"),
                     "outside": int(out.sum()),
                     "outside succeed": int(part.loc[out, "success"].sum()),
                     "commonest failure": fails.mode().iat[0] if len(fails) else "-"})
    return pd.DataFrame(rows)


def paired_by_type(trials: pd.DataFrame) -> pd.DataFrame:
    """The GAN's random sample against the Baseline on the same objects, split by shape and
    the type the GAN drew: the objects where one of the two succeeds and the other fails
    (`objects`) and the GAN's net count there (`net`: + where the GAN alone succeeds), under
    both protocols. The nets sum to Table 1's paired difference times the objects: where the
    random sample loses its points."""
    base = trials[trials["method"] == "baseline"].set_index("object_id")
    gan = trials[trials["method"] == "gan"].set_index("object_id").loc[base.index]
    rows = {}
    for column, name in (("success", "lift and hold"), ("disturb_success", "with the pushes")):
        diff = gan[column].astype(int) - base[column].astype(int)
        part = pd.DataFrame({"shape": gan["shape"], "gan type": gan["grasp_type"], "d": diff})
        part = part[part["d"] != 0].groupby(["shape", "gan type"])["d"]
        rows[f"{name}: net"] = part.sum()
        rows[f"{name}: objects"] = part.size()
    return pd.DataFrame(rows).fillna(0).astype(int)


def main(trials: Path = Path("data/evaluation/primitives_trials.parquet"),
         objects: Path = Path("data/primitives/objects.parquet"),
         labels: Path = Path("data/labels/primitives.parquet")) -> None:
    objs = pd.read_parquet(objects)
    records = with_widths(pd.read_parquet(trials), objs)
    lab = with_widths(pd.read_parquet(labels), objs).join(
        objs.set_index("object_id")["shape"], on="object_id")
    lab = lab.assign(grasp_type=[GRASP_TYPES[int(t)] for t in lab["grasp_type"]])
    print("success % by the object's narrower footprint extent (m):")
    print(by_width(records).to_string())
    print("\nthe GAN's top-1 failures by width and shape:")
    print(gan_failures(records).to_string())
    for shape in ("box", "cylinder", "sphere"):
        print(f"\n{shape}s' grasp types by width: the Baseline's and the GAN's random sample's "
              "share and success (%), the labels' share (%):")
        print(types_by_width(records[records["shape"] == shape],
                             lab[lab["shape"] == shape]).to_string())
    print("\nthe GAN's top-1 by grasp type and shape, against its training labels' widths:")
    table = outside_labels(records, lab)
    print(table.to_string(index=False))
    out, won = table["outside"].sum(), table["outside succeed"].sum()
    print(f"outside the labels' widths: {out} of {table['trials'].sum()} top-1 grasps, "
          f"{won} of them succeed ({100 * won / max(out, 1):.1f} %)")
    print("\nthe GAN's random sample against the Baseline, paired, by shape and the GAN's type "
          "(objects where exactly one succeeds; net: + where only the GAN does):")
    paired = paired_by_type(records)
    print(paired.to_string())
    print("net, all objects: " + ", ".join(f"{c.split(':')[0]} {paired[c].sum():+d}"
                                           for c in paired.columns if c.endswith("net")))


if __name__ == "__main__":
    typer.run(main)
