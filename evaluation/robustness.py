"""Robustness to fluid-coefficient error: LOS and a learned snake policy on a model whose
C_f, C_D, C_A differ from the nominal (identified) ones by a factor.

RAM's model matches its robot to about 10-15 %, so a controller tuned or trained on the
nominal coefficients meets that much error on hardware. This study runs the controllers on
the paper's trials of one gait (the snake's default suite ``paper``, ``robots/snake.py``) in
envs whose coefficients are scaled (``params`` overrides; each named group of coefficients scaled
together, the others nominal) and plots convergence time, steady cross-track error and energy
per metre against the factor::

    python -m evaluation.robustness [--run RUN_DIR] [--baseline los|ilos]
        [--scale C_f --scale C_D --scale C_A --scale C_f,C_D,C_A] [--factors 0.85,...,1.15]
        [--scenarios NAME,...] [--max-seconds T] [--out DIR]

Writes ``robustness.json`` and ``robustness.png`` to ``--out`` (default
``reports/robustness-<label>-<timestamp>/``). Without ``--run`` only the baseline runs. Bad
input: one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

from envs.common.metrics import aggregate
from envs.snake.randomization import RANDOMIZED
from envs.snake.task import SnakeTaskConfig
from evaluation import EvaluationError
from evaluation.arguments import OneLineParser
from evaluation.controllers import Controller, paper_controller
from evaluation.runner import run_suite
from evaluation.suites import get_suite
from robots import robot_for_env
from robots.base import Scenario
from robots.snake import ENV_ID as SNAKE_ENV

DEFAULT_FACTORS = (0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15)
DEFAULT_GROUPS = (("C_f",), ("C_D",), ("C_A",), RANDOMIZED)
# What the plot shows, per (controller, group, factor): the mean over the scenarios.
PLOTTED = {
    "convergence_time_s": "convergence time [s]",
    "steady_state_mean_abs_cross_track_m": "steady |cross-track| [m]",
    "energy_per_m_j": "energy per metre [J/m]",
}
# The env arguments the study sets itself (a run trained with randomization is evaluated on
# fixed coefficients).
_FIXED = {"fluid_randomization": 0.0, "fluid_fit": None}


def group_label(group: tuple[str, ...]) -> str:
    return "+".join(group)


def task_config(env_kwargs: dict[str, Any]) -> SnakeTaskConfig:
    """The env arguments, without randomization, as the env's config (bad ones: one line)."""
    try:
        return SnakeTaskConfig(**{**env_kwargs, **_FIXED})
    except (TypeError, ValueError) as exc:
        raise EvaluationError(f"env arguments: {exc}") from None


def analytic_config(env_kwargs: dict[str, Any]) -> SnakeTaskConfig:
    """:func:`task_config`, which must be on the analytic physics: MuJoCo's fluid model has
    other coefficients, so scaling C_f, C_D, C_A would not change it."""
    config = task_config(env_kwargs)
    if config.physics != "analytic":
        raise EvaluationError(
            f"physics={config.physics!r}: the study scales the analytic model's coefficients "
            "(evaluate the policy on physics='analytic')"
        )
    return config


def nominal_coefficients(env_kwargs: dict[str, Any]) -> dict[str, float]:
    """C_f, C_D, C_A of the robot these env arguments describe (preset and ``params``)."""
    params = task_config(env_kwargs).snake_params()
    return {name: getattr(params, name) for name in RANDOMIZED}


def scaled_scenarios(
    scenarios: tuple[Scenario, ...],
    base_kwargs: dict[str, Any],
    group: tuple[str, ...],
    factor: float,
) -> tuple[Scenario, ...]:
    """``scenarios`` with the coefficients of ``group`` times ``factor`` (on each scenario's
    robot: the scenario's gait selects its identified preset)."""
    out = []
    for s in scenarios:
        kwargs = {**base_kwargs, **s.overrides}
        nominal = nominal_coefficients(kwargs)
        params = {**kwargs.get("params", {}), **{c: factor * nominal[c] for c in group}}
        out.append(Scenario(s.name, {**s.overrides, **_FIXED, "params": params}, s.seed))
    return tuple(out)


