"""The soft batoid (stingray) robot (Cloitre, MIT MSc thesis 2013): ``docs/batoid.md``."""

from __future__ import annotations

import math

import numpy as np

from baselines.lqr import LQRPolicy
from envs.batoid.courses import NAMED_COURSES
from envs.batoid.env import BatoidWaypointVecEnv
from envs.batoid.task import BatoidTaskConfig
from robots.base import Baseline, Line, Panel, Robot, RobotEnv, defaults_of, numbered

ENV_ID = "BatoidWaypoint-v0"
DEG = math.degrees(1.0)

# Evaluation: the env's fixed off-path start and its course-based time limit (60 s + 10 s per
# metre of course, so that the LQR can finish the square), whatever a run trained with.
_FIXED = {
    "waypoints": None,
    **defaults_of(BatoidTaskConfig, ("start_cross_track", "start_heading_deg")),
    "max_episode_seconds": None,
}


def scenario_kwargs(name: str) -> dict:
    """A named course from the env's fixed off-path start (1 m off, 45 deg)."""
    return {"course": name, "waypoints": None, "random_start": False, "max_episode_seconds": None}


def reference_path(env, positions: np.ndarray) -> np.ndarray:
    """The course (``task.courses``) the robot follows."""
    return env.unwrapped.task.courses.course(0).copy()


SUITES = {
    "courses": numbered([(c, {**_FIXED, **scenario_kwargs(c)}) for c in NAMED_COURSES]),
    # The named courses with the robot's sensors (docs/sensing.md): every controller observes
    # the EKF's estimate, the actuator errors (4 % / 8 %) are on; metrics on the true robot.
    # `--controller lqr --suite courses-sensing` is the thesis's loop, LQR on the estimate.
    "courses-sensing": numbered(
        [(f"{c}-sensing", {**_FIXED, **scenario_kwargs(c), "sensors": True}) for c in NAMED_COURSES]
    ),
    # Held-out random courses with random starts.
    "randomized": numbered(
        [
            (f"random-{k:02d}", {**_FIXED, "course": "random", "random_start": True})
            for k in range(10)
        ]
    ),
    # The same held-out random courses and starts with sensing on (as courses-sensing).
    "randomized-sensing": numbered(
        [
            (
                f"random-{k:02d}-sensing",
                {**_FIXED, "course": "random", "random_start": True, "sensors": True},
            )
            for k in range(10)
        ]
    ),
    # The line under sensing from both start headings, 1 m left of it: 45 deg away from the
    # line and 45 deg towards it (issue 12's straight-line criterion).
    "line-headings-sensing": numbered(
        [
            (
                f"line-sensing{heading:+d}",
                {
                    **_FIXED,
                    **scenario_kwargs("line"),
                    "start_heading_deg": heading,
                    "sensors": True,
                },
            )
            for heading in (45, -45)
        ]
    ),
}

ROBOT = Robot(
    name="batoid",
    envs=(RobotEnv(ENV_ID, BatoidTaskConfig, BatoidWaypointVecEnv),),
    baselines=(Baseline("lqr", LQRPolicy, "LQR waypoint controller (baselines/lqr.py)"),),
    training_scenarios=tuple(NAMED_COURSES),
    scenario_kwargs=scenario_kwargs,
    suites=SUITES,
    command_panel=Panel(
        "fin commands",
        "A [deg]",
        (
            Line("fin_amplitudes", 0, DEG, "-", "A left"),
            Line("fin_amplitudes", 1, DEG, "--", "A right"),
        ),
        twin_ylabel="f (mean of the fins, dotted) [Hz]",
        twin_lines=(Line("fin_frequencies", "mean", 1.0, ":"),),
        twin_ylim=(0.0, 2.5),
    ),
    reference_path=reference_path,
)
