"""How fast could any steering of the snake's fixed gait converge? A straight-swim bound.

    python -m evaluation.steering_bound [--config configs/snake_steer_ppo.yaml]
        [--suite SUITE] [--episodes 20] [--compare EVAL_DIR ...] [--json FILE]

The steering track (issue 11, docs/learning.md#a-bound-on-the-convergence-time) gives the
agent LOS's authority: the joint offset phi_0 within +-phi0_max, on the paper's gait. An
idealized controller with that authority turns on the spot at the gait's steepest yaw rate
(phi_0 at its limit), swims straight at the path at the gait's straight-line speed (phi_0 = 0)
and turns back inside the convergence band. Its convergence time from offset d and heading
error psi, approaching at an angle beta to the path, is

    T(beta) = |psi - (-side * beta)| / r_max  +  max(d - band - 2 R, 0) / (v sin beta),

minimized over beta in (0, 90 deg]; the displacement of the turns is at most 2 R (the turning
circle's diameter) and the final turn is free (it is made inside the band). ``v``, ``r_max``
and ``R`` are measured on the env (:func:`measure_gait`), not assumed. It bounds every
controller that swims no faster than the gait does on a straight line; a policy that swims
faster by modulating phi_0 (as PPO's do) can beat it, and ``--compare`` counts where.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

from agents.config import ConfigError, load_config
from envs.common.path import wrap_angle
from evaluation import EvaluationError
from evaluation.arguments import OneLineParser, positive
from evaluation.seeds import episodes_of, read_evaluation
from evaluation.suites import get_suite

STRAIGHT_FIT_FROM_S = 20.0  # [s] the straight run's speed is fitted after the start from rest
TURN_FROM_S = 30.0  # [s] the turning run's yaw rate is measured after its transient
RUN_S = 60.0  # [s] length of both runs


@dataclass(frozen=True)
class GaitLimits:
    """What the gait can do with phi_0 alone: straight speed, steepest turn."""

    speed_m_s: float  # along a straight path, phi_0 = 0
    yaw_rate_rad_s: float  # steady, phi_0 at its limit
    turn_radius_m: float  # of the CM's circle at that yaw rate


def _run(env_id: str, env_kwargs: dict, action: float) -> tuple[np.ndarray, ...]:
    """Times, CM positions and unwrapped heading errors of a run from rest on the path."""
    kwargs = {
        **env_kwargs,
        "start_offset_range": [0.0, 0.0],
        "start_heading_max_deg": 0.0,
        "max_episode_seconds": RUN_S,
    }
    env = gym.make(env_id, **kwargs)
    if not hasattr(env.unwrapped.config, "phi0_max_deg") or env.action_space.shape != (1,):
        raise EvaluationError(
            f"the bound needs a steering-only env (one action: phi_0 within phi0_max_deg); "
            f"{env_id} with these arguments has action space {env.action_space}"
        )
    env.reset(seed=0)
    times, positions, headings = [], [], []
    done = False
    while not done:
        _, _, terminated, truncated, info = env.step(np.full(1, action, dtype=np.float32))
        times.append(info["time"])
        positions.append(info["position"])
        headings.append(info["heading_error"])
        done = terminated or truncated
    env.close()
    return np.array(times), np.array(positions), np.unwrap(np.array(headings))


def measure_gait(env_id: str, env_kwargs: dict) -> GaitLimits:
    """The gait's straight speed (slope of x(t) after 20 s) and steepest steady turn."""
    times, positions, _ = _run(env_id, env_kwargs, 0.0)
    late = times >= STRAIGHT_FIT_FROM_S
    speed = float(np.polyfit(times[late], positions[late, 0], 1)[0])
    times, positions, headings = _run(env_id, env_kwargs, 1.0)
    late = times >= TURN_FROM_S
    duration = times[late][-1] - times[late][0]
    yaw_rate = abs(headings[late][-1] - headings[late][0]) / duration
    path_length = np.linalg.norm(np.diff(positions[late], axis=0), axis=1).sum()
    return GaitLimits(speed, float(yaw_rate), float(path_length / duration / yaw_rate))


