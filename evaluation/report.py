"""The evaluation's outputs: the ``metrics.json`` document and ``report.md`` rendered from it.

The schema of the document is in ``evaluation/README.md``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from evaluation.controllers import Controller
from evaluation.metrics import (
    CONVERGENCE_BAND_M,
    METRICS,
    STEADY_WINDOW_S,
    aggregate_scenarios,
)
from evaluation.runner import ScenarioResult

SCHEMA_VERSION = 1


def winner(
    metric: str, subject: tuple[str, float | None, int], baseline: tuple[str, float | None, int]
) -> str | None:
    """Name of the better of two (name, value, count) entries, "tie", or None (no ranking).

    A missing value counts as worst (more scenarios with a value wins first, e.g. converged
    more often); then the metric's direction in :data:`METRICS` decides."""
    better = METRICS[metric][1]
    (a, va, na), (b, vb, nb) = subject, baseline
    if better == "none" or (va is None and vb is None):
        return None
    if na != nb:
        return a if na > nb else b
    if va == vb:
        return "tie"
    return a if (va < vb) == (better == "lower") else b


def relative_difference(subject: float | None, baseline: float | None) -> float | None:
    """(subject - baseline) / |baseline|; None when undefined."""
    if subject is None or baseline is None or baseline == 0:
        return None
    return (subject - baseline) / abs(baseline)


def compare(
    aggregates: dict[str, dict[str, dict[str, Any]]], subject: str, baseline: str
) -> dict[str, dict[str, Any]]:
    """Per metric: relative difference of the means and the winner (subject vs baseline)."""
    out = {}
    for metric in METRICS:
        if metric not in aggregates[subject] or metric not in aggregates[baseline]:
            continue
        s, b = aggregates[subject][metric], aggregates[baseline][metric]
        out[metric] = {
            "relative_difference": relative_difference(s["mean"], b["mean"]),
            "winner": winner(metric, (subject, s["mean"], s["n"]), (baseline, b["mean"], b["n"])),
        }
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
) -> dict[str, Any]:
    """The ``metrics.json`` document (see evaluation/README.md)."""
    names = [c.name for c in controllers]
    per_controller = {
        name: {
            r.scenario.name: {
                **r.runs[name].metrics,
                "episodes": [
                    {"seed": s, **m}
                    for s, m in zip(r.runs[name].seeds, r.runs[name].episodes, strict=True)
                ],
            }
            for r in results
        }
        for name in names
    }
    aggregates = {
        name: aggregate_scenarios([r.runs[name].metrics for r in results]) for name in names
    }
    return {
        "schema_version": SCHEMA_VERSION,
        "created": created,
        "command": command,
        "env_id": env_id,
        "suite": suite,
        "episodes_per_scenario": episodes,
        "seed": seed,
        "max_seconds": max_seconds,
        "env_kwargs": env_kwargs,
        "subject": names[0],
        "baseline": baseline,
        "controllers": {c.name: {"description": c.description} for c in controllers},
        "settings": {
            "convergence_band_m": CONVERGENCE_BAND_M,
            "steady_window_s": STEADY_WINDOW_S,
            "forward_velocity_window": "second half of the episode",
        },
        "metric_definitions": {
            k: {"unit": u, "better": b, "description": d} for k, (u, b, d) in METRICS.items()
        },
        "scenarios": [
            {
                "name": r.scenario.name,
                "overrides": r.scenario.overrides,
                "env_kwargs": r.env_kwargs,
                "seeds": r.runs[names[0]].seeds,
            }
            for r in results
        ],
        "results": per_controller,
        "aggregates": aggregates,
        "comparison": compare(aggregates, names[0], baseline) if baseline else None,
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


def _fmt_aggregate(agg: dict[str, Any], total: int) -> str:
    if agg["mean"] is None:
        return f"— (n=0/{total})"
    text = f"{_fmt(agg['mean'])} ± {_fmt(agg['std'])}"
    return text + (f" (n={agg['n']}/{total})" if agg["n"] < total else "")


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    return [
        "| " + " | ".join(header) + " |",
        "|" + "|".join("---" for _ in header) + "|",
        *("| " + " | ".join(row) + " |" for row in rows),
    ]


def _directions() -> str:
    lower = [m for m, (_, b, _) in METRICS.items() if b == "lower"]
    higher = [m for m, (_, b, _) in METRICS.items() if b == "higher"]
    return (
        f"Lower is better for {', '.join(f'`{m}`' for m in lower)}; higher is better for "
        f"{', '.join(f'`{m}`' for m in higher)}. A missing value (e.g. never converged) counts "
        "as worst: the controller with values in more scenarios wins that metric first."
    )


def _summary_table(doc: dict[str, Any]) -> list[str]:
    names, baseline = list(doc["controllers"]), doc["baseline"]
    total = len(doc["scenarios"])
    header = ["metric", "unit", "better", *names]
    if baseline:
        header += ["rel. diff.", "winner"]
    rows = []
    for metric, (unit, better, _) in METRICS.items():
        if metric not in doc["aggregates"][names[0]]:
            continue
        row = [f"`{metric}`", unit, better]
        row += [_fmt_aggregate(doc["aggregates"][n][metric], total) for n in names]
        if baseline:
            c = doc["comparison"][metric]
            rel = c["relative_difference"]
            row += ["—" if rel is None else f"{100 * rel:+.1f} %", c["winner"] or "—"]
        rows.append(row)
    return _table(header, rows)


def _scenario_table(doc: dict[str, Any], scenario: str) -> list[str]:
    names, baseline = list(doc["controllers"]), doc["baseline"]
    header = ["metric", "unit", *names] + (["winner"] if baseline else [])
    rows = []
    for metric, (unit, _, _) in METRICS.items():
        if metric not in doc["results"][names[0]][scenario]:
            continue
        values = [doc["results"][n][scenario].get(metric) for n in names]
        row = [f"`{metric}`", unit, *(_fmt(v) for v in values)]
        if baseline:
            entries = [(n, v, int(v is not None)) for n, v in zip(names, values, strict=True)]
            row.append(winner(metric, entries[0], entries[1]) or "—")
        rows.append(row)
    return _table(header, rows)


def render_report(doc: dict[str, Any]) -> str:
    """report.md: summary table, per-scenario tables and plots, videos (relative paths)."""
    names, baseline = list(doc["controllers"]), doc["baseline"]
    title = f"`{names[0]}` vs `{baseline}`" if baseline else f"`{names[0]}`"
    lines = [
        f"# Evaluation: {title} on {doc['env_id']}, suite `{doc['suite']}`",
        "",
        *(f"- `{n}`: {c['description']}" for n, c in doc["controllers"].items()),
        f"- {len(doc['scenarios'])} scenarios × {doc['episodes_per_scenario']} episode(s), "
        f"seed {doc['seed']}"
        + (f", episodes capped at {doc['max_seconds']} s" if doc["max_seconds"] else "")
        + f"; created {doc['created']}. Every number is in `metrics.json`.",
        "",
        "## Summary",
        "",
        f"Mean ± std over scenarios (n: scenarios with a value, when not all). Steady state: "
        f"the last {doc['settings']['steady_window_s']:g} s (the last half of shorter "
        f"episodes); convergence band ±{doc['settings']['convergence_band_m']} m; rates are "
        "fractions of scenarios. "
        + (
            f"Relative difference: ({names[0]} − {baseline}) / abs({baseline}), of the means. "
            if baseline
            else ""
        )
        + _directions(),
        "",
        *_summary_table(doc),
        "",
        "## Scenarios",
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
