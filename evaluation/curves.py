"""Learning curves over training seeds: a TensorBoard scalar of several run folders, binned by
step, as the mean over seeds with its 95 % Student-t band, and a baseline's level as a line::

    python -m evaluation.curves --out curves.png --baseline-level los=19.45 \
        --metric task/convergence_time_s runs/seed-0 runs/seed-1 ...

Training logs ``task/<metric>`` (the training episodes' own metrics, agents/callbacks.py) and,
with periodic evaluation, ``eval/<metric>``; each run's values are averaged within each of
``--bins`` equal step intervals, so runs logged at different steps share one axis.
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from pathlib import Path

import numpy as np

from evaluation import EvaluationError
from evaluation.arguments import OneLineParser, positive
from evaluation.statistics import t_half_width


def scalar_series(run_dir: Path, tag: str) -> tuple[np.ndarray, np.ndarray]:
    """(steps, values) of the TensorBoard scalar ``tag`` over every session of a run folder."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    points: dict[int, float] = {}
    for folder in sorted(p for p in (run_dir / "tb").glob("*") if p.is_dir()):
        events = EventAccumulator(str(folder), size_guidance={"scalars": 0})
        events.Reload()
        if tag in events.Tags()["scalars"]:
            points.update({e.step: e.value for e in events.Scalars(tag)})
    if not points:
        raise EvaluationError(f"{run_dir}: no TensorBoard scalar {tag!r} under tb/")
    steps = np.array(sorted(points))
    return steps, np.array([points[s] for s in steps])


def binned_band(runs: list[Path], tag: str, bins: int) -> dict[str, np.ndarray]:
    """Bin centres, the mean over runs of each run's bin mean, and the 95 % t half-width."""
    series = [scalar_series(r, tag) for r in runs]
    last = min(int(steps[-1]) for steps, _ in series)
    edges = np.linspace(0, last, bins + 1)
    table = np.full((len(runs), bins), np.nan)
    for k, (steps, values) in enumerate(series):
        index = np.clip(np.searchsorted(edges, steps, side="right") - 1, 0, bins - 1)
        for b in range(bins):
            inside = (index == b) & (steps <= last)
            if inside.any():
                table[k, b] = values[inside].mean()
    n = np.sum(np.isfinite(table), axis=0)
    with warnings.catch_warnings():  # an empty bin has no mean: NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(table, axis=0)
    half = np.array([t_half_width(column[np.isfinite(column)]) or 0.0 for column in table.T])
    return {"steps": 0.5 * (edges[:-1] + edges[1:]), "mean": mean, "half": half, "n": n}


def plot(path: Path, runs: list[Path], tags: list[str], bins: int, levels: dict[str, float]):
    """One panel per tag: the band over runs, and each ``levels`` entry as a dashed line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(tags), figsize=(5.2 * len(tags), 3.6), squeeze=False)
    for ax, tag in zip(axes[0], tags, strict=True):
        band = binned_band(runs, tag, bins)
        ax.plot(band["steps"], band["mean"], color="C0", label=f"policy, mean of {len(runs)} seeds")
        ax.fill_between(
            band["steps"], band["mean"] - band["half"], band["mean"] + band["half"],
            color="C0", alpha=0.25, label="95 % CI over seeds",
        )  # fmt: skip
        for k, (name, level) in enumerate(levels.get(tag, {}).items()):
            ax.axhline(level, color=f"C{k + 1}", linestyle="--", label=name)
        ax.set_xlabel("training steps")
        ax.set_title(tag)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _level(text: str) -> tuple[str, str, float]:
    """``TAG:NAME=VALUE`` (a baseline's level on a panel)."""
    try:
        where, value = text.rsplit("=", 1)
        tag, name = where.rsplit(":", 1)
        number = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected TAG:NAME=VALUE (got {text!r})") from None
    if not math.isfinite(number):
        raise argparse.ArgumentTypeError(f"level must be finite (got {text!r})")
    return tag, name, number


def main(argv: list[str] | None = None) -> int:
    p = OneLineParser(
        prog="python -m evaluation.curves",
        description="Learning curves of several training seeds (run folders) with 95 %% bands.",
    )
    p.add_argument("runs", nargs="+", type=Path, help="training run folders (one per seed)")
    p.add_argument("--tag", action="append", required=True, help="TensorBoard scalar; repeatable")
    p.add_argument(
        "--level",
        type=_level,
        action="append",
        default=[],
        help="a baseline's level on a panel, TAG:NAME=VALUE; repeatable",
    )
    p.add_argument("--bins", type=positive(int), default=20, help="step bins (default 20)")
    p.add_argument("--out", type=Path, required=True, help="the PNG to write")
    args = p.parse_args(argv)
    levels: dict[str, dict[str, float]] = {}
    for tag, name, value in args.level:
        levels.setdefault(tag, {})[name] = value
    try:
        plot(args.out, args.runs, args.tag, args.bins, levels)
    except EvaluationError as exc:
        print(f"{p.prog}: error: {exc}", file=sys.stderr)
        return 2
    print(f"curves: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
