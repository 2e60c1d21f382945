"""A study's results, from its database and its run folders: ``sweep.py --study NAME --summary``.

Writes ``<runs>/<study>/summary.json``, ``summary.md``, ``curves.png`` and, for a gains
study, ``gains.json`` (the best gains, the file ``evaluate.py --gains`` reads):

* trial counts by state; the best trials (value, parameters, the metric's mean and 95 %
  confidence interval over the trial's seeds);
* the seeds' mean and 95 % CI of every evaluation metric: over all seeds of a seeds study, over
  the best trial's seeds otherwise (Student's t interval, ``mean +- t(0.975, n-1) s / sqrt(n)``);
* parameter importances (optuna's default evaluator, PED-ANOVA) for searches;
* one plot: the learning curves (``eval/<metric>`` from each run's TensorBoard events) as the
  mean over seeds with its 95 % CI band, for the seeds of a seeds study or the best trials of a
  search; for a gains study (no learning) the objective over trials and the best so far.

Run folders on other machines (PostgreSQL studies) are counted and named, not plotted.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import optuna
from optuna.trial import FrozenTrial, TrialState

from evaluation.statistics import t_half_width
from sweeps.study import StudyDefinition
from sweeps.trials import episode_seeds

GAINS_FILE = "gains.json"  # gains studies: the best gains (evaluate.py --gains)
BEST_SHOWN = 5  # best trials listed
CURVES_SHOWN = 3  # best trials drawn (searches)
MIN_TRIALS_FOR_IMPORTANCE = 2


def mean_ci(values: list[float]) -> dict[str, Any]:
    """Mean, sample std, n and the half-width of the 95 % t confidence interval (None if n < 2)."""
    x = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    n = len(x)
    if n == 0:
        return {"mean": None, "std": None, "ci95": None, "n": 0}
    std = float(np.std(x, ddof=1)) if n > 1 else None
    half = t_half_width(x)
    return {"mean": float(np.mean(x)), "std": std, "ci95": half, "n": n}


def metrics_over_seeds(trials: list[FrozenTrial]) -> dict[str, dict[str, Any]]:
    """Every metric's :func:`mean_ci` over the seeds of ``trials`` (user attr ``seed_metrics``)."""
    per_seed = [m for t in trials for m in t.user_attrs.get("seed_metrics", {}).values()]
    names = sorted({k for m in per_seed for k in m})
    return {k: mean_ci([m[k] for m in per_seed if k in m]) for k in names}


def ranked(study: optuna.Study, direction: str) -> list[FrozenTrial]:
    done = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    return sorted(done, key=lambda t: t.value, reverse=direction == "maximize")


def _importances(study: optuna.Study, definition: StudyDefinition) -> dict[str, Any]:
    if definition.kind == "seeds":
        return {"values": None, "note": "not a search"}
    complete = len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))
    if complete < MIN_TRIALS_FOR_IMPORTANCE:
        return {"values": None, "note": f"{complete} complete trials (needs 2 or more)"}
    try:
        values = optuna.importance.get_param_importances(study)
    except (RuntimeError, ValueError) as exc:
        return {"values": None, "note": str(exc).splitlines()[0]}
    note = f"from {complete} complete trials"
    return {"values": {k: float(v) for k, v in values.items()}, "note": note}


