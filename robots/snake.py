"""The underwater snake robot (Kelasidi et al., IEEE RAM 2016): ``docs/snake.md``."""

from __future__ import annotations

import math

import numpy as np

from baselines.gait_optimize import TaperedWaveLOS
from baselines.gait_sweep import SweepGaitLOS
from baselines.los import LOSPolicy
from envs.snake.env import SnakePathFollowingVecEnv
from envs.snake.scenarios import PAPER_SCENARIOS
from envs.snake.task import PHYSICS, SnakeTaskConfig, physics_overrides
from robots.base import Baseline, Line, Panel, Robot, RobotEnv, Scenario, numbered

ENV_ID = "SnakePathFollowing-v0"
GAIT_NAMES = {"lateral": "lateral undulation", "eel": "eel-like"}  # in messages
EPISODE_SECONDS = 120.0  # evaluation: long enough for the steady state (RAM's trials: 60-150 s)


def scenario_kwargs(name: str) -> dict:
    """Env arguments of RAM's trial ``name`` (docs/snake.md#path-following-trials)."""
    return {"scenario": name}


def _gait(kwargs: dict) -> str:
    """The gait env arguments run: ``gait``, else the scenario's, else lateral (the env's rule)."""
    return SnakeTaskConfig(gait=kwargs.get("gait"), scenario=kwargs.get("scenario")).gait_kind


def untrained_gait(overrides: dict, training_kwargs: dict) -> str | None:
    """Why a policy trained with ``training_kwargs`` was not trained for a scenario: another
    gait (``robots.base.UntrainedReason``); a policy drives the gait it was trained on."""
    trained, run = _gait(training_kwargs), _gait({**training_kwargs, **overrides})
    if run == trained:
        return None
    return f"{GAIT_NAMES[run]} scenarios: the policy was trained on {GAIT_NAMES[trained]}"


def reference_path(env, positions: np.ndarray) -> np.ndarray | None:
    """The straight path (``task.path``) over the along-track range of ``positions``."""
    path = env.unwrapped.task.path
    if len(positions) == 0:
        return None
    along = path.to_frame(positions)[:, 0]
    margin = 0.1 * (along.max() - along.min()) + 0.5
    ends = np.array([[along.min() - margin, 0.0], [along.max() + margin, 0.0]])
    return path.from_frame(ends)


# Every suite fixes what the start state depends on, so that a run's own training distribution
# (its scenario, random current, episode length) does not leak into evaluation.
_FIXED = {
    "max_episode_seconds": EPISODE_SECONDS,
    "random_current_max": 0.0,
    "random_current_min": 0.0,
}
_CURRENT_START = PAPER_SCENARIOS["lateral-parallel-0.89"]
_CURRENTS = {  # world-frame current [m/s]; the path is the x axis, its left is +y
    "cross-0.02-left": (0.0, 0.02),
    "cross-0.05-right": (0.0, -0.05),
    "cross-0.07-left": (0.0, 0.07),
    "cross-0.07-right": (0.0, -0.07),
    "oblique-0.06-following": (0.03, 0.05),
    "oblique-0.06-opposing": (-0.03, -0.05),
}

# Gait-modulation track (docs/tasks.md#gait-modulation): the three commanded path speeds at
# 20, 50 and 80 % of the speed range of the gait sweep's front (docs/gait_sweep.json).
GAIT_TRACK_SPEEDS = (0.045, 0.100, 0.155)  # [m/s]
_RANDOM_STARTS = {
    "scenario": None,
    "start_offset_range": (0.5, 3.0),
    "start_heading_max_deg": 100.0,
}

SUITES = {
    # RAM's six trials (docs/snake.md#path-following-trials), each with its gait (a policy
    # then runs with that gait).
    "paper": numbered(
        [
            (s.name, {**_FIXED, **scenario_kwargs(s.name), "gait": s.gait, "current": (0.0, 0.0)})
            for s in PAPER_SCENARIOS.values()
        ]
    ),
    # Held-out random starts: 0.5-3 m off the path, heading within +-100 deg.
    "randomized": numbered(
        [
            (
                f"random-{k:02d}",
                {**_FIXED, **_RANDOM_STARTS, "current": (0.0, 0.0)},
            )
            for k in range(10)
        ]
    ),
    # Gait modulation: held-out random starts (as "randomized") at each commanded speed.
    "gait-modulation": numbered(
        [
            (
                f"speed-{v:.3f}",
                {**_FIXED, **_RANDOM_STARTS, "current": (0.0, 0.0), "commanded_speed": v},
            )
            for v in GAIT_TRACK_SPEEDS
        ]
    ),
    # Our extension: cross and oblique currents from a paper start state.
    "current": numbered(
        [
            (
                name,
                {
                    **_FIXED,
                    "scenario": _CURRENT_START.name,
                    "gait": _CURRENT_START.gait,
                    "current": current,
                },
            )
            for name, current in _CURRENTS.items()
        ]
    ),
}

# The current track (issue 11): held-out random starts, as "randomized", in cross currents of
# 0.05-0.07 m/s from either side, four of them oblique (+-0.03 m/s along the path).
_CROSS_CURRENTS = [
    (along, side * cross)
    for along, cross in [(0.0, 0.05), (0.0, 0.06), (0.0, 0.07), (0.03, 0.05), (-0.03, 0.06)]
    for side in (1.0, -1.0)
]
SUITES["randomized-current"] = numbered(
    [
        (
            f"random-current-{k:02d}",
            {**SUITES["randomized"][k].overrides, "current": current},
        )
        for k, current in enumerate(_CROSS_CURRENTS)
    ]
)

# Sim-to-sim transfer: each paper trial on both physics, side by side, with the trial's seed
# (the MuJoCo body of docs/mujoco.md; a run's analytic-only arguments are reset there, and
# fluid randomization is off on both). SIM2SIM_SEPARATOR joins trial and physics in the names.
SIM2SIM_SEPARATOR = "@"
SUITES["sim2sim"] = tuple(
    Scenario(
        f"{scenario.name}{SIM2SIM_SEPARATOR}{physics}",
        {**scenario.overrides, "fluid_randomization": 0.0, "fluid_fit": None}
        | physics_overrides(physics),
        scenario.seed,
    )
    for scenario in SUITES["paper"]
    for physics in PHYSICS
)

ROBOT = Robot(
    name="snake",
    envs=(RobotEnv(ENV_ID, SnakeTaskConfig, SnakePathFollowingVecEnv),),
    baselines=(
        Baseline("los", LOSPolicy, "LOS guidance, RAM (18)-(19) (baselines/los.py)"),
        Baseline(
            "ilos",
            lambda env: LOSPolicy(env, integral=True),
            "integral LOS (baselines/los.py)",
            stateful=True,
        ),
        Baseline(
            "los-sweep",
            SweepGaitLOS,
            "LOS with the gait sweep's cheapest gait for the commanded speed "
            "(baselines/gait_sweep.py; gait-modulation envs only)",
        ),
        Baseline(
            "los-wave",
            TaperedWaveLOS,
            "LOS with the searched tapered wave for the commanded speed "
            "(baselines/gait_optimize.py; envs with modulate_wave only)",
        ),
    ),
    training_scenarios=tuple(PAPER_SCENARIOS),
    scenario_kwargs=scenario_kwargs,
    suites=SUITES,
    command_panel=Panel(
        "joint offset", "phi_0 [deg]", (Line("joint_offset", scale=math.degrees(1.0)),)
    ),
    reference_path=reference_path,
    untrained_reason=untrained_gait,
)
