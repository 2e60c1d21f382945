"""The evaluation's outputs: the ``metrics.json`` document and ``report.md`` rendered from it.

The schema of the document is in ``evaluation/README.md``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from envs.common.metrics import METRICS, STEADY_WINDOW_S, aggregate
from evaluation.controllers import Controller
from evaluation.runner import ScenarioResult
from evaluation.statistics import CONFIDENCE, RESAMPLES, compare_paired, mean_interval

SCHEMA_VERSION = 2


def relative_difference(subject: float | None, baseline: float | None) -> float | None:
    """(subject - baseline) / |baseline|; None when undefined."""
    if subject is None or baseline is None or baseline == 0:
        return None
    return (subject - baseline) / abs(baseline)


def _episodes(results: list[ScenarioResult], name: str) -> list[dict[str, Any]]:
    """Every episode of controller ``name``, scenario by scenario, in seed order."""
    return [m for r in results for m in r.runs[name].episodes]


def summarize(episodes: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per metric over all episodes: mean, std, n (:func:`aggregate`) and the mean's ci95."""
    out = aggregate(episodes)
    for key, summary in out.items():
        values = [float(e[key]) for e in episodes if e.get(key) is not None]
        summary["ci95"] = mean_interval(values)
    return out


def compare(
    subject: list[dict[str, Any]],
    baseline: list[dict[str, Any]],
    aggregates: dict[str, dict[str, dict[str, Any]]],
    names: tuple[str, str],
) -> dict[str, dict[str, Any]]:
    """Per metric with a better direction: the relative difference of the means and the
    paired comparison of :func:`evaluation.statistics.compare_paired` (subject vs baseline)."""
    out = {}
    for metric, definition in METRICS.items():
        if definition.better == "none" or not all(metric in aggregates[n] for n in names):
            continue
        means = [aggregates[n][metric]["mean"] for n in names]
        paired = compare_paired(
            [e.get(metric) for e in subject], [e.get(metric) for e in baseline], definition.better
        )
        out[metric] = {"relative_difference": relative_difference(*means), **paired}
    return out


def metrics_document(
    *,
    env_id: str,
    suite: str,
    controllers: list[Controller],
    baseline: str | None,
    env_kwargs: dict[str, Any],
    episodes: int,
    seed: int,
    max_seconds: float | None,
    results: list[ScenarioResult],
    plots: dict[str, str],
    videos: dict[str, str],
    command: list[str],
    created: str,
    skipped: list[str] | None = None,
) -> dict[str, Any]:
    """The ``metrics.json`` document (see evaluation/README.md)."""
    names = [c.name for c in controllers]
    per_controller = {
        name: {
            r.scenario.name: {
                "metrics": r.runs[name].metrics,
                "episodes": [
                    {"seed": s, **m}
                    for s, m in zip(r.runs[name].seeds, r.runs[name].episodes, strict=True)
                ],
            }
            for r in results
        }
        for name in names
    }
    aggregates = {name: summarize(_episodes(results, name)) for name in names}
    comparison = None
    if baseline:
        pair = (names[0], baseline)
        comparison = compare(*(_episodes(results, n) for n in pair), aggregates, pair)
    return {
        "schema_version": SCHEMA_VERSION,
        "created": created,
        "command": command,
        "env_id": env_id,
        "suite": suite,
        "skipped_scenarios": list(skipped or []),
        "episodes_per_scenario": episodes,
        "seed": seed,
        "max_seconds": max_seconds,
        "env_kwargs": env_kwargs,
        "subject": names[0],
        "baseline": baseline,
        "controllers": {
            c.name: {"description": c.description, "env_overrides": c.env_overrides}
            for c in controllers
        },
        "settings": {
            "steady_window_s": STEADY_WINDOW_S,
            "forward_velocity_window": "second half of the episode",
            "confidence": CONFIDENCE,
            "bootstrap_resamples": RESAMPLES,
        },
        "metric_definitions": {
            k: {"unit": m.unit, "better": m.better, "description": m.description}
            for k, m in METRICS.items()
        },
        "scenarios": [
            {
                "name": r.scenario.name,
                "overrides": r.scenario.overrides,
                "env_kwargs": r.env_kwargs,
                "convergence_band_m": r.convergence_band,
                "seeds": r.runs[names[0]].seeds,
            }
            for r in results
        ],
        "results": per_controller,
        "aggregates": aggregates,
        "comparison": comparison,
        "files": {"plots": plots, "videos": videos},
    }


def write_json(document: dict[str, Any], path: Path) -> Path:
    path.write_text(json.dumps(document, indent=2) + "\n")
    return path


# ---- report.md ------------------------------------------------------------------------------
def _fmt(value: Any) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    return f"{value:.4g}"


def _fmt_summary(summary: dict[str, Any], total: int, interval: bool) -> str:
    """mean [ci95] (or mean ± std), with n when not every episode has a value."""
    if summary["mean"] is None:
        return f"— (n=0/{total})"
    ci = summary.get("ci95")
    if interval and ci is not None:
        text = f"{_fmt(summary['mean'])} [{_fmt(ci[0])}, {_fmt(ci[1])}]"
    elif summary["n"] > 1:
        text = f"{_fmt(summary['mean'])} ± {_fmt(summary['std'])}"
    else:
        text = _fmt(summary["mean"])
    return text + (f" (n={summary['n']}/{total})" if summary["n"] < total else "")


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    return [
        "| " + " | ".join(header) + " |",
        "|" + "|".join("---" for _ in header) + "|",
        *("| " + " | ".join(row) + " |" for row in rows),
    ]