def eval_curve(run_dir: Path, metric: str) -> dict[int, float] | None:
    """``eval/<metric>`` by step from a run folder's TensorBoard events (None if absent)."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    tb = Path(run_dir) / "tb"
    if not tb.is_dir():
        return None
    curve: dict[int, float] = {}
    for folder in sorted(p for p in tb.iterdir() if p.is_dir()):
        events = EventAccumulator(str(folder), size_guidance={"scalars": 0})
        events.Reload()
        if f"eval/{metric}" in events.Tags()["scalars"]:
            curve.update({e.step: e.value for e in events.Scalars(f"eval/{metric}")})
    return curve or None


def band(curves: list[dict[int, float]]) -> dict[str, list[float]]:
    """Mean and 95 % CI over curves at the steps they all have."""
    steps = sorted(set.intersection(*(set(c) for c in curves)))
    rows = [mean_ci([c[s] for c in curves]) for s in steps]
    return {
        "steps": steps,
        "mean": [r["mean"] for r in rows],
        "ci95": [r["ci95"] if r["ci95"] is not None else 0.0 for r in rows],
    }


def _curve_groups(best: list[FrozenTrial], definition: StudyDefinition) -> dict[str, list[str]]:
    if definition.kind == "seeds":
        return {"all seeds": [d for t in best for d in t.user_attrs.get("run_dirs", [])]}
    return {f"trial {t.number}": t.user_attrs.get("run_dirs", []) for t in best[:CURVES_SHOWN]}


def _plot(path: Path, definition: StudyDefinition, study: optuna.Study, bands: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    if definition.kind == "gains":
        done = sorted(
            study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)), key=lambda t: t.number
        )
        values = [t.value for t in done]
        best = (
            np.maximum.accumulate if definition.direction == "maximize" else np.minimum.accumulate
        )
        ax.plot([t.number for t in done], values, "o", label="trial")
        if values:
            ax.plot([t.number for t in done], best(values), "-", label="best so far")
        ax.set_xlabel("trial")
    else:
        for label, b in bands.items():
            steps, mean, ci = np.array(b["steps"]), np.array(b["mean"]), np.array(b["ci95"])
            ax.plot(steps, mean, label=f"{label} (n={b['n']})")
            ax.fill_between(steps, mean - ci, mean + ci, alpha=0.25)
        ax.set_xlabel("env steps")
    ax.set_ylabel(definition.metric)
    what = "per trial" if definition.kind == "gains" else "mean, 95 % CI over seeds"
    ax.set_title(f"{path.parent.name}: {definition.metric} ({what})")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def gains_document(study: optuna.Study, definition: StudyDefinition) -> dict[str, Any]:
    """The best trial's gains as ``evaluate.py --gains FILE`` reads them (docs/controllers.md),
    with what produced them: the study, its objective, env and budget."""
    best = ranked(study, definition.direction)[0]
    return {
        "controller": definition.controller,
        "gains": best.params,
        "study": study.study_name,
        "objective": objective_of(definition),
        "value": best.value,
        "trial": best.number,
        "env": definition.config["env"],
        "budget": {
            "trials": definition.trials,
            "episodes_per_trial": len(definition.seeds),
            "sampler": "TPE",
        },
        "episode_seeds": episode_seeds(definition),
    }


def objective_of(definition: StudyDefinition) -> dict[str, Any]:
    """The objective as the summary states it (gains studies: statistic, missing, limits)."""
    out: dict[str, Any] = {"metric": definition.metric, "direction": definition.direction}
    if definition.kind == "gains":
        out |= {
            "statistic": definition.statistic,
            "missing": definition.missing,
            "limits": definition.limits,
            "penalty": definition.penalty,
        }
    return out


def describe_objective(obj: dict[str, Any]) -> str:
    """One sentence: what the study optimized."""
    text = f"{obj['direction']} the {obj.get('statistic', 'mean')} of `{obj['metric']}`"
    if obj.get("missing") is not None:
        text += f" (an episode without one counts {obj['missing']:g})"
    if obj.get("limits"):
        limits = ", ".join(f"mean `{k}` <= {v:g}" for k, v in obj["limits"].items())
        text += f", penalized {obj['penalty']:g} per unit of relative excess over {limits}"
    return text


def summarize(study: optuna.Study, definition: StudyDefinition, out_dir: Path) -> dict[str, Any]:
    """Compute the summary, write ``summary.json``, ``summary.md``, ``curves.png``; return it."""
    trials = study.get_trials(deepcopy=False)
    best = ranked(study, definition.direction)
    counts = {s.name.lower(): sum(t.state == s for t in trials) for s in TrialState}
    bands, missing = {}, []
    if definition.kind != "gains":
        for label, dirs in _curve_groups(best, definition).items():
            curves = []
            for d in dirs:
                curve = eval_curve(Path(d), definition.metric)
                curves.append(curve) if curve else missing.append(d)
            if curves:
                bands[label] = {**band(curves), "n": len(curves)}
    summary = {
        "study": study.study_name,
        "kind": definition.kind,
        "objective": objective_of(definition),
        "trials": counts,
        "best_trials": [
            {
                "number": t.number,
                "value": t.value,
                "params": t.params,
                "metric_over_seeds": mean_ci(
                    [
                        m.get(definition.metric)
                        for m in t.user_attrs.get("seed_metrics", {}).values()
                    ]
                ),
                "run_dirs": t.user_attrs.get("run_dirs", []),
            }
            for t in best[:BEST_SHOWN]
        ],
        "metrics_over_seeds": {
            "of": "all seeds" if definition.kind == "seeds" else "the best trial's seeds",
            "metrics": metrics_over_seeds(best if definition.kind == "seeds" else best[:1]),
        },
        "importances": _importances(study, definition),
        "curves": bands,
        "runs_not_found": missing,
    }
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    (out_dir / "summary.md").write_text(render_markdown(summary))
    if definition.kind == "gains" and best:
        (out_dir / GAINS_FILE).write_text(json.dumps(gains_document(study, definition), indent=2))
    _plot(out_dir / "curves.png", definition, study, bands)
    return summary


def _fmt(stat: dict[str, Any]) -> str:
    if stat["mean"] is None:
        return "-"
    ci = f" ± {stat['ci95']:.4g}" if stat["ci95"] is not None else ""
    return f"{stat['mean']:.4g}{ci} (n={stat['n']})"


def render_markdown(summary: dict[str, Any]) -> str:
    obj = summary["objective"]
    lines = [
        f"# Study {summary['study']} ({summary['kind']})",
        "",
        f"Objective: {describe_objective(obj)}. Trials: "
        + ", ".join(f"{n} {s}" for s, n in summary["trials"].items() if n),
        "",
        "## Best trials",
        "",
        f"| trial | value | {obj['metric']} over seeds (mean ± 95 % CI) | parameters |",
        "|---|---|---|---|",
    ]
    for t in summary["best_trials"]:
        params = ", ".join(f"`{k}`={v}" for k, v in t["params"].items())
        lines.append(
            f"| {t['number']} | {t['value']:.6g} | {_fmt(t['metric_over_seeds'])} | {params} |"
        )
    seeds = summary["metrics_over_seeds"]
    lines += ["", f"## Metrics over {seeds['of']} (mean ± 95 % CI)", "", "| metric | value |"]
    lines += ["|---|---|"] + [f"| `{k}` | {_fmt(v)} |" for k, v in seeds["metrics"].items()]
    imp = summary["importances"]
    if summary["kind"] != "seeds":
        lines += ["", "## Parameter importances", ""]
        if imp["values"]:
            lines += [f"- `{k}`: {v:.3f}" for k, v in imp["values"].items()]
            lines += ["", f"(PED-ANOVA, {imp['note']})"]
        else:
            lines.append(f"not available: {imp['note']}")
    lines += ["", "![curves](curves.png)"]
    if summary["runs_not_found"]:
        lines += ["", f"Run folders not on this machine: {len(summary['runs_not_found'])}"]
    return "\n".join(lines) + "\n"
