"""Figures of the gait-modulation track (docs/tasks.md#gait-modulation, issue 11 item 4)::

    python -m evaluation.gait_plane plane --out docs/gait_plane.png \
        [--sweep docs/gait_sweep.json] [--reference EVAL_DIR] EVAL_DIR...
    python -m evaluation.gait_plane trace --run RUN --out docs/gait_trace.png [--suite S]

``plane``: the energy-per-metre vs speed plane. Every gait of the sweep (``python -m
baselines.gait_sweep``'s document) faint, its front and 0.9x the front (the track's energy
target); each baseline of the evaluations (``--reference``: a further evaluation of the same
episodes, e.g. ``evaluate.py --controller los-sweep --baseline los``: LOS with the sweep's gait
for v* and LOS at the paper's gait) at its steady (speed, J/m) per commanded speed, the mean over
its episodes; and the subject (the ``policy`` of each EVAL_DIR, one ``evaluate.py --out`` folder
per training seed) per commanded speed: each seed's mean steady speed and steady J/m over the
scenario's episodes, then the mean over seeds with the 95 % Student-t interval over seeds on
both axes (``evaluation.statistics.t_half_width``), as ``evaluation.seeds`` takes it.

``trace``: the run's policy on the first held-out episode of every scenario of the suite
(default: the robot's first suite whose every scenario commands a speed, ``gait-modulation``
for the snake): the commanded gait frequency omega and amplitude alpha beside the
joint offset phi_0 over time, and the filtered path speed against v*.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from agents.rollout import rollout
from baselines.gait_sweep import SHIPPED_SWEEP
from evaluation import EvaluationError
from evaluation.arguments import OneLineParser, positive
from evaluation.learned import load_run
from evaluation.runner import scenario_env_kwargs
from evaluation.seeds import check_same_episodes, controller_statistic, read_evaluation
from evaluation.statistics import t_half_width
from evaluation.suites import get_suite
from robots import robot_for_env

SUBJECT = "policy"
SPEED = "steady_state_along_path_speed_m_s"
ENERGY = "steady_state_energy_per_m_j"
TARGET_FRACTION = 0.9  # issue 11: steady J/m <= 0.9x the best sinusoidal gait at v*
TRACE_SERIES = ("time", "omega", "alpha", "joint_offset", "filtered_path_speed", "commanded_speed")
WAVE_SERIES = ("delta", "amplitude_taper", "lag_taper")  # with the env's modulate_wave


def _commanded_speeds(document: dict[str, Any]) -> dict[str, float]:
    """Scenario name -> its commanded speed v* [m/s] (every scenario must carry one)."""
    speeds = {}
    for scenario in document["scenarios"]:
        v = scenario["env_kwargs"].get("commanded_speed")
        if v is None:
            raise EvaluationError(
                f"scenario {scenario['name']!r} has no commanded speed (evaluate on a "
                "gait-modulation suite)"
            )
        speeds[scenario["name"]] = float(v)
    return speeds


def seed_points(sources: list[Path], subject: str = SUBJECT) -> list[dict[str, Any]]:
    """Per commanded speed: each seed's mean steady speed and J/m over the scenario's
    episodes, their means over seeds and the 95 % t half-widths (None below two seeds)."""
    documents = [read_evaluation(s) for s in sources]
    check_same_episodes(documents, sources)
    points = []
    for name, v in _commanded_speeds(documents[0]).items():
        point: dict[str, Any] = {"scenario": name, "commanded_speed": v}
        for key, metric in (("speed", SPEED), ("energy", ENERGY)):
            per_seed = [controller_statistic(d, subject, metric, "mean", name) for d in documents]
            point[f"{key}_per_seed"] = per_seed
            point[key] = float(np.mean(per_seed))
            point[f"{key}_half"] = t_half_width(np.asarray(per_seed))
        points.append(point)
    return points


def baseline_points(sources: list[Path], subject: str = SUBJECT) -> dict[str, list[tuple]]:
    """Every controller but the subject: (speed, J/m) per commanded speed, episode means."""
    documents = [read_evaluation(s) for s in sources]
    check_same_episodes(documents, sources)
    out: dict[str, list[tuple]] = {}
    for document in documents:
        names = list(_commanded_speeds(document))
        for controller in document["results"]:
            if controller == subject or controller in out:
                continue
            out[controller] = [
                tuple(
                    controller_statistic(document, controller, m, "mean", n)
                    for m in (SPEED, ENERGY)
                )
                for n in names
            ]
    return out


def plot_plane(
    path: Path,
    sweep: dict[str, Any],
    points: list[dict[str, Any]],
    baselines: dict[str, list[tuple]],
    seeds: int,
) -> None:
    """The plane: sweep gaits (faint), front, 0.9x front, baselines, the subject's seeds and
    their mean with its intervals (the axis starts at 0.8x the front's lowest J/m; an interval
    reaching below is drawn to it)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9.5, 4.8))
    gaits = [p for p in sweep["points"] if p["energy_per_m_j"]]
    ax.scatter(
        [p["speed_m_s"] for p in gaits],
        [p["energy_per_m_j"] for p in gaits],
        s=10,
        color="0.6",
        alpha=0.35,
        label=f"sinusoidal gaits with LOS ({len(gaits)}, the sweep)",
    )
    front = sorted(sweep["front"], key=lambda p: p["speed_m_s"])
    x = np.array([p["speed_m_s"] for p in front])
    y = np.array([p["energy_per_m_j"] for p in front])
    ax.plot(x, y, "k-", lw=1.2, label="front: best sinusoidal gait at a speed")
    ax.plot(x, TARGET_FRACTION * y, "k--", lw=0.9, label=f"{TARGET_FRACTION:g}x front (target)")
    for (name, xy), marker in zip(baselines.items(), "s^Dv", strict=False):
        ax.scatter(*zip(*xy, strict=True), s=45, marker=marker, label=name, zorder=3)
    ax.scatter(
        [v for p in points for v in p["speed_per_seed"]],
        [e for p in points for e in p["energy_per_seed"]],
        s=12,
        color="tab:red",
        alpha=0.4,
        label=f"{SUBJECT}, each seed",
    )
    bottom = 0.8 * float(np.min(y))  # the axis starts below the front
    energy = np.array([p["energy"] for p in points])
    half = np.array([p["energy_half"] or 0.0 for p in points])
    ax.errorbar(
        [p["speed"] for p in points],
        energy,
        xerr=[p["speed_half"] or 0.0 for p in points],
        yerr=[np.clip(np.minimum(half, energy - bottom), 0.0, None), half],  # to the axis
        fmt="*",
        ms=11,
        color="tab:red",
        capsize=3,
        zorder=4,
        label=f"{SUBJECT}, mean over {seeds} seed(s), 95 % CI",
    )
    for k, p in enumerate(points):
        ax.axvline(
            p["commanded_speed"], color="tab:red", ls=":", lw=1, label="v*" if k == 0 else None
        )
    ax.set_yscale("log")
    ax.set_ylim(bottom=bottom)
    ax.set_xlabel("steady along-path speed [m/s]")
    ax.set_ylabel("steady energy per metre [J/m]")
    ax.set_title("Gait modulation: energy per metre vs speed (steady state)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def commanded_speed_suite(env_id: str) -> str:
    """The first suite of ``env_id``'s robot whose every scenario commands a path speed."""
    for name, scenarios in robot_for_env(env_id).suites.items():
        if all("commanded_speed" in s.overrides for s in scenarios):
            return name
    raise EvaluationError(f"{env_id}: no suite commands a path speed")


def traces(run: Path, suite: str | None, max_seconds: float | None = None) -> dict[str, dict]:
    """Scenario name -> the series of :data:`TRACE_SERIES` (and of :data:`WAVE_SERIES` when the
    policy shapes the wave) of the run's policy on the scenario's first held-out episode of
    ``suite`` (None: :func:`commanded_speed_suite`)."""
    learned = load_run(run)
    env_id = learned.controller.env_id
    _, scenarios = get_suite(env_id, suite or commanded_speed_suite(env_id))
    out = {}
    for scenario in scenarios:
        kwargs = scenario_env_kwargs(learned.env_kwargs, scenario, max_seconds)
        env = gym.make(env_id, **{**kwargs, **learned.controller.env_overrides})
        episode = rollout(env, learned.controller.make_policy(env), scenario.episode_seeds(0, 1)[0])
        env.close()
        missing = [k for k in TRACE_SERIES if k not in episode.series]
        if missing:
            raise EvaluationError(
                f"{run}: its env reports no {', '.join(missing)} (a policy that modulates the "
                "frequency and amplitude at a commanded speed is needed)"
            )
        kept = TRACE_SERIES + tuple(k for k in WAVE_SERIES if k in episode.series)
        out[scenario.name] = {k: episode.series[k] for k in kept}
    return out


def plot_trace(path: Path, series: dict[str, dict], title: str) -> None:
    """Per scenario (a column): omega and alpha (and the wave's delta and tapers), phi_0,
    filtered speed against v*."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(
        3, len(series), figsize=(4.2 * len(series), 6.5), sharex="col", squeeze=False
    )
    for column, (name, s) in zip(axes.T, series.items(), strict=True):
        t = s["time"]
        gait, offset, speed = column
        gait.plot(t, np.degrees(s["omega"]), color="tab:blue", label="omega [deg/s]")
        gait.plot(t, np.degrees(s["alpha"]), color="tab:orange", label="alpha [deg]")
        for key, color in zip(WAVE_SERIES, ("tab:purple", "tab:brown", "tab:gray"), strict=True):
            if key in s:
                gait.plot(t, np.degrees(s[key]), color=color, label=f"{key} [deg]")
        gait.set_title(name)
        offset.plot(t, np.degrees(s["joint_offset"]), color="tab:green")
        offset.set_ylabel("phi_0 [deg]")
        speed.plot(t, s["filtered_path_speed"], color="tab:red", label="filtered path speed")
        speed.plot(t, s["commanded_speed"], "k--", lw=1, label="v*")
        speed.set_ylabel("[m/s]")
        speed.set_xlabel("time [s]")
        for ax in column:
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[2, 0].legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    p = OneLineParser(
        prog="python -m evaluation.gait_plane",
        description="Gait-modulation figures: the energy-per-metre vs speed plane over "
        "training seeds, and the commanded gait over an episode.",
    )
    commands = p.add_subparsers(dest="command", required=True)
    plane = commands.add_parser("plane", help="the plane over training seeds")
    plane.add_argument("evaluations", nargs="+", type=Path, help="evaluate.py --out, one a seed")
    plane.add_argument(
        "--sweep", type=Path, default=SHIPPED_SWEEP, help="gait sweep document (default shipped)"
    )
    plane.add_argument(
        "--reference",
        type=Path,
        action="append",
        default=[],
        help="an evaluation of the same episodes whose controllers are drawn as baselines; "
        "repeatable",
    )
    plane.add_argument("--out", type=Path, required=True, help="the PNG to write")
    trace = commands.add_parser("trace", help="the commanded gait over an episode")
    trace.add_argument("--run", type=Path, required=True, help="a training run folder")
    trace.add_argument("--suite", help="default: the first suite that commands a path speed")
    trace.add_argument(
        "--max-seconds", type=positive(float), help="cap the episodes (quick looks and tests)"
    )
    trace.add_argument("--out", type=Path, required=True, help="the PNG to write")
    for sub in (plane, trace):
        sub.error = p.error  # one-line errors for the subcommands too
    args = p.parse_args(argv)
    try:
        if args.command == "plane":
            try:
                sweep = json.loads(args.sweep.read_text())
            except (OSError, json.JSONDecodeError) as exc:
                raise EvaluationError(f"{args.sweep}: not a gait sweep document ({exc})") from None
            points = seed_points(args.evaluations)
            baselines = baseline_points([*args.evaluations[:1], *args.reference])
            plot_plane(args.out, sweep, points, baselines, len(args.evaluations))
            for q in points:
                print(
                    f"{q['scenario']}: speed {q['speed']:.4f} m/s (v* {q['commanded_speed']}), "
                    f"steady {q['energy']:.1f} J/m"
                )
        else:
            series = traces(args.run, args.suite, args.max_seconds)
            plot_trace(args.out, series, f"{args.run}: commanded gait and phi_0")
    except EvaluationError as exc:
        print(f"{p.prog}: error: {exc}", file=sys.stderr)
        return 2
    print(f"{args.command}: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
