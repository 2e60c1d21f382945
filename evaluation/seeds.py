"""Across training seeds: one claim from several evaluations of one config, with targets.

Each training seed of a config is evaluated on the same held-out episodes
(``evaluate.py --run <seed's run> --suite S --episodes N [--controller ...] --out DIR``); this
module reads those ``metrics.json`` files and reports, per metric, a statistic of each seed's
episodes (the median or the mean), its mean over seeds with a 95 % interval (Student t over
seeds: the seeds are the independent replicates of a training claim), the same statistic of
every baseline on those episodes (baselines do not learn: one value), and the ratio
subject / baseline per seed with its interval. A target (a ``--targets`` YAML file) is
``met`` when the whole interval is on its side of the threshold, ``missed`` when the whole
interval is on the other side, else ``not resolved`` (more seeds needed); a claim about every
episode (a rate at 1, e.g. ``converged at_least 1``) is ``met`` only if no episode of any seed
failed::

    python -m evaluation.seeds --targets configs/targets/snake_steer.yaml --out DIR EVAL_DIR...

Targets file::

    subject: policy                  # the controller the claims are about (default: policy)
    targets:
      - metric: convergence_time_s   # an episode metric (envs/common/metrics.py)
        statistic: median            # median or mean over a seed's episodes
        relative_to: los             # optional: divided by that controller's statistic
        scenario: speed-0.100        # optional: over that scenario's episodes only
        at_most: 0.75                # or at_least

A ``scenario`` target states a claim at one condition of the suite (e.g. each commanded speed of
``gait-modulation``, whose thresholds differ per speed); without one a target is over every
episode of the suite.

For the median of a time that an episode may never reach (``convergence_time_s`` is None
when the robot never converged) the missing episode counts as infinitely slow, so a policy
cannot improve its median by failing; for a mean such episodes are left out (and the
``converged`` rate is its own metric).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from envs.common.metrics import METRICS
from evaluation import EvaluationError
from evaluation.statistics import CONFIDENCE, t_half_width

STATISTICS = ("median", "mean")
DEFAULT_METRICS = (
    "converged",
    "convergence_time_s",
    "steady_state_mean_abs_cross_track_m",
    "energy_per_m_j",
    "along_path_speed_m_s",
)


@dataclass(frozen=True)
class Target:
    """A threshold on a statistic of the subject (or on its ratio to a baseline's)."""

    metric: str
    statistic: str
    threshold: float
    at_most: bool
    relative_to: str | None = None
    scenario: str | None = None  # None: every episode of the suite

    @property
    def every_episode(self) -> bool:
        """A claim about every episode: a rate metric (unit "-") held at 1 (or at 0)."""
        if METRICS[self.metric].unit != "-" or self.relative_to:
            return False
        return self.threshold == (0.0 if self.at_most else 1.0)

    @property
    def text(self) -> str:
        what = f"{self.statistic} {self.metric}"
        if self.relative_to:
            what += f" / {self.relative_to}'s"
        if self.scenario:
            what += f" at {self.scenario}"
        return f"{what} {'<=' if self.at_most else '>='} {self.threshold:g}"


def seed_statistic(values: list[Any], statistic: str) -> float:
    """The median or mean of one seed's episode values (None: see the module docstring)."""
    if statistic == "median":
        return float(np.median([math.inf if v is None else float(v) for v in values]))
    finite = [float(v) for v in values if v is not None]
    return float(np.mean(finite)) if finite else math.nan


def mean_interval_over_seeds(values: list[float]) -> tuple[float, list[float] | None]:
    """Mean over seeds and its 95 % Student-t interval (None below 2 seeds or if infinite)."""
    x = np.asarray(values, dtype=float)
    mean = float(np.mean(x))
    half = t_half_width(x) if np.all(np.isfinite(x)) else None
    return mean, None if half is None else [mean - half, mean + half]


VERDICTS = ("met", "not resolved", "missed")  # what :func:`verdict` returns


def verdict(
    interval: list[float] | None, value: float, target: Target, values: list[float] | None = None
) -> str:
    """``met``, ``missed`` or ``not resolved`` (an interval straddling the threshold).

    A target about every episode (:attr:`Target.every_episode`) is a count, not an estimate:
    ``met`` if each of ``values`` (default: ``value``) is at the bound, else ``missed``.
    """
    if target.every_episode:
        observed = [value] if values is None else values
        return "met" if all(v == target.threshold for v in observed) else "missed"
    low, high = interval if interval is not None else (value, value)
    if not (math.isfinite(low) and math.isfinite(high)):
        return "missed" if target.at_most else "not resolved"
    if target.at_most:
        return (
            "met"
            if high <= target.threshold
            else "missed"
            if low > target.threshold
            else ("not resolved")
        )
    return (
        "met"
        if low >= target.threshold
        else "missed"
        if high < target.threshold
        else ("not resolved")
    )


def load_targets(path: Path) -> tuple[str, list[Target]]:
    """The subject and targets of a targets file (one-line errors naming the entry)."""
    try:
        raw = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise EvaluationError(f"{path}: cannot read targets ({exc})") from None
    if not isinstance(raw, dict) or not isinstance(raw.get("targets"), list):
        raise EvaluationError(f"{path}: needs a 'targets' list")
    return raw.get("subject", "policy"), parse_targets(raw["targets"], f"{path}: targets")


def parse_targets(entries: list[Any], where: str) -> list[Target]:
    """Targets from their entries in a file (``where`` names the list in messages)."""
    targets = []
    for k, entry in enumerate(entries):
        at = f"{where}[{k}]"
        if not isinstance(entry, dict):
            raise EvaluationError(f"{at}: must be a mapping")
        known = {"metric", "statistic", "relative_to", "scenario", "at_most", "at_least"}
        unknown = set(entry) - known
        if unknown:
            raise EvaluationError(f"{at}: unknown key(s) {sorted(unknown)}")
        if entry.get("metric") not in METRICS:
            raise EvaluationError(f"{at}: metric must be one of {sorted(METRICS)}")
        statistic = entry.get("statistic", "mean")
        if statistic not in STATISTICS:
            raise EvaluationError(f"{at}: statistic must be one of {STATISTICS}")
        bounds = [b for b in ("at_most", "at_least") if b in entry]
        if len(bounds) != 1:
            raise EvaluationError(f"{at}: give exactly one of at_most, at_least")
        threshold = entry[bounds[0]]
        if isinstance(threshold, bool) or not isinstance(threshold, int | float):
            raise EvaluationError(f"{at}: {bounds[0]} must be a number")
        scenario = entry.get("scenario")
        if scenario is not None and not isinstance(scenario, str):
            raise EvaluationError(f"{at}: scenario must be a scenario name")
        targets.append(
            Target(
                entry["metric"],
                statistic,
                float(threshold),
                bounds[0] == "at_most",
                entry.get("relative_to"),
                scenario,
            )
        )
    return targets


def read_evaluation(directory: Path) -> dict[str, Any]:
    """The metrics.json of an ``evaluate.py --out`` folder (or the file itself)."""
    path = directory / "metrics.json" if directory.is_dir() else directory
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise EvaluationError(f"{path}: not an evaluation's metrics.json ({exc})") from None


def episodes_of(
    document: dict[str, Any], controller: str, scenario: str | None = None
) -> list[dict[str, Any]]:
    """The episodes of ``controller`` in every scenario (or in ``scenario`` only)."""
    results = document["results"]
    if controller not in results:
        raise EvaluationError(
            f"controller {controller!r} is not in the evaluation; it has {sorted(results)}"
        )
    scenarios = results[controller]
    if scenario is not None and scenario not in scenarios:
        raise EvaluationError(
            f"scenario {scenario!r} is not in the evaluation; it has {sorted(scenarios)}"
        )
    chosen = scenarios.values() if scenario is None else [scenarios[scenario]]
    return [e for s in chosen for e in s["episodes"]]


def controller_statistic(
    document: dict[str, Any],
    controller: str,
    metric: str,
    statistic: str,
    scenario: str | None = None,
) -> float:
    """:func:`seed_statistic` of ``metric`` over ``controller``'s episodes in ``document``
    (every scenario, or ``scenario`` only)."""
    episodes = episodes_of(document, controller, scenario)
    return seed_statistic([e.get(metric) for e in episodes], statistic)


def check_same_episodes(documents: list[dict[str, Any]], sources: list[Path]) -> None:
    """Every evaluation ran the same suite on the same episode seeds (else no paired claim)."""
    first = [(s["name"], s["seeds"]) for s in documents[0]["scenarios"]]
    for document, source in zip(documents[1:], sources[1:], strict=True):
        if [(s["name"], s["seeds"]) for s in document["scenarios"]] != first:
            raise EvaluationError(
                f"{source}: other scenarios or episode seeds than {sources[0]} "
                "(evaluate every seed with the same --suite, --episodes and --seed)"
            )


def aggregate(
    sources: list[Path],
    subject: str,
    targets: list[Target],
    metrics: tuple[str, ...],
    references: tuple[Path, ...] = (),
) -> dict[str, Any]:
    """The across-seeds document: per metric the subject's per-seed values, their mean and
    interval, every baseline's value; per target the ratio or value, interval and verdict.

    ``references``: further evaluations of the same episodes (e.g. ``evaluate.py --controller
    los --gains FILE``) whose controllers join the baselines.
    """
    documents = [read_evaluation(s) for s in sources]
    extra = [read_evaluation(r) for r in references]
    check_same_episodes([*documents, *extra], [*sources, *references])
    baseline_documents = {c: documents[0] for c in documents[0]["results"] if c != subject}
    for document in extra:
        for c in document["results"]:
            if c != subject:  # a reference may hold one seed's subject beside its baseline
                baseline_documents.setdefault(c, document)
    controllers = list(baseline_documents)
    wanted = list(dict.fromkeys([*metrics, *(t.metric for t in targets)]))
    out: dict[str, Any] = {
        "subject": subject,
        "seeds": len(documents),
        "sources": [str(s) for s in sources],
        "suite": documents[0]["suite"],
        "episodes_per_seed": len(episodes_of(documents[0], subject)),
        "confidence": CONFIDENCE,
        "metrics": {},
        "targets": [],
    }
    for metric in wanted:
        for statistic in STATISTICS:
            per_seed = [controller_statistic(d, subject, metric, statistic) for d in documents]
            mean, interval = mean_interval_over_seeds(per_seed)
            out["metrics"][f"{statistic} {metric}"] = {
                "per_seed": per_seed,
                "mean": mean,
                "ci95": interval,
                "baselines": {
                    c: controller_statistic(baseline_documents[c], c, metric, statistic)
                    for c in controllers
                },
            }
    for target in targets:
        values = [
            controller_statistic(d, subject, target.metric, target.statistic, target.scenario)
            for d in documents
        ]
        if target.relative_to is not None:
            if target.relative_to not in controllers:
                raise EvaluationError(
                    f"target {target.text}: {target.relative_to!r} is not in the evaluation; "
                    f"it has {sorted(controllers)}"
                )
            reference = controller_statistic(
                baseline_documents[target.relative_to],
                target.relative_to,
                target.metric,
                target.statistic,
                target.scenario,
            )
            values = [v / reference for v in values]
        mean, interval = mean_interval_over_seeds(values)
        out["targets"].append(
            {
                "target": target.text,
                "per_seed": values,
                "mean": mean,
                "ci95": interval,
                "verdict": verdict(interval, mean, target, values),
            }
        )
    return out


def _fmt(value: float) -> str:
    return "never" if math.isinf(value) else f"{value:.4g}"


def _fmt_interval(interval: list[float] | None) -> str:
    return "–" if interval is None else f"[{_fmt(interval[0])}, {_fmt(interval[1])}]"


def render(document: dict[str, Any]) -> str:
    """The across-seeds document as Markdown: targets first, then every metric."""
    n, subject = document["seeds"], document["subject"]
    lines = [
        f"# {subject} over {n} training seeds — suite `{document['suite']}`, "
        f"{document['episodes_per_seed']} held-out episodes per seed",
        "",
        "Mean over seeds with the 95 % Student-t interval over seeds; a target is met when the",
        "whole interval is on its side of the threshold (module `evaluation/seeds.py`).",
        "",
    ]
    if document["targets"]:
        lines += [
            "| target | per seed | mean over seeds | 95 % CI | verdict |",
            "|---|---|---|---|---|",
        ]
        for t in document["targets"]:
            seeds = ", ".join(_fmt(v) for v in t["per_seed"])
            lines.append(
                f"| {t['target']} | {seeds} | {_fmt(t['mean'])} | {_fmt_interval(t['ci95'])} "
                f"| **{t['verdict']}** |"
            )
        lines.append("")
    baselines = sorted({c for m in document["metrics"].values() for c in m["baselines"]})
    lines += [
        f"| statistic | {subject} (mean over seeds) | 95 % CI | " + " | ".join(baselines) + " |",
        "|---|---|---|" + "---|" * len(baselines),
    ]
    for name, m in document["metrics"].items():
        cells = " | ".join(_fmt(m["baselines"][c]) for c in baselines)
        lines.append(f"| {name} | {_fmt(m['mean'])} | {_fmt_interval(m['ci95'])} | {cells} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m evaluation.seeds",
        description="Aggregate the evaluations of several training seeds of one config "
        "(evaluate.py --out folders or metrics.json files, same suite and episodes) into "
        "means over seeds with 95 %% intervals and target verdicts.",
    )
    parser.add_argument("evaluations", nargs="+", type=Path, help="evaluate.py --out folders")
    parser.add_argument("--targets", type=Path, help="targets YAML file (module docstring)")
    parser.add_argument("--subject", help="controller the claims are about (default: policy)")
    parser.add_argument(
        "--reference",
        type=Path,
        action="append",
        default=[],
        help="a further evaluation of the same episodes whose controllers join the baselines "
        "(e.g. evaluate.py --controller los --gains FILE); repeatable",
    )
    parser.add_argument("--out", type=Path, help="folder for seeds.md and seeds.json")
    args = parser.parse_args(argv)
    try:
        subject, targets = load_targets(args.targets) if args.targets else ("policy", [])
        document = aggregate(
            args.evaluations,
            args.subject or subject,
            targets,
            DEFAULT_METRICS,
            tuple(args.reference),
        )
    except EvaluationError as exc:
        print(f"python -m evaluation.seeds: error: {exc}", file=sys.stderr)
        return 2
    text = render(document)
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "seeds.json").write_text(json.dumps(document, indent=2) + "\n")
        (args.out / "seeds.md").write_text(text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
