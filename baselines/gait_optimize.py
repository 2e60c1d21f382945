"""The cheapest travelling wave for a path speed: gaits beyond RAM (17)'s two families.

The gait sweep (:mod:`baselines.gait_sweep`) prices the sinusoidal gaits of RAM (17): one
amplitude alpha shaped by the family's envelope, one phase lag delta between neighbouring
joints. Here each joint has its own amplitude A_i and each pair of neighbours its own lag:

    phi*_i(t) = A_i sin(omega t + psi_i) + phi_0,   psi_1 = 0,  psi_(i+1) = psi_i + delta_i

(the joint controller RAM (20) tracks any such pattern, docs/snake.md#joint-control). For a
path speed v*, differential evolution (``scipy.optimize.differential_evolution``) searches
A_i, delta_i and omega within the bounds below for the wave that swims at v* (within
``speed_tolerance``) with the least steady energy per metre, holding the path (steady mean
abs(p_y) at most 0.03 m), with LOS steering at the paper gains as in the sweep. The episodes
are the sweep's (on the path, aligned, at rest, no current, 60 s, the steady window's last
30 s), run as one batch of robots per generation (:func:`measure_waves`).

What it answers (docs/tasks.md#free-travelling-waves): how much any gait that a policy could
hold open loop - a travelling wave of any envelope and lag profile - saves over the sweep's
front, the gait track's energy reference. Bounds: A_i in [0, 45] deg (the largest amplitude
the gait policy can command, ``alpha_range_deg`` of ``configs/snake_gait_ppo.yaml``),
delta_i in [0, 150] deg, omega in the policy's 60-180 deg/s.

``--family tapered`` searches instead the waves the wave track's policy can hold (the
``modulate_wave`` actions of the env, :func:`envs.snake.gait.tapered_wave`): alpha, a linear
amplitude taper, delta, a linear lag taper and omega within the env's default ranges
(docs/tasks.md#learned-wave-shapes); ``--family sinusoidal`` the same without tapers, RAM (17)'s
lateral gait with alpha, delta and omega continuous (the best sinusoidal gait off the sweeps'
grids).

    python -m baselines.gait_optimize [--speeds 0.045,0.1,0.155] [--generations 150]
        [--population 10] [--seed 0] [--family free|tapered|sinusoidal] [--out DIR]

writes ``DIR/gait_optimize.json`` (``gait_optimize_FAMILY.json`` for the other families; per
speed: the best wave and its decision vector, its speed, J/m and steady abs(p_y), and the J/m
of the sweeps' fronts at that speed) and ``DIR/gait_optimize.png`` (the waves on the
every-delta sweep's plane), and prints a progress line per generation.

:class:`TaperedWaveLOS` holds the searched tapered waves as a controller: the wave for each
commanded speed, interpolated between the searched speeds, with LOS steering (``los-wave``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from functools import partial
from pathlib import Path

import numpy as np
from scipy.optimize import differential_evolution

from baselines.gait_sweep import (
    MAX_CROSS_TRACK,
    SECONDS,
    CommandedGaitLOS,
    best_energy_per_metre,
    load_front,
    normalized_action,
    plot,
)
from baselines.los import los_joint_offset
from envs.common.metrics import (
    steady_state_along_path_speed,
    steady_state_cross_track,
    steady_state_energy_per_metre,
)
from envs.snake.gait import joint_phases, tapered_wave
from envs.snake.params import SnakeParams
from envs.snake.simulator import SnakeSimulator
from envs.snake.task import SnakeTaskConfig, gait_action_indices, wave_action_index

DOCS = Path(__file__).resolve().parents[1] / "docs"
SHIPPED_WAVES = DOCS / "gait_optimize.json"
SHIPPED_TAPERED_WAVES = DOCS / "gait_optimize_tapered.json"
SHIPPED_SINUSOIDAL_GAITS = DOCS / "gait_optimize_sinusoidal.json"
# The tapered waves at five speeds spanning the wave track's commanded speeds (0.04-0.16 m/s):
# the knots of TaperedWaveLOS's schedule (docs/controllers.md#los-with-the-searched-wave).
SHIPPED_WAVE_SCHEDULE = DOCS / "gait_optimize_tapered_schedule.json"
FRONTS = {"delta 40 deg": DOCS / "gait_sweep.json", "every delta": DOCS / "gait_sweep_delta.json"}
FAMILIES = ("free", "tapered", "sinusoidal")
SPEEDS = (0.045, 0.100, 0.155)  # [m/s]: the gait track's commanded speeds
AMPLITUDE_DEG = (0.0, 45.0)
LAG_DEG = (0.0, 150.0)
OMEGA_DEG_S = (60.0, 180.0)
SPEED_TOLERANCE = 0.01  # a wave counts as swimming at v* within 1 %
SPEED_MISS_PRICE = 20.0  # a wave's J/m is raised by this x its speed miss beyond the tolerance
INFEASIBLE = 1e6  # the cost of a wave that diverges or leaves the path [J/m]


@dataclass(frozen=True)
class WaveResult:
    """The best travelling wave found for one commanded speed, and what it measured."""

    commanded_speed_m_s: float
    amplitudes_deg: list[float]  # A_1 ... A_(n-1), joint 1 next to the tail link
    lags_deg: list[float]  # delta_1 ... delta_(n-2)
    omega_deg_s: float
    speed_m_s: float
    energy_per_m_j: float
    cross_track_m: float
    front_energy_per_m_j: dict[str, float]  # the sweeps' fronts at the commanded speed
    evaluations: int
    # The family's decision vector, in the order of its bounds (degrees, omega in deg/s): for
    # ``tapered`` alpha, amplitude taper, delta, lag taper, omega (the wave track's actions).
    parameters: list[float]


def measure_waves(
    amplitudes: np.ndarray,
    lags: np.ndarray,
    omegas: np.ndarray,
    seconds: float = SECONDS,
    params: SnakeParams | None = None,
) -> dict[str, np.ndarray]:
    """Steady speed, J/m, mean abs(p_y) and divergence of B waves swum at once.

    ``amplitudes`` (B, n-1) [rad], ``lags`` (B, n-2) [rad], ``omegas`` (B,) [rad/s]. Each
    robot starts at rest on the x axis, heading along it, and LOS (paper gains, saturated at
    the env's phi_0,max) steers it along the axis every control period, as
    :func:`baselines.gait_sweep.measure_gait` does through the env.
    """
    config = SnakeTaskConfig()
    params = params or config.snake_params()
    b = len(omegas)
    sim = SnakeSimulator(params, batch_size=b)
    sim.reset()
    sim.set_amplitude(amplitudes)
    sim.set_phase_lag(joint_phases(lags))
    sim.set_omega(omegas)
    phi0_max = math.radians(config.phi0_max_deg)
    steps = int(round(seconds / config.control_period))
    times = config.control_period * np.arange(1, steps + 1)
    along, cross, energy = (np.empty((steps, b)) for _ in range(3))
    finite = np.ones(b, dtype=bool)
    for k in range(steps):
        phi0 = los_joint_offset(sim.position[:, 1], sim.heading, phi0_max)
        sim.set_joint_offset(phi0[:, None])
        sim.advance(config.control_period)
        finite &= sim.is_finite()
        sim.clear_non_finite(~finite)
        along[k], cross[k], energy[k] = sim.position[:, 0], sim.position[:, 1], sim.energy
    speed, jpm, off = np.empty(b), np.full(b, np.inf), np.empty(b)
    for i in range(b):
        speed[i] = steady_state_along_path_speed(times, along[:, i])
        off[i] = steady_state_cross_track(times, cross[:, i])[0]
        value = steady_state_energy_per_metre(times, along[:, i], energy[:, i])
        jpm[i] = np.inf if value is None else value
    return {"speed": speed, "energy_per_m": jpm, "cross_track": off, "diverged": ~finite}


@dataclass(frozen=True)
class WaveFamily:
    """A family of travelling waves, spanned by a decision vector in degrees (and deg/s)."""

    name: str
    bounds: list[tuple[float, float]]
    # Decision vectors (S, B) in degrees -> amplitudes, lags [rad] and omegas [rad/s].
    waves: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]
    # The decision vector of a sinusoidal gait (alpha, delta, omega in degrees).
    sinusoidal: Callable[[float, float, float], list[float]]


def _free_family(n_joints: int) -> WaveFamily:
    """A_1 ... A_(n-1), delta_1 ... delta_(n-2), omega: any envelope and lag profile."""

    def waves(x):
        x = np.radians(np.atleast_2d(x.T))
        return x[:, :n_joints], x[:, n_joints : 2 * n_joints - 1], x[:, -1]

    return WaveFamily(
        "free",
        [AMPLITUDE_DEG] * n_joints + [LAG_DEG] * (n_joints - 1) + [OMEGA_DEG_S],
        waves,
        lambda alpha, delta, omega: [alpha] * n_joints + [delta] * (n_joints - 1) + [omega],
    )


def _tapered_family(n_joints: int, config: SnakeTaskConfig) -> WaveFamily:
    """alpha, amplitude taper, delta, lag taper, omega within the ranges of ``config``'s
    wave actions (``modulate_wave``, :func:`envs.snake.gait.tapered_wave`): the waves a
    policy of the wave track can hold."""
    a_max, l_max = config.amplitude_taper_max_deg, config.lag_taper_max_deg

    def waves(x):
        alpha, a_taper, delta, l_taper, omega = np.radians(np.atleast_2d(x))
        amplitudes, lags = tapered_wave(
            np.repeat(alpha[:, None], n_joints, axis=1),
            delta,
            a_taper,
            l_taper,
            math.radians(config.alpha_range_deg[1]),
        )
        return amplitudes, lags, omega

    return WaveFamily(
        "tapered",
        [
            tuple(config.alpha_range_deg),
            (-a_max, a_max),
            tuple(config.delta_range_deg),
            (-l_max, l_max),
            tuple(config.omega_range_deg_s),
        ],
        waves,
        lambda alpha, delta, omega: [alpha, 0.0, delta, 0.0, omega],
    )


def _sinusoidal_family(tapered: WaveFamily) -> WaveFamily:
    """alpha, delta, omega of RAM (17)'s lateral gait, continuous within the tapered
    family's ranges (the tapered family without tapers): the best sinusoidal gait off the
    sweeps' grids."""

    def waves(x):
        alpha, delta, omega = np.atleast_2d(x)
        zeros = np.zeros_like(alpha)
        return tapered.waves(np.stack([alpha, zeros, delta, zeros, omega]))

    bounds = [tapered.bounds[i] for i in (0, 2, 4)]
    return WaveFamily(
        "sinusoidal", bounds, waves, lambda alpha, delta, omega: [alpha, delta, omega]
    )


def wave_family(name: str) -> WaveFamily:
    """The family ``name`` (one of FAMILIES) for the env's robot and default ranges."""
    config = SnakeTaskConfig()
    n_joints = config.snake_params().n - 1
    if name == "free":
        return _free_family(n_joints)
    if name == "tapered":
        return _tapered_family(n_joints, config)
    if name == "sinusoidal":
        return _sinusoidal_family(_tapered_family(n_joints, config))
    raise ValueError(f"family must be one of {FAMILIES} (got {name!r})")


def sinusoidal_start(speed: float, family: WaveFamily) -> np.ndarray | None:
    """The decision vector of the every-delta sweep's lateral front gait nearest in speed to
    ``speed`` (a uniform wave: A_i = alpha, delta_i = delta), so that the search starts from
    the best sinusoidal gait; None without the sweep's file."""
    try:
        rows = [r for r in load_front(FRONTS["every delta"]) if r["gait"] == "lateral"]
    except OSError:
        return None
    if not rows:
        return None
    r = min(rows, key=lambda r: abs(r["speed_m_s"] - speed))
    return np.array(family.sinusoidal(r["alpha_deg"], r["delta_deg"], r["omega_deg_s"]))


def cost(measured: dict[str, np.ndarray], speed: float, tolerance: float) -> np.ndarray:
    """J/m, raised in proportion to a speed miss beyond ``tolerance``; INFEASIBLE for a wave
    that diverges, leaves the path or makes no progress."""
    miss = np.maximum(np.abs(measured["speed"] / speed - 1.0) - tolerance, 0.0)
    value = measured["energy_per_m"] * (1.0 + SPEED_MISS_PRICE * miss)
    bad = measured["diverged"] | (measured["cross_track"] > MAX_CROSS_TRACK)
    return np.where(bad | ~np.isfinite(value), INFEASIBLE, value)


def optimize(
    speed: float,
    family: str = "free",
    generations: int = 150,
    population: int = 10,
    seed: int = 0,
    tolerance: float = SPEED_TOLERANCE,
    seconds: float = SECONDS,
    progress=None,
) -> WaveResult:
    """Differential evolution over the parameters of ``family`` (one of FAMILIES: free
    A_i, delta_i, omega by default) for commanded speed ``speed``, from the best sinusoidal
    gait (:func:`sinusoidal_start`); ``progress`` takes a line per
    generation (default: printed at once)."""
    progress = progress or partial(print, flush=True)
    waves = wave_family(family)
    evaluations = 0
    started = time.perf_counter()
    start = sinusoidal_start(speed, waves)

    def objective(x: np.ndarray) -> np.ndarray:
        nonlocal evaluations
        evaluations += x.shape[1]  # vectorized: x is (parameters, waves)
        return cost(measure_waves(*waves.waves(x), seconds), speed, tolerance)

    def report(intermediate_result) -> None:
        progress(
            f"  v* {speed:.3f} m/s: {evaluations} waves, best {intermediate_result.fun:.2f} J/m "
            f"({time.perf_counter() - started:.0f} s)"
        )

    result = differential_evolution(
        objective,
        waves.bounds,
        maxiter=generations,
        popsize=population,
        rng=seed,
        polish=False,
        vectorized=True,
        updating="deferred",
        callback=report,
        tol=0.0,
        x0=start,
    )
    amplitudes, lags, omegas = waves.waves(result.x[:, None])
    best = measure_waves(amplitudes, lags, omegas, seconds)
    fronts = {}
    for name, path in FRONTS.items():
        try:
            fronts[name] = best_energy_per_metre(speed, load_front(path))
        except (OSError, ValueError):
            continue
    return WaveResult(
        speed,
        [round(float(v), 3) for v in np.degrees(amplitudes[0])],
        [round(float(v), 3) for v in np.degrees(lags[0])],
        round(float(np.degrees(omegas[0])), 3),
        float(best["speed"][0]),
        float(best["energy_per_m"][0]),
        float(best["cross_track"][0]),
        fronts,
        evaluations,
        [round(float(v), 3) for v in result.x],
    )


class TaperedWaveLOS(CommandedGaitLOS):
    """LOS steering with the searched tapered wave for the commanded speed, held open loop.

    The wave's five parameters (alpha, amplitude taper, delta, lag taper, omega) are
    interpolated linearly in v* between the speeds of a ``--family tapered`` search
    (``schedule``, default the shipped five knots over 0.04-0.16 m/s) and held at the end
    knots beyond them. The env must also shape the wave (``modulate_wave``, as
    ``configs/snake_wave_ppo.yaml``) with the wave inside its ranges."""

    def __init__(self, env=None, schedule: str | Path = SHIPPED_WAVE_SCHEDULE, config=None):
        super().__init__(env, config)
        if not self.config.modulate_wave:
            raise ValueError("TaperedWaveLOS needs an env with modulate_wave (the wave's shape)")
        document = json.loads(Path(schedule).read_text())
        if document["settings"]["family"] != "tapered":
            raise ValueError(f"{schedule} is not a search of the tapered family")
        rows = sorted(document["results"], key=lambda r: r["commanded_speed_m_s"])
        if not rows or any("parameters" not in r for r in rows):
            raise ValueError(f"{schedule} holds no decision vectors (parameters) to schedule")
        self.speeds = np.array([r["commanded_speed_m_s"] for r in rows])
        self.parameters = np.array([r["parameters"] for r in rows])  # (knots, 5) [deg, deg/s]
        omega, alpha = gait_action_indices(self.config)
        wave = wave_action_index(self.config)
        self.indices = (alpha, wave + 1, wave, wave + 2, omega)  # in the family's order

    def gait_actions(self, speed: float) -> dict[int, float]:
        c = self.config
        alpha, a_taper, delta, l_taper, omega = (
            float(np.interp(speed, self.speeds, column)) for column in self.parameters.T
        )
        a_max, l_max = c.amplitude_taper_max_deg, c.lag_taper_max_deg
        actions = (
            normalized_action(alpha, c.alpha_range_deg, "alpha_range_deg", speed),
            normalized_action(a_taper, (-a_max, a_max), "amplitude_taper_max_deg", speed),
            normalized_action(delta, c.delta_range_deg, "delta_range_deg", speed),
            normalized_action(l_taper, (-l_max, l_max), "lag_taper_max_deg", speed),
            normalized_action(omega, c.omega_range_deg_s, "omega_range_deg_s", speed),
        )
        return dict(zip(self.indices, actions, strict=True))

    def __repr__(self) -> str:
        return f"{self.los!r} + the searched tapered wave for v*"


def plot_waves(results: list[dict], path: str | Path, family: str = "free") -> None:
    """The every-delta sweep's plane (its gaits and front) with the waves of ``results``
    (dicts of :class:`WaveResult`, of ``family``) and their commanded speeds on it."""
    sweep = json.loads(FRONTS["every delta"].read_text())
    sweep["commanded_speeds_m_s"] = [r["commanded_speed_m_s"] for r in results]
    waves = [(r["speed_m_s"], r["energy_per_m_j"]) for r in results]
    title = f"Sinusoidal gaits over every delta and {family} travelling waves, LOS steering"
    plot(sweep, path, {f"{family} waves (baselines/gait_optimize.py)": waves}, title)


def _speeds_arg(text: str) -> list[float]:
    try:
        speeds = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        message = f"expected speeds such as 0.05,0.1 (got {text!r})"
        raise argparse.ArgumentTypeError(message) from None
    if not speeds or not all(0.0 < v < 1.0 for v in speeds):
        raise argparse.ArgumentTypeError(f"speeds must be in (0, 1) m/s (got {text!r})")
    return speeds


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m baselines.gait_optimize", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument(
        "--speeds", type=_speeds_arg, default=list(SPEEDS), help="commanded speeds [m/s]"
    )
    parser.add_argument("--generations", type=int, default=150, help="DE generations (150)")
    parser.add_argument(
        "--population", type=int, default=10, help="DE population per parameter (10)"
    )
    parser.add_argument("--seed", type=int, default=0, help="DE seed (0)")
    parser.add_argument(
        "--family",
        choices=FAMILIES,
        default="free",
        help="free: per-joint amplitudes and lags; tapered: the wave track's actions; "
        "sinusoidal: RAM (17)'s lateral gait off the sweeps' grids (free)",
    )
    parser.add_argument("--seconds", type=float, default=SECONDS, help=f"episode [s] ({SECONDS:g})")
    parser.add_argument("--out", default="reports/gait_optimize", help="output folder")
    args = parser.parse_args(argv)
    if args.generations < 1 or args.population < 2:
        parser.error("--generations must be >= 1 and --population >= 2")
    if not (math.isfinite(args.seconds) and 2.0 <= args.seconds <= 3600.0):
        parser.error(f"--seconds must be in [2, 3600] (got {args.seconds:g})")
    results = []
    for v in args.speeds:
        r = optimize(
            v, args.family, args.generations, args.population, args.seed, seconds=args.seconds
        )
        results.append(r)
        ratios = ", ".join(
            f"{r.energy_per_m_j / j:.2f}x the front ({name})"
            for name, j in r.front_energy_per_m_j.items()
        )
        print(
            f"v* {v:.3f} m/s: {r.speed_m_s:.4f} m/s at {r.energy_per_m_j:.2f} J/m "
            f"(|p_y| {r.cross_track_m:.4f} m): {ratios}"
        )
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    doc = {
        "settings": {
            "family": args.family,
            "bounds": wave_family(args.family).bounds,
            "speed_tolerance": SPEED_TOLERANCE,
            "max_cross_track_m": MAX_CROSS_TRACK,
            "seconds": args.seconds,
            "generations": args.generations,
            "population": args.population,
            "seed": args.seed,
        },
        "results": [asdict(r) for r in results],
    }
    stem = "gait_optimize" if args.family == "free" else f"gait_optimize_{args.family}"
    (out / f"{stem}.json").write_text(json.dumps(doc, indent=1) + "\n")
    plot_waves(doc["results"], out / f"{stem}.png", args.family)
    print(f"wrote {out / stem}.json and {out / stem}.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