def _directions() -> str:
    lower = [k for k, m in METRICS.items() if m.better == "lower"]
    higher = [k for k, m in METRICS.items() if m.better == "higher"]
    return (
        f"Lower is better for {', '.join(f'`{k}`' for k in lower)}; higher is better for "
        f"{', '.join(f'`{k}`' for k in higher)}."
    )


def _summary_table(doc: dict[str, Any]) -> list[str]:
    names, baseline = list(doc["controllers"]), doc["baseline"]
    total = len(doc["scenarios"]) * doc["episodes_per_scenario"]
    header = ["metric", "unit", "better", *names]
    if baseline:
        header += ["rel. diff.", "P(improvement)", "verdict"]
    rows = []
    for metric, definition in METRICS.items():
        if metric not in doc["aggregates"][names[0]]:
            continue
        row = [f"`{metric}`", definition.unit, definition.better]
        row += [_fmt_summary(doc["aggregates"][n][metric], total, True) for n in names]
        if baseline:
            c = doc["comparison"].get(metric)
            if c is None:
                row += ["—", "—", "—"]
            else:
                rel, p = c["relative_difference"], c["probability_of_improvement"]
                row += [
                    "—" if rel is None else f"{100 * rel:+.1f} %",
                    "—" if p is None else f"{p:.2f}",
                    c["verdict"] or f"— (n={c['n']})",
                ]
        rows.append(row)
    return _table(header, rows)


def _scenario_table(doc: dict[str, Any], scenario: str) -> list[str]:
    names = list(doc["controllers"])
    total = doc["episodes_per_scenario"]
    rows = []
    for metric, definition in METRICS.items():
        summaries = [doc["results"][n][scenario]["metrics"].get(metric) for n in names]
        if summaries[0] is None:
            continue
        row = [f"`{metric}`", definition.unit]
        row += ["—" if s is None else _fmt_summary(s, total, False) for s in summaries]
        rows.append(row)
    return _table(["metric", "unit", *names], rows)


def render_report(doc: dict[str, Any]) -> str:
    """report.md: summary table, per-scenario tables and plots, videos (relative paths)."""
    names, baseline = list(doc["controllers"]), doc["baseline"]
    title = f"`{names[0]}` vs `{baseline}`" if baseline else f"`{names[0]}`"
    bands = sorted({s["convergence_band_m"] for s in doc["scenarios"]})
    confidence = f"{100 * doc['settings']['confidence']:g} %"
    lines = [
        f"# Evaluation: {title} on {doc['env_id']}, suite `{doc['suite']}`",
        "",
        *(f"- `{n}`: {c['description']}" for n, c in doc["controllers"].items()),
        f"- {len(doc['scenarios'])} scenarios × {doc['episodes_per_scenario']} episode(s), "
        f"seed {doc['seed']}"
        + (f", episodes capped at {doc['max_seconds']} s" if doc["max_seconds"] else "")
        + f"; created {doc['created']}. Every number is in `metrics.json`.",
        *(f"- {line}." for line in doc.get("skipped_scenarios", [])),
        "",
        "## Summary",
        "",
        f"Mean over all episodes [{confidence} bootstrap confidence interval] (n: episodes "
        "with a value, when not all); rates are fractions of episodes. Steady state: the last "
        f"{doc['settings']['steady_window_s']:g} s (the last half of shorter episodes); "
        f"convergence band ±{', '.join(f'{b:g}' for b in bands)} m. "
        + (
            f"Relative difference: ({names[0]} − {baseline}) / abs({baseline}), of the means. "
            f"Both ran the same episodes; P(improvement) is the fraction of them on which "
            f"{names[0]} did better (ties count half), and the verdict is `better` or `worse` "
            f"only when the {confidence} paired bootstrap interval of the mean difference "
            "excludes zero (episodes where either has no value are left out). "
            if baseline
            else ""
        )
        + _directions(),
        "",
        *_summary_table(doc),
        "",
        "## Scenarios",
        "",
        "Mean (± std when a scenario has several episodes) over the scenario's episodes.",
    ]
    for scenario in doc["scenarios"]:
        name = scenario["name"]
        kwargs = ", ".join(f"{k}={v}" for k, v in scenario["env_kwargs"].items()) or "defaults"
        seeds = ", ".join(str(s) for s in scenario["seeds"])
        lines += ["", f"### {name}", "", f"Env arguments: `{kwargs}`; seed(s) {seeds}.", ""]
        lines += _scenario_table(doc, name)
        if name in doc["files"]["plots"]:
            lines += ["", f"![{name}]({doc['files']['plots'][name]})"]
    if doc["files"]["videos"]:
        lines += ["", "## Videos", ""]
        lines += [f"![{n}]({path})" for n, path in doc["files"]["videos"].items()]
    return "\n".join(lines) + "\n"
