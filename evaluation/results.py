"""The README's results table: each listed pretrained run against its baselines, with verdicts.

    python -m evaluation.results [--table FILE] [--runs NAME,... | --stored] [--episodes N]
        [--seed S] [--max-seconds T] [--markdown FILE] [--readme FILE] [--figures DIR]
        [--reports DIR]

The table file (default ``pretrained/results.yaml``, schema in ``evaluation/README.md``) lists
the statistics shown per controller (``columns``) and, per run folder (paths relative to the
file's folder), the suite it is evaluated on, its baselines (a paper controller's name or a
gains file, ``evaluate.py --gains``) and its targets (``evaluation/seeds.py``'s targets: a
targets file, or a list of its entries). Every run is evaluated like
``evaluate.py --run`` (on the scenarios it was trained for, every controller on the same
episodes) with ``--episodes`` episodes per scenario; its full report (``metrics.json`` with
every episode, ``report.md``, plots) goes to ``--reports``/<run>/. Then:

- a Markdown table per run: per controller the convergence rate and each column's statistic
  with its 95 % bootstrap interval (``evaluation/statistics.py``); a median counts an episode
  without a value (e.g. never converged) as larger than any other, a mean leaves it out;
- per target the verdict of ``evaluation.seeds.verdict``: ``met`` when the 95 % interval lies
  on the target's side of the threshold, ``missed`` when it lies on the other, else ``not
  resolved``. One run has no spread over training seeds, so the interval here is the bootstrap
  over its episodes; a target ``relative_to`` a baseline is judged on the paired bootstrap
  interval of the ratio of the statistics (the same episodes). Several seeds of a config:
  ``python -m evaluation.seeds``;
- one figure per run (every episode's value per controller, the statistic and its interval),
- before the runs' tables, an overview: per run its suite, episodes and the count of its
  targets per verdict,

written to ``--markdown`` (default ``docs/results.md``) and between the marker comments
``<!-- results:begin -->`` and ``<!-- results:end -->`` of ``--readme`` (default
``README.md``). Every run's statistics and verdicts are also kept beside the page
(``docs/results.json``), so that ``--runs`` re-evaluates only the runs it names and rebuilds
the others' sections from there (``--stored``: every section, evaluating nothing). Progress
goes to stderr. Bad input: one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from envs.common.metrics import METRICS
from evaluation import EvaluationError
from evaluation.arguments import OneLineParser, add_episode_arguments
from evaluation.controllers import Controller, paper_controller, tuned_controller
from evaluation.learned import load_run
from evaluation.report import metrics_document, render_report, write_json
from evaluation.runner import ScenarioResult, run_suite
from evaluation.seeds import (
    STATISTICS,
    VERDICTS,
    Target,
    load_targets,
    parse_targets,
    seed_statistic,
    verdict,
)
from evaluation.statistics import mean_interval, median_interval, ratio_interval
from evaluation.suites import get_suite, trained_scenarios

BEGIN, END = "<!-- results:begin -->", "<!-- results:end -->"


@dataclass(frozen=True)
class Column:
    """A statistic of a metric over all episodes of a controller."""

    metric: str
    statistic: str

    @property
    def label(self) -> str:
        return f"{self.statistic} `{self.metric}` [{METRICS[self.metric].unit}]"


@dataclass(frozen=True)
class RunEntry:
    name: str
    run: Path
    suite: str
    baselines: tuple[str, ...]  # paper controller names or gains files (resolved paths)
    targets: tuple[Target, ...]


# ---- the table file ------------------------------------------------------------------------
def _statistic(value: Any, where: str) -> str:
    if value not in STATISTICS:
        raise EvaluationError(f"{where}: statistic {value!r}; choose one of {list(STATISTICS)}")
    return value


def _metric(value: Any, where: str) -> str:
    if value not in METRICS:
        raise EvaluationError(f"{where}: unknown metric {value!r}; choose from {list(METRICS)}")
    return value


def load_table(path: Path) -> tuple[tuple[Column, ...], tuple[RunEntry, ...]]:
    """The columns and runs of a results table file (one-line errors)."""
    try:
        data = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise EvaluationError(f"--table {path}: no such file") from None
    except (OSError, yaml.YAMLError) as exc:
        raise EvaluationError(f"--table {path}: not a YAML file ({exc})".splitlines()[0]) from None
    if not isinstance(data, dict) or set(data) != {"columns", "runs"}:
        raise EvaluationError(f"--table {path}: expected the keys columns and runs")
    if not isinstance(data["columns"], list) or not data["columns"]:
        raise EvaluationError(f"--table {path}: columns: expected a list of {{metric, statistic}}")
    columns = []
    for k, spec in enumerate(data["columns"]):
        where = f"--table {path}: columns[{k}]"
        if not isinstance(spec, dict) or set(spec) != {"metric", "statistic"}:
            raise EvaluationError(f"{where}: expected {{metric, statistic}}")
        columns.append(Column(_metric(spec["metric"], where), _statistic(spec["statistic"], where)))
    if not isinstance(data["runs"], dict) or not data["runs"]:
        raise EvaluationError(f"--table {path}: runs: expected a mapping name -> entry")
    runs = []
    for name, spec in data["runs"].items():
        where = f"--table {path}: runs.{name}"
        if not isinstance(spec, dict) or set(spec) - {"run", "suite", "baselines", "targets"}:
            raise EvaluationError(f"{where}: expected {{run, suite, baselines, targets}}")
        baselines = spec.get("baselines", [])
        if not isinstance(baselines, list) or not all(isinstance(b, str) for b in baselines):
            raise EvaluationError(f"{where}.baselines: expected a list of names or gains files")
        resolved = tuple(str(path.parent / b) if b.endswith(".json") else b for b in baselines)
        targets = spec.get("targets", [])
        if isinstance(targets, str):  # a targets file of evaluation.seeds
            parsed = tuple(load_targets(path.parent / targets)[1])
        elif isinstance(targets, list):
            parsed = tuple(parse_targets(targets, f"{where}.targets"))
        else:
            raise EvaluationError(f"{where}.targets: expected a list or a targets file")
        names = [Path(b).stem if b.endswith(".json") else b for b in baselines]
        for target in parsed:
            if target.relative_to is not None and target.relative_to not in names:
                raise EvaluationError(
                    f"{where}: target {target.text}: {target.relative_to!r} is not one of its "
                    f"baselines {names}"
                )
        runs.append(
            RunEntry(
                str(name),
                path.parent / str(spec.get("run", name)),
                spec.get("suite"),
                resolved,
                parsed,
            )
        )
    return tuple(columns), tuple(runs)


# ---- statistics of one evaluation ----------------------------------------------------------
def episode_values(
    results: list[ScenarioResult], controller: str, metric: str, scenario: str | None = None
) -> list[Any]:
    """``metric`` of every episode of ``controller`` (None where it has no value), in order;
    ``scenario``: of that scenario's episodes only (a target's ``scenario``)."""
    if scenario is not None:
        names = [r.scenario.name for r in results]
        if scenario not in names:
            raise EvaluationError(f"scenario {scenario!r} is not in the suite; it has {names}")
        results = [r for r in results if r.scenario.name == scenario]
    return [e.get(metric) for r in results for e in r.runs[controller].episodes]


def _as_numbers(values: list[Any], statistic: str) -> np.ndarray:
    """The values a statistic is taken of (``evaluation.seeds.seed_statistic``'s rule: a median
    counts a missing value as +inf, never reached; a mean leaves it out)."""
    if statistic == "median":
        return np.array([math.inf if v is None else float(v) for v in values])
    return np.array([float(v) for v in values if v is not None])


def summary(values: list[Any], statistic: str) -> dict[str, Any]:
    """The statistic of ``values`` with its 95 % bootstrap interval over episodes and n."""
    x = _as_numbers(values, statistic)
    if len(x) == 0:
        return {"value": None, "ci95": None, "n": 0}
    interval = median_interval if statistic == "median" else mean_interval
    return {
        "value": seed_statistic(values, statistic),
        "ci95": interval(list(x)),
        "n": int(np.isfinite(x).sum()),
    }


def judge(subject: list[Any], baseline: list[Any] | None, target: Target) -> dict[str, Any]:
    """The target's value (the statistic, or its ratio to the baseline's on the same episodes),
    its 95 % bootstrap interval over episodes (paired for a ratio) and its verdict
    (``evaluation.seeds.verdict``)."""
    if target.relative_to is None:
        stat = summary(subject, target.statistic)
        value, ci = stat["value"], stat["ci95"]
    else:
        pairs = list(zip(subject, baseline, strict=True))
        if target.statistic == "mean":  # the pairs where both have a value
            pairs = [(s, b) for s, b in pairs if s is not None and b is not None]
        x, y = (_as_numbers([p[i] for p in pairs], target.statistic) for i in (0, 1))
        with np.errstate(invalid="ignore", divide="ignore"):
            value = (
                float(
                    seed_statistic(list(x), target.statistic)
                    / seed_statistic(list(y), target.statistic)
                )
                if len(x)
                else None
            )
        ci = ratio_interval(list(x), list(y), target.statistic) if len(x) else None
    if value is None:
        return {"value": None, "ci95": None, "verdict": "not resolved"}
    return {"value": value, "ci95": ci, "verdict": verdict(ci, value, target)}


# ---- output --------------------------------------------------------------------------------
def _fmt(value: float | None) -> str:
    if value is None:
        return "—"
    return "∞" if math.isinf(value) else f"{value:.3g}"


def _fmt_stat(stat: dict[str, Any]) -> str:
    if stat["value"] is None:
        return "—"
    ci = stat["ci95"]
    return _fmt(stat["value"]) + (f" [{_fmt(ci[0])}, {_fmt(ci[1])}]" if ci else "")


def run_section(
    entry: RunEntry, outcome: dict[str, Any], columns: tuple[Column, ...], figure_link: str
) -> str:
    """The Markdown of one run: its controllers' statistics (the columns its env reports),
    its targets' verdicts, its figure (``figure_link``: the figure's path relative to the
    page)."""
    controllers = outcome["controllers"].values()
    columns = tuple(c for c in columns if any(s[c.label]["value"] is not None for s in controllers))
    header = ["controller", "converged", *(c.label for c in columns)]
    lines = [
        f"### `{entry.name}`: suite `{outcome['suite']}`, {outcome['episodes']} episodes",
        "",
        *(f"{line}.\n" for line in outcome["skipped"]),
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
    ]
    for name, stats in outcome["controllers"].items():
        row = [f"`{name}`", f"{stats['converged']:.0%}"]
        row += [_fmt_stat(stats[c.label]) for c in columns]
        lines.append("| " + " | ".join(row) + " |")
    if outcome["targets"]:
        lines += ["", "| target | value [95 % CI] | verdict |", "|---|---|---|"]
        for target, judged in zip(entry.targets, outcome["targets"], strict=True):
            lines.append(f"| {target.text} | {_fmt_stat(judged)} | **{judged['verdict']}** |")
    lines += ["", f"![{entry.name}]({figure_link})", ""]
    return "\n".join(lines)


def overview(sections: list[tuple[RunEntry, dict[str, Any]]]) -> str:
    """The Markdown table that opens the results: per run its suite, episodes and how many of
    its targets each verdict got (the runs' sections below give the values)."""
    lines = [
        "| run | suite | episodes | targets met | not resolved | missed |",
        "|---|---|---|---|---|---|",
    ]
    for entry, outcome in sections:
        verdicts = [judged["verdict"] for judged in outcome["targets"]]
        counts = [str(verdicts.count(v)) if verdicts else "—" for v in VERDICTS]
        lines.append(
            f"| `{entry.name}` | `{outcome['suite']}` | {outcome['episodes']} | "
            + " | ".join(counts)
            + " |"
        )
    return "\n".join(lines) + "\n"


def figure(path: Path, title: str, results: list[ScenarioResult], columns: tuple[Column, ...]):
    """Every episode's value per controller and column (those the env reports), with the
    statistic and its interval."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(results[0].runs)
    columns = tuple(
        c
        for c in columns
        if any(
            summary(episode_values(results, n, c.metric), c.statistic)["value"] is not None
            for n in names
        )
    )
    fig, axes = plt.subplots(1, len(columns), figsize=(4 * len(columns), 3.6), squeeze=False)
    rng = np.random.default_rng(0)
    for ax, column in zip(axes[0], columns, strict=True):
        for k, name in enumerate(names):
            values = episode_values(results, name, column.metric)
            x = np.array([float(v) for v in values if v is not None])
            ax.plot(k + rng.uniform(-0.15, 0.15, len(x)), x, ".", alpha=0.35, color=f"C{k}")
            stat = summary(values, column.statistic)
            if stat["value"] is not None and math.isfinite(stat["value"]):
                low, high = stat["ci95"] or (stat["value"], stat["value"])
                high = min(high, np.max(x)) if math.isinf(high) and len(x) else high
                ax.errorbar(
                    k + 0.3,
                    stat["value"],
                    [[stat["value"] - low], [high - stat["value"]]],
                    fmt="o",
                    color="k",
                    capsize=4,
                )
        ax.set_xticks(range(len(names)), names, rotation=20)
        ax.set_title(f"{column.statistic} {column.metric}", fontsize=9)
        ax.set_ylabel(METRICS[column.metric].unit)
        ax.grid(alpha=0.3)
    fig.suptitle(title + " (dots: episodes; black: statistic, 95 % CI)", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def replace_between_markers(text: str, body: str, where: str) -> str:
    """``text`` with what lies between the results markers replaced by ``body``."""
    if text.count(BEGIN) != 1 or text.count(END) != 1 or text.index(BEGIN) > text.index(END):
        raise EvaluationError(f"{where}: needs one {BEGIN} and, after it, one {END}")
    head, rest = text.split(BEGIN)
    _, tail = rest.split(END)
    return f"{head}{BEGIN}\n{body}\n{END}{tail}"


# ---- evaluating the runs -------------------------------------------------------------------
def _baseline(name: str, env_id: str) -> Controller:
    if name.endswith(".json"):
        return tuned_controller(Path(name), env_id)
    return paper_controller(name, env_id)


def evaluate_run(
    entry: RunEntry, columns: tuple[Column, ...], args: argparse.Namespace, figures: Path
) -> dict[str, Any]:
    """Evaluate one run against its baselines: its report folder, statistics and verdicts."""
    learned = load_run(entry.run)
    policy = learned.controller
    suite, scenarios = get_suite(policy.env_id, entry.suite)
    scenarios, skipped = trained_scenarios(policy.env_id, scenarios, learned.env_kwargs)
    if not scenarios:
        raise EvaluationError(f"{entry.name}: trained for none of suite {suite}'s scenarios")
    baselines = [_baseline(b, policy.env_id) for b in entry.baselines]
    controllers = [policy, *baselines]
    names = [c.name for c in controllers]
    if len(set(names)) < len(names):
        raise EvaluationError(f"{entry.name}: two controllers named alike ({names})")
    for line in skipped:
        print(f"{entry.name}: {line}", file=sys.stderr)
    print(
        f"{entry.name}: {', '.join(names)} on suite {suite}: "
        f"{len(scenarios)} scenarios x {args.episodes} episode(s)",
        file=sys.stderr,
    )
    results = run_suite(
        policy.env_id,
        learned.env_kwargs,
        controllers,
        scenarios,
        args.episodes,
        args.seed,
        args.max_seconds,
    )
    out = args.reports / entry.name
    out.mkdir(parents=True, exist_ok=True)
    document = metrics_document(
        env_id=policy.env_id,
        suite=suite,
        controllers=controllers,
        baseline=names[1] if len(names) > 1 else None,
        env_kwargs=learned.env_kwargs,
        episodes=args.episodes,
        seed=args.seed,
        max_seconds=args.max_seconds,
        results=results,
        plots={},
        videos={},
        command=["python", "-m", "evaluation.results", *args.command],
        created=time.strftime("%Y-%m-%dT%H:%M:%S"),
        skipped=skipped,
    )
    write_json(document, out / "metrics.json")
    (out / "report.md").write_text(render_report(document))
    stats = {}
    for name in names:
        converged = [bool(v) for v in episode_values(results, name, "converged")]
        stats[name] = {"converged": float(np.mean(converged)) if converged else 0.0}
        for column in columns:
            stats[name][column.label] = summary(
                episode_values(results, name, column.metric), column.statistic
            )
    verdicts = [
        judge(
            episode_values(results, names[0], t.metric, t.scenario),
            episode_values(results, t.relative_to, t.metric, t.scenario) if t.relative_to else None,
            t,
        )
        for t in entry.targets
    ]
    fig = figures / f"results_{entry.name}.png"
    figure(fig, f"{entry.name}, suite {suite}", results, columns)
    return {
        "suite": suite,
        "episodes": len(scenarios) * args.episodes,
        "skipped": skipped,
        "controllers": stats,
        "targets": verdicts,
        "figure": fig,
        "report": out / "report.md",
    }


# ---- the stored outcomes (``--runs``) -------------------------------------------------------
def store(path: Path, outcomes: dict[str, dict[str, Any]]) -> None:
    """Every run's outcome (statistics, verdicts, the figure's path relative to ``path``'s
    folder), for the sections of the runs a later ``--runs`` does not re-evaluate."""
    document = {
        name: {
            **{k: v for k, v in outcome.items() if k not in ("figure", "report")},
            "figure": _relative(outcome["figure"], path.parent),
        }
        for name, outcome in outcomes.items()
    }
    write_json(document, path)


def load_stored(path: Path) -> dict[str, dict[str, Any]]:
    """The outcomes :func:`store` wrote (none if there is no such file)."""
    if not path.is_file():
        return {}
    try:
        document = json.loads(path.read_text())
        return {
            name: {**outcome, "figure": path.parent / outcome["figure"]}
            for name, outcome in document.items()
        }
    except (ValueError, KeyError, TypeError, AttributeError) as exc:
        raise EvaluationError(f"{path}: not a stored results file ({exc})") from None


def _parser() -> argparse.ArgumentParser:

    p = OneLineParser(
        prog="python -m evaluation.results",
        description="Evaluate the listed pretrained runs against their baselines; write the "
        "results table (docs/results.md, README.md) and figures.",
    )
    p.add_argument(
        "--table",
        type=Path,
        default=Path("pretrained/results.yaml"),
        help="the runs, baselines, targets and columns (default pretrained/results.yaml)",
    )
    p.add_argument(
        "--runs",
        help="comma-separated names of the table's runs to evaluate (default: all); the "
        "others' sections are rebuilt from the stored results beside --markdown (.json)",
    )
    p.add_argument(
        "--stored",
        action="store_true",
        help="evaluate no run: rebuild every section from the stored results (after a change "
        "of layout)",
    )
    add_episode_arguments(p, episodes=20)
    p.add_argument(
        "--markdown",
        type=Path,
        default=Path("docs/results.md"),
        help="the results page (default docs/results.md)",
    )
    p.add_argument(
        "--readme",
        type=Path,
        default=Path("README.md"),
        help="the file whose results markers get the tables (default README.md)",
    )
    p.add_argument(
        "--figures",
        type=Path,
        default=Path("docs"),
        help="folder of the figures results_<run>.png (default docs)",
    )
    p.add_argument(
        "--reports",
        type=Path,
        default=Path("reports/results"),
        help="folder of each run's full report (default reports/results)",
    )
    return p


def _relative(path: Path, start: Path) -> str:
    """``path`` relative to the folder ``start`` (for links), with forward slashes."""
    import os

    return Path(os.path.relpath(path.resolve(), start.resolve())).as_posix()


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    args.command = list(sys.argv[1:] if argv is None else argv)
    prog = "python -m evaluation.results"
    try:
        columns, table = load_table(args.table)
        runs = table
        if args.stored and args.runs:
            raise EvaluationError("--stored evaluates no run: leave out --runs")
        if args.stored:
            runs = ()
        elif args.runs:
            wanted = args.runs.split(",")
            unknown = sorted(set(wanted) - {r.name for r in runs})
            if unknown:
                raise EvaluationError(f"--runs: {unknown} not in {args.table}")
            runs = tuple(r for r in runs if r.name in wanted)
        readme = args.readme.read_text() if args.readme.is_file() else None
        if readme is None:
            raise EvaluationError(f"--readme {args.readme}: no such file")
        replace_between_markers(readme, "", f"--readme {args.readme}")  # checked up front
        stored = load_stored(args.markdown.with_suffix(".json"))
        wanted = {r.name for r in runs}
        missing = [e.name for e in table if e.name not in wanted and e.name not in stored]
        if missing:
            raise EvaluationError(
                f"--runs: no stored results of {missing} in "
                f"{args.markdown.with_suffix('.json')}; evaluate them too"
            )
        sections = []
        for entry in table:
            if entry.name in wanted:
                stored[entry.name] = evaluate_run(entry, columns, args, args.figures)
            sections.append((entry, stored[entry.name]))
    except EvaluationError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    stamp = time.strftime("%Y-%m-%d")
    made = (
        "`python -m evaluation.results --stored` (the stored results; each run's episodes in "
        "its heading)"
        if args.stored
        else f"`python -m evaluation.results --episodes {args.episodes}`"
    )
    intro = (
        f"Generated by {made} on {stamp} "
        f"(table `{args.table}`; every episode in `{args.reports}/<run>/metrics.json`). "
        "Median or mean over every held-out episode with its 95 % bootstrap interval over "
        "episodes; a median counts an episode that never converged as the slowest. A target "
        "is `met` when its whole interval is on its side of the threshold, `missed` when on "
        "the other, else `not resolved`; a ratio to a baseline has the paired bootstrap "
        "interval of the ratio (same episodes). One training seed per run: the intervals "
        "cover the episodes, not the spread over training seeds (`python -m evaluation.seeds`)."
    )

    def body(base: Path) -> str:
        parts = [intro, "", overview(sections)]
        for entry, outcome in sections:
            link = _relative(outcome["figure"], base)
            parts.append(run_section(entry, outcome, columns, link))
        return "\n".join(parts).rstrip() + "\n"

    args.markdown.parent.mkdir(parents=True, exist_ok=True)
    page = "# Results\n\n" + body(args.markdown.parent)
    args.markdown.write_text(page)
    store(args.markdown.with_suffix(".json"), {e.name: o for e, o in sections})
    readme = args.readme.read_text()  # again: the evaluations take minutes, and it may be edited
    args.readme.write_text(
        replace_between_markers(readme, body(args.readme.parent), str(args.readme))
    )
    print(f"results: {args.markdown}, {args.readme}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