def study(
    controllers: list[Controller],
    base_kwargs: dict[str, Any],
    scenarios: tuple[Scenario, ...],
    groups: tuple[tuple[str, ...], ...],
    factors: tuple[float, ...],
    max_seconds: float | None = None,
    log=None,
) -> dict[str, Any]:
    """Every controller on every scenario for every (group, factor); the per-scenario metrics
    and their aggregate (mean, std, n over scenarios) per controller, group and factor."""
    log = log or sys.stderr
    results: dict[str, Any] = {c.name: {} for c in controllers}
    for group in groups:
        label = group_label(group)
        for c in controllers:
            results[c.name][label] = []
        for factor in factors:
            print(f"{label} x {factor:g}:", file=log)
            runs = run_suite(
                SNAKE_ENV,
                base_kwargs,
                controllers,
                scaled_scenarios(scenarios, base_kwargs, group, factor),
                episodes=1,
                seed=0,
                max_seconds=max_seconds,
                log=log,
            )
            for c in controllers:
                # One episode per scenario (the paper trials' starts are fixed).
                per_scenario = {r.scenario.name: r.runs[c.name].episodes[0] for r in runs}
                results[c.name][label].append(
                    {
                        "factor": factor,
                        "scenarios": per_scenario,
                        "aggregate": aggregate(list(per_scenario.values())),
                    }
                )
    return results