def straight_swim_bound(
    offset_m: float, heading_error: float, side: float, limits: GaitLimits, band_m: float
) -> float:
    """The idealized convergence time [s] from ``offset_m`` off the path on ``side`` (+1 left,
    -1 right) with ``heading_error`` [rad] (module docstring)."""
    distance = max(offset_m - band_m - 2.0 * limits.turn_radius_m, 0.0)
    beta = np.radians(np.linspace(0.5, 90.0, 180))  # approach angles to the path
    turn = np.abs(wrap_angle(heading_error + side * beta))
    straight = distance / (limits.speed_m_s * np.sin(beta))
    return float(np.min(turn / limits.yaw_rate_rad_s + straight))


def suite_bounds(
    env_kwargs: dict, suite: str, episodes: int, limits: GaitLimits, env_id: str
) -> dict[tuple[str, int], float]:
    """The bound of every episode of ``suite``: its start is read after the first control step
    (the env reports positions in ``info``), whose duration the bound adds back."""
    _, scenarios = get_suite(env_id, suite)
    bounds = {}
    for scenario in scenarios:
        env = gym.make(env_id, **{**env_kwargs, **scenario.overrides})
        band = env.unwrapped.config.convergence_band
        for seed in scenario.episode_seeds(0, episodes):
            env.reset(seed=int(seed))
            _, _, _, _, info = env.step(np.zeros(1, dtype=np.float32))
            cross = info["cross_track_error"]
            bounds[(scenario.name, int(seed))] = info["time"] + straight_swim_bound(
                abs(cross), info["heading_error"], math.copysign(1.0, cross), limits, band
            )
        env.close()
    return bounds


def compare(bounds: dict[tuple[str, int], float], eval_dir: Path) -> dict:
    """Per controller of an evaluation: median of convergence time / bound, episodes below."""
    document = read_evaluation(eval_dir)
    summary = {}
    for controller, scenarios in document["results"].items():
        ratios, below = [], 0
        for name in scenarios:
            for episode in episodes_of(document, controller, name):
                key = (name, int(episode["seed"]))
                if key not in bounds:
                    raise EvaluationError(
                        f"{eval_dir}: episode {key} is not in the bound's suite; use the "
                        "evaluation's --suite and --episodes"
                    )
                time = episode.get("convergence_time_s")
                ratios.append(math.inf if time is None else time / bounds[key])
                below += int(time is not None and time < bounds[key])
        summary[controller] = {
            "median_ratio": float(np.median(ratios)),
            "episodes": len(ratios),
            "below_bound": below,
        }
    return summary


def main(argv: list[str] | None = None) -> int:
    parser = OneLineParser(prog="python -m evaluation.steering_bound", description=__doc__)
    parser.add_argument("--config", default="configs/snake_steer_ppo.yaml")
    parser.add_argument("--suite", help="scenario suite (default: the robot's default suite)")
    parser.add_argument("--episodes", type=positive(int), default=20)
    parser.add_argument("--compare", nargs="*", type=Path, default=[], metavar="EVAL_DIR")
    parser.add_argument("--json", type=Path, metavar="FILE", help="write every episode's bound")
    args = parser.parse_args(argv)
    try:
        config = load_config(args.config)
        env_kwargs = dict(config.env.kwargs)
        limits = measure_gait(config.env.id, env_kwargs)
        suite, _ = get_suite(config.env.id, args.suite)
        bounds = suite_bounds(env_kwargs, suite, args.episodes, limits, config.env.id)
        comparisons = {str(d): compare(bounds, d) for d in args.compare}
    except (ConfigError, EvaluationError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    values = np.array(list(bounds.values()))
    print(
        f"gait: straight {limits.speed_m_s:.4f} m/s, steepest turn "
        f"{math.degrees(limits.yaw_rate_rad_s):.1f} deg/s on a {limits.turn_radius_m:.3f} m radius"
    )
    print(
        f"bound over {len(values)} episodes of {suite}: median {np.median(values):.2f} s, "
        f"mean {values.mean():.2f} s"
    )
    for directory, summary in comparisons.items():
        for controller, row in summary.items():
            print(
                f"{directory} {controller}: convergence / bound median {row['median_ratio']:.3f}, "
                f"{row['below_bound']} of {row['episodes']} episodes below the bound"
            )
    if args.json:
        args.json.write_text(
            json.dumps(
                {
                    "limits": asdict(limits),
                    "episodes": [
                        {"scenario": name, "seed": seed, "bound_s": value}
                        for (name, seed), value in bounds.items()
                    ],
                    "compare": comparisons,
                },
                indent=1,
            )
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
