"""Reference run of the snake model and its paper controller (until train.py lands).

    python demo.py [--out runs/demo]

1. Simulates the two reference gaits of spec §6 open-loop for 30 s (the gait explorer).
2. Runs LOS path following in the six trials of spec §9 and integral LOS vs LOS under a
   0.05 m/s cross current, prints spec §8 metrics and plots cross-track error against time.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import gymnasium as gym
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import envs  # noqa: E402,F401  (registers the env ids)
from baselines.los import LOSPolicy  # noqa: E402
from envs.snake.__main__ import explore  # noqa: E402
from envs.snake.gait import Gait  # noqa: E402
from envs.snake.params import PRESET_FOR_GAIT, SnakeParams  # noqa: E402
from envs.snake.scenarios import PAPER_SCENARIOS  # noqa: E402


def follow(policy_factory, **env_kwargs) -> tuple[np.ndarray, np.ndarray, dict]:
    """One LOS episode: times, cross-track errors and the episode metrics."""
    env = gym.make("SnakePathFollowing-v0", **env_kwargs)
    policy = policy_factory(env)
    obs, _ = env.reset(seed=0)
    policy.reset()
    times, errors = [0.0], [float(obs[0])]
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy.act(obs))
        times.append(info["time"])
        errors.append(info["cross_track_error"])
        done = terminated or truncated
    return np.array(times), np.array(errors), info["episode_metrics"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=Path("runs/demo"), help="folder for the plot")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    print("Reference gaits, open loop, 30 s from rest (spec §6):")
    for kind in ("lateral", "eel"):
        r = explore(Gait.reference(kind), 30.0, SnakeParams.from_preset(PRESET_FOR_GAIT[kind]))
        print(
            f"  {kind:8s} forward velocity {r['forward_velocity_m_s']:.3f} m/s, "
            f"mean power {r['mean_power_w']:.2f} W, energy {r['energy_j']:.0f} J"
        )

    fig, (ax_paper, ax_current) = plt.subplots(1, 2, figsize=(12, 4.5))
    print("\nLOS path following in the paper's trials (spec §9), 100 s each:")
    print(f"  {'scenario':24s} {'converged at':>12s} {'mean|p_y| last 30 s':>20s} {'speed':>8s}")
    for name in PAPER_SCENARIOS:
        t, p_y, m = follow(LOSPolicy, scenario=name, max_episode_seconds=100.0)
        conv = m["convergence_time_s"]
        steady = np.abs(p_y[t >= t[-1] - 30.0]).mean()
        print(
            f"  {name:24s} {'never' if conv is None else f'{conv:.1f} s':>12s} "
            f"{steady:18.4f} m {m['forward_speed_m_s']:6.3f} m/s"
        )
        ax_paper.plot(t, p_y, label=name)
    print("\nCross current 0.05 m/s, lateral gait, 150 s:")
    for label, integral in (("LOS", False), ("integral LOS", True)):
        t, p_y, _ = follow(
            lambda env, i=integral: LOSPolicy(env, integral=i),
            scenario="lateral-parallel-0.89",
            current=(0.0, 0.05),
            max_episode_seconds=150.0,
        )
        print(f"  {label:14s} steady mean |p_y| (t >= 100 s): {np.abs(p_y[t >= 100]).mean():.4f} m")
        ax_current.plot(t, p_y, label=label)
    for ax, title in ((ax_paper, "LOS, paper trials"), (ax_current, "cross current 0.05 m/s")):
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set(xlabel="time [s]", ylabel="cross-track error p_y [m]", title=title)
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = args.out / "los_cross_track.png"
    fig.savefig(path, dpi=110)
    print(
        f"\nplot: {path}  (LOS gains: Delta 0.9 m, k_theta 0.5, phi0_max "
        f"{math.degrees(LOSPolicy(gym.make('SnakePathFollowing-v0')).phi0_max):.0f} deg)"
    )


if __name__ == "__main__":
    main()