def plot(results: dict[str, Any], n_scenarios: int, path: Path) -> None:
    """Rows: the metrics of :data:`PLOTTED`; columns: the coefficient groups; one line per
    controller: the mean over the scenarios (convergence time: over those that converged,
    marked k/n where fewer than all did)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    controllers = list(results)
    groups = list(results[controllers[0]])
    fig, axes = plt.subplots(
        len(PLOTTED),
        len(groups),
        figsize=(3.2 * len(groups), 2.6 * len(PLOTTED)),
        squeeze=False,
        sharey="row",  # one scale per metric: the groups compare at a glance
    )
    for col, group in enumerate(groups):
        for row, (key, label) in enumerate(PLOTTED.items()):
            ax = axes[row, col]
            for name in controllers:
                points = results[name][group]
                x = [p["factor"] for p in points]
                y = [p["aggregate"][key]["mean"] for p in points]
                y = [math.nan if v is None else v for v in y]
                ax.plot(x, y, "o-", label=name)
                if key == "convergence_time_s":
                    for xi, yi, p in zip(x, y, points, strict=True):
                        n = p["aggregate"][key]["n"]
                        if n < n_scenarios and math.isfinite(yi):
                            ax.annotate(f"{n}/{n_scenarios}", (xi, yi), fontsize=7)
            ax.axvline(1.0, color="0.7", lw=0.8)
            ax.grid(alpha=0.3)
            if row == 0:
                ax.set_title(f"{group} x factor")
            if row == len(PLOTTED) - 1:
                ax.set_xlabel("factor on the nominal coefficients")
            if col == 0:
                ax.set_ylabel(label)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"fluid-coefficient error, mean over {n_scenarios} paper trials", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---- command line ------------------------------------------------------------------------
class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, no usage block
        self.exit(2, f"{self.prog}: error: {message}\n")


def _factors(text: str) -> tuple[float, ...]:
    try:
        values = tuple(float(s) for s in text.split(",") if s.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected numbers separated by commas ({text!r})"
        ) from None
    if not values or not all(math.isfinite(v) and 0.0 < v <= 3.0 for v in values):
        raise argparse.ArgumentTypeError(f"factors must be numbers in (0, 3] (got {text!r})")
    return values


def _group(text: str) -> tuple[str, ...]:
    names = tuple(s.strip() for s in text.split(",") if s.strip())
    unknown = [n for n in names if n not in RANDOMIZED]
    if not names or unknown or len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(
            f"expected distinct names of {list(RANDOMIZED)} separated by commas ({text!r})"
        )
    return names


def _parser() -> argparse.ArgumentParser:
    p = OneLineParser(
        prog="python -m evaluation.robustness",
        description="LOS and a learned snake policy against fluid-coefficient error.",
    )
    p.add_argument("--run", type=Path, metavar="RUN_DIR", help="a snake training run folder")
    robot = robot_for_env(SNAKE_ENV)
    p.add_argument(
        "--baseline",
        choices=[b.name for b in robot.baselines],
        default=robot.paper_controller.name,
        help="the paper controller beside the run (default: the robot's first, LOS)",
    )
    p.add_argument(
        "--scale",
        type=_group,
        action="append",
        metavar="C_f[,C_D,...]",
        help="coefficients scaled together (repeatable; default: each alone and all three)",
    )
    p.add_argument("--factors", type=_factors, default=DEFAULT_FACTORS, help="e.g. 0.85,1,1.15")
    p.add_argument(
        "--scenarios",
        help="paper trials to run (default: those of the run's gait, else lateral)",
    )
    p.add_argument("--max-seconds", type=float, help="episode length (default 120 s)")
    p.add_argument("--out", type=Path, help="output folder")
    return p


def _select(names: str | None, gait: str) -> tuple[Scenario, ...]:
    _, paper = get_suite(SNAKE_ENV, None)  # the robot's default suite: the paper's trials
    if names is None:
        return tuple(s for s in paper if s.overrides["gait"] == gait)
    by_name = {s.name: s for s in paper}
    wanted = [n.strip() for n in names.split(",") if n.strip()]
    unknown = [n for n in wanted if n not in by_name]
    if not wanted or unknown:
        raise EvaluationError(f"--scenarios: unknown {unknown}; choose from {sorted(by_name)}")
    return tuple(by_name[n] for n in wanted)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.max_seconds is not None and not (
            math.isfinite(args.max_seconds) and args.max_seconds > 0
        ):
            raise EvaluationError("--max-seconds must be a finite number > 0")
        controllers, base_kwargs, label = [], {}, args.baseline
        if args.run is not None:
            from evaluation.learned import load_run  # imports torch and SB3

            learned = load_run(args.run)
            if learned.controller.env_id != SNAKE_ENV:
                raise EvaluationError(f"{args.run}: not a {SNAKE_ENV} run")
            controllers.append(learned.controller)
            base_kwargs, label = dict(learned.env_kwargs), learned.label
        controllers.append(paper_controller(args.baseline, SNAKE_ENV))
        gait = analytic_config(base_kwargs).gait_kind
        scenarios = _select(args.scenarios, gait)
        groups = tuple(args.scale or DEFAULT_GROUPS)
        start = time.perf_counter()
        results = study(controllers, base_kwargs, scenarios, groups, args.factors, args.max_seconds)
    except EvaluationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = args.out or Path("reports") / f"robustness-{label}-{time.strftime('%Y%m%d-%H%M%S')}"
    out.mkdir(parents=True, exist_ok=True)
    doc = {
        "controllers": [c.name for c in controllers],
        "env_kwargs": base_kwargs,
        "scenarios": [s.name for s in scenarios],
        "groups": [group_label(g) for g in groups],
        "factors": list(args.factors),
        "command": " ".join(sys.argv),
        "results": results,
    }
    (out / "robustness.json").write_text(json.dumps(doc, indent=1, default=str))
    plot(results, len(scenarios), out / "robustness.png")
    print(summary(results), file=sys.stderr)
    print(f"wrote {out}/robustness.json, robustness.png ({time.perf_counter() - start:.0f} s)")
    return 0


def summary(results: dict[str, Any]) -> str:
    """One line per controller and group: the plotted means at each factor."""
    lines = []
    for name, groups in results.items():
        for group, points in groups.items():
            cells = []
            for p in points:
                a = p["aggregate"]
                values = [a[k]["mean"] for k in PLOTTED]
                text = "/".join("-" if v is None else f"{v:.3g}" for v in values)
                cells.append(f"{p['factor']:g}: {text}")
            lines.append(f"{name} {group} (conv s / steady m / J/m): " + "; ".join(cells))
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
