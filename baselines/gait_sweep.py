"""The most efficient sinusoidal gait for a path speed: LOS steering over a grid of gaits.

The classical answer to the gait-modulation track of ``SnakePathFollowing-v0`` (hold a
commanded path speed v* with the least energy, docs/tasks.md#gait-modulation): for each gait
family (lateral undulation and eel-like motion, RAM (17), docs/snake.md#gaits) and each
amplitude alpha and frequency omega of a grid, with the phase lag delta at the family's
reference (40 deg for both) or over a grid of its own (``--delta-deg``), LOS (baselines/los.py,
paper gains) steers one robot along the path and we measure its steady-state along-path speed
and energy per metre.

Episodes (:func:`measure_gait`) start on the path, aligned with it, at rest, with no current,
and last ``seconds`` (60 s by default); the measures cover the steady window of
:mod:`envs.common.metrics` (the last 30 s): ``steady_state_along_path_speed_m_s``,
``steady_state_energy_per_m_j`` and ``steady_state_mean_abs_cross_track_m``, computed by the
same functions as the env's episode metrics. So each point is the cost of *cruising* with a
gait, without the convergence from a distant start.

The *front* (:func:`front`) is the lower envelope of the energy-per-metre vs speed plane:
the gaits that no other gait beats with at least the same speed and at most the same energy
per metre, over both families, among the gaits that hold the path (steady mean abs(p_y) at
most ``max_cross_track``, 0.03 m, the track's target). :func:`best_energy_per_metre` reads it
at a speed v, interpolating linearly between the front's gaits: the J/m of the best sinusoidal
gait at v, what a policy that holds v is compared with.

    python -m baselines.gait_sweep [--quick] [--gaits lateral,eel] [--alpha-deg 15:45:5]
        [--omega-deg-s 60:180:15] [--delta-deg 20:90:10] [--seconds 60] [--out DIR]

writes ``DIR/gait_sweep.json`` (the grid, the front, its speed range and three commanded speeds
spanning it) and ``DIR/gait_sweep.png`` (the plane). Both grid ranges default to the actuator
ranges of ``configs/snake_gait_ppo.yaml``, so the baseline has the policy's authority (which
does not include delta: the shipped front, ``docs/gait_sweep.json``, keeps delta at 40 deg; what
a delta grid adds is in docs/tasks.md#the-phase-lag).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from baselines.los import LOSPolicy
from envs.common.metrics import (
    steady_state_along_path_speed,
    steady_state_cross_track,
    steady_state_energy_per_metre,
)
from envs.snake.env import SnakePathFollowingEnv
from envs.snake.gait import REFERENCE_GAITS
from envs.snake.task import SnakeTaskConfig, gait_action_indices

GAITS = ("lateral", "eel")
ALPHA_DEG = (15.0, 45.0, 5.0)  # lo, hi, step: the config's alpha_range_deg
OMEGA_DEG_S = (60.0, 180.0, 15.0)  # the config's (and the env's default) omega_range_deg_s
QUICK = {"alpha_deg": (20.0, 40.0, 10.0), "omega_deg_s": (60.0, 180.0, 60.0), "seconds": 30.0}
SHIPPED_SWEEP = Path(__file__).resolve().parents[1] / "docs" / "gait_sweep.json"
SECONDS = 60.0  # [s] per episode: the steady window is its last 30 s
MAX_CROSS_TRACK = 0.03  # [m]: steady mean abs(p_y) of a gait that holds the path
# Commanded speeds of the track: at these fractions of the front's speed range.
SPAN_FRACTIONS = (0.2, 0.5, 0.8)


@dataclass(frozen=True)
class GaitPoint:
    """One gait of the grid and what it measured over the steady window."""

    gait: str
    alpha_deg: float
    omega_deg_s: float
    delta_deg: float
    speed_m_s: float  # steady-state along-path speed
    energy_per_m_j: float | None  # steady-state energy per metre (None: no progress)
    cross_track_m: float  # steady-state mean abs(p_y)
    diverged: bool

    @property
    def holds_path(self) -> bool:
        return not self.diverged and self.cross_track_m <= MAX_CROSS_TRACK


def measure_gait(
    gait: str,
    alpha_deg: float,
    omega_deg_s: float,
    seconds: float = SECONDS,
    env_kwargs: dict[str, Any] | None = None,
    delta_deg: float | None = None,
) -> GaitPoint:
    """One LOS episode with the gait (``gait``, alpha, omega, and delta: ``delta_deg`` or the
    family's reference) from on the path at rest; ``env_kwargs``: further env arguments (e.g.
    ``preset``)."""
    delta = REFERENCE_GAITS[gait]["delta_deg"] if delta_deg is None else delta_deg
    env = SnakePathFollowingEnv(
        **(env_kwargs or {}),
        gait=gait,
        alpha_deg=alpha_deg,
        omega_deg_s=omega_deg_s,
        delta_deg=delta,
        scenario=None,
        start_offset_range=(0.0, 0.0),
        start_heading_max_deg=0.0,
        current=(0.0, 0.0),
        random_current_max=0.0,
        max_episode_seconds=seconds,
    )
    policy = LOSPolicy(env)
    obs, _ = env.reset(seed=0)
    policy.reset()
    series: dict[str, list[float]] = {k: [] for k in ("time", "along", "energy", "cross")}
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy.act(obs))
        done = terminated or truncated
        for key, name in (
            ("time", "time"),
            ("along", "along_track"),
            ("energy", "energy"),
            ("cross", "cross_track_error"),
        ):
            series[key].append(info[name])
    env.close()
    diverged = bool(info["diverged"])
    keep = len(series["time"]) - int(diverged)  # the diverging sample is left out
    t, s, e, c = (np.asarray(series[k][:keep]) for k in ("time", "along", "energy", "cross"))
    return GaitPoint(
        gait,
        float(alpha_deg),
        float(omega_deg_s),
        float(delta),
        steady_state_along_path_speed(t, s),
        steady_state_energy_per_metre(t, s, e),
        steady_state_cross_track(t, c)[0],
        diverged,
    )


def grid(lo: float, hi: float, step: float) -> list[float]:
    """lo, lo + step, ..., hi (hi included when it is on the grid)."""
    count = int(math.floor((hi - lo) / step + 1e-9)) + 1
    return [round(lo + k * step, 9) for k in range(count)]


def sweep(
    gaits: tuple[str, ...] = GAITS,
    alphas_deg: list[float] | None = None,
    omegas_deg_s: list[float] | None = None,
    seconds: float = SECONDS,
    env_kwargs: dict[str, Any] | None = None,
    delta_deg: float | None = None,
) -> list[GaitPoint]:
    """:func:`measure_gait` over every family x alpha x omega, at phase lag ``delta_deg``
    (None: each family's reference)."""
    alphas_deg = alphas_deg or grid(*ALPHA_DEG)
    omegas_deg_s = omegas_deg_s or grid(*OMEGA_DEG_S)
    return [
        measure_gait(g, a, w, seconds, env_kwargs, delta_deg)
        for g in gaits
        for a in alphas_deg
        for w in omegas_deg_s
    ]


def front(points: list[GaitPoint]) -> list[GaitPoint]:
    """The non-dominated gaits that hold the path, by increasing speed: no other such gait is
    at least as fast with at most the same energy per metre (so J/m rises with speed)."""
    valid = [p for p in points if p.holds_path and p.energy_per_m_j is not None and p.speed_m_s > 0]
    out: list[GaitPoint] = []
    for p in sorted(valid, key=lambda p: (-p.speed_m_s, p.energy_per_m_j)):
        if not out or p.energy_per_m_j < out[-1].energy_per_m_j:
            out.append(p)  # cheaper than every faster gait
    return out[::-1]


def best_energy_per_metre(speed: float, front_points: list[dict] | list[GaitPoint]) -> float:
    """The J/m of the best sinusoidal gait at path speed ``speed`` [m/s]: the front (points of
    :func:`front`, or their dicts as in the JSON) interpolated linearly in speed. A speed
    outside the front's range raises ValueError (there is no measured gait to compare with)."""
    rows = [p if isinstance(p, dict) else asdict(p) for p in front_points]
    if not rows:
        raise ValueError("the gait front is empty")
    v = np.array([r["speed_m_s"] for r in rows])
    j = np.array([r["energy_per_m_j"] for r in rows])
    if not v[0] - 1e-12 <= speed <= v[-1] + 1e-12:
        raise ValueError(
            f"speed {speed:g} m/s is outside the gait front's range [{v[0]:.4f}, {v[-1]:.4f}] m/s"
        )
    return float(np.interp(speed, v, j))


def load_front(path: str | Path) -> list[dict]:
    """The front of a ``gait_sweep.json`` written by this module."""
    return json.loads(Path(path).read_text())["front"]


def commanded_speeds(front_points: list[GaitPoint]) -> list[float]:
    """Three commanded speeds spanning the front: at :data:`SPAN_FRACTIONS` of its speed
    range, rounded to 5 mm/s (inside the range)."""
    lo, hi = front_points[0].speed_m_s, front_points[-1].speed_m_s
    speeds = []
    for f in SPAN_FRACTIONS:
        v = round((lo + f * (hi - lo)) / 0.005) * 0.005
        speeds.append(round(min(max(v, lo), hi), 4))
    return speeds


def summary(points: list[GaitPoint], settings: dict[str, Any]) -> dict[str, Any]:
    """The JSON document: settings, every point, the front, its range, the three speeds."""
    best = front(points)
    doc: dict[str, Any] = {
        "settings": settings,
        "points": [asdict(p) for p in points],
        "front": [asdict(p) for p in best],
    }
    if best:
        doc["front_speed_range_m_s"] = [best[0].speed_m_s, best[-1].speed_m_s]
        doc["commanded_speeds_m_s"] = commanded_speeds(best)
    return doc


def plot(
    doc: dict[str, Any],
    path: str | Path,
    others: dict[str, list[tuple[float, float]]] | None = None,
    title: str = "Sinusoidal gaits with LOS steering (on the path, steady state)",
) -> None:
    """The energy-per-metre vs speed plane: every gait, the front, the commanded speeds, and
    ``others``: label -> (speed [m/s], J/m) points to compare (e.g. a policy's per speed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for gait, colour in zip(GAITS, ("tab:blue", "tab:orange"), strict=True):
        rows = [p for p in doc["points"] if p["gait"] == gait and p["energy_per_m_j"]]
        held = [p for p in rows if p["cross_track_m"] <= MAX_CROSS_TRACK and not p["diverged"]]
        off = [p for p in rows if p not in held]
        ax.scatter(
            [p["speed_m_s"] for p in held],
            [p["energy_per_m_j"] for p in held],
            s=14,
            color=colour,
            label=f"{gait} (alpha, omega grid)",
        )
        if off:
            ax.scatter(
                [p["speed_m_s"] for p in off],
                [p["energy_per_m_j"] for p in off],
                s=14,
                facecolors="none",
                edgecolors=colour,
                label=f"{gait}, steady |p_y| > {MAX_CROSS_TRACK} m",
            )
    best = doc["front"]
    ax.plot(
        [p["speed_m_s"] for p in best],
        [p["energy_per_m_j"] for p in best],
        "k-",
        lw=1.2,
        label="front (best J/m at a speed)",
    )
    for (label, xy), marker in zip((others or {}).items(), "*^sD", strict=False):
        ax.scatter(*zip(*xy, strict=True), s=70, marker=marker, color="tab:red", label=label)
    for k, v in enumerate(doc.get("commanded_speeds_m_s", [])):
        ax.axvline(v, color="grey", ls=":", lw=1, label="commanded speeds" if k == 0 else None)
    ax.set_yscale("log")
    ax.set_xlabel("steady along-path speed [m/s]")
    ax.set_ylabel("steady energy per metre [J/m]")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def gait_for_speed(
    speed: float, points: list[dict] | list[GaitPoint], gait: str, delta_deg: float | None = None
) -> tuple[float, float, float]:
    """The sweep's cheapest gait of family ``gait`` (at phase lag ``delta_deg``, by default the
    family's reference) at path speed ``speed`` [m/s]: ``(alpha_deg, omega_deg_s,
    energy_per_m_j)``. Along each line of the grid (fixed alpha, omega varying, and fixed omega,
    alpha varying; gaits that hold the path) alpha, omega and J/m are interpolated linearly
    between neighbouring gaits whose speeds bracket ``speed`` (rising along the line); the least
    J/m wins. ValueError if no line reaches ``speed``."""
    delta = REFERENCE_GAITS[gait]["delta_deg"] if delta_deg is None else delta_deg
    rows = [p if isinstance(p, dict) else asdict(p) for p in points]
    rows = [
        r
        for r in rows
        if r["gait"] == gait
        and math.isclose(r["delta_deg"], delta)
        and not r["diverged"]
        and r["cross_track_m"] <= MAX_CROSS_TRACK
        and r["energy_per_m_j"] is not None
    ]
    best: tuple[float, float, float] | None = None
    keys = ("alpha_deg", "omega_deg_s", "energy_per_m_j")
    for fixed, varying in (("alpha_deg", "omega_deg_s"), ("omega_deg_s", "alpha_deg")):
        for value in sorted({r[fixed] for r in rows}):
            line = sorted((r for r in rows if r[fixed] == value), key=lambda r: r[varying])
            for a, b in zip(line, line[1:], strict=False):
                v0, v1 = a["speed_m_s"], b["speed_m_s"]
                if not v0 <= speed <= v1 or v1 <= v0:
                    continue
                f = (speed - v0) / (v1 - v0)
                alpha, omega, jpm = (a[k] + f * (b[k] - a[k]) for k in keys)
                if best is None or jpm < best[2]:
                    best = (alpha, omega, jpm)
    if best is None:
        raise ValueError(f"no {gait} gait of the sweep (delta {delta:g} deg) reaches {speed:g} m/s")
    return best


class CommandedGaitLOS:
    """LOS steering (baselines/los.py, paper gains) with a gait chosen for the episode's
    commanded speed, read from the observation (``commanded_speed``) and held open loop.
    Subclasses choose the gait: :meth:`gait_actions` maps a speed to {action index: action}.

    The env must carry a commanded speed and modulate omega and alpha
    (``modulate_frequency``, ``modulate_amplitude``), as ``configs/snake_gait_ppo.yaml``."""

    def __init__(self, env=None, config=None) -> None:
        config = config if config is not None else env.unwrapped.config
        name = type(self).__name__
        if not (config.speed_commanded and config.modulate_frequency and config.modulate_amplitude):
            raise ValueError(
                f"{name} needs an env with a commanded speed, modulate_frequency and "
                "modulate_amplitude (e.g. configs/snake_gait_ppo.yaml)"
            )
        self.los = LOSPolicy(env, config=config)
        self.config = config
        self.layout = config.observation_layout()
        if "commanded_speed" not in self.layout:
            raise ValueError(f"{name} reads the observation field commanded_speed")
        self._gaits: dict[float, dict[int, float]] = {}

    def gait_actions(self, speed: float) -> dict[int, float]:
        """{action index: action in [-1, 1]} of the gait held at commanded speed ``speed``."""
        raise NotImplementedError

    def reset(self) -> None:
        self.los.reset()

    def act(self, observation: np.ndarray) -> np.ndarray:
        obs = np.atleast_2d(np.asarray(observation, dtype=float))
        action = np.atleast_2d(self.los.act(obs)).copy()
        speeds = self.layout.value(obs, "commanded_speed")[:, 0]
        for row, speed in zip(action, speeds, strict=True):
            key = float(speed)
            if key not in self._gaits:
                self._gaits[key] = self.gait_actions(key)
            for index, value in self._gaits[key].items():
                row[index] = value
        return action[0] if np.ndim(observation) == 1 else action


def normalized_action(value: float, bounds: tuple[float, float], name: str, speed: float) -> float:
    """``value`` (degrees or deg/s) as the action in [-1, 1] over the env's range ``bounds``
    (the config field ``name``); ValueError if the gait for ``speed`` lies outside it."""
    lo, hi = bounds
    if not lo - 1e-9 <= value <= hi + 1e-9:
        raise ValueError(f"the gait for {speed:g} m/s is outside {name} ({value:g})")
    return (value - 0.5 * (hi + lo)) / (0.5 * (hi - lo))


class SweepGaitLOS(CommandedGaitLOS):
    """The classical answer as a policy: LOS steering with the sweep's cheapest gait for the
    commanded speed (:func:`gait_for_speed`, the env's gait family), with the chosen gait
    inside the env's ``omega_range_deg_s`` and ``alpha_range_deg``."""

    def __init__(self, env=None, sweep: str | Path = SHIPPED_SWEEP, config=None) -> None:
        super().__init__(env, config)
        self.points = json.loads(Path(sweep).read_text())["points"]
        self.omega_index, self.alpha_index = gait_action_indices(self.config)

    def gait_actions(self, speed: float) -> dict[int, float]:
        c = self.config
        alpha, omega, _ = gait_for_speed(speed, self.points, c.gait_kind, c.delta_deg)
        return {
            self.omega_index: normalized_action(
                omega, c.omega_range_deg_s, "omega_range_deg_s", speed
            ),
            self.alpha_index: normalized_action(alpha, c.alpha_range_deg, "alpha_range_deg", speed),
        }

    def __repr__(self) -> str:
        return f"{self.los!r} + the gait sweep's gait for v*"


def _grid_arg(text: str) -> tuple[float, float, float]:
    try:
        lo, hi, step = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected lo:hi:step (got {text!r})") from None
    if not (math.isfinite(lo + hi + step) and 0 < lo <= hi and step > 0):
        raise argparse.ArgumentTypeError(f"expected 0 < lo <= hi and step > 0 (got {text!r})")
    return lo, hi, step


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m baselines.gait_sweep", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--gaits", default=",".join(GAITS), help="comma-separated families")
    parser.add_argument("--alpha-deg", type=_grid_arg, help="lo:hi:step [deg] (15:45:5)")
    parser.add_argument("--omega-deg-s", type=_grid_arg, help="lo:hi:step [deg/s] (60:180:15)")
    parser.add_argument(
        "--delta-deg", type=_grid_arg, help="lo:hi:step [deg] (each family's reference, 40)"
    )
    parser.add_argument("--seconds", type=float, help=f"episode length [s] ({SECONDS:g})")
    parser.add_argument("--quick", action="store_true", help="a 3 x 3 grid of 30 s episodes")
    parser.add_argument("--out", default="reports/gait_sweep", help="output folder")
    args = parser.parse_args(argv)
    gaits = tuple(g.strip() for g in args.gaits.split(",") if g.strip())
    unknown = [g for g in gaits if g not in GAITS]
    if not gaits or unknown:
        parser.error(f"--gaits must be among {list(GAITS)} (got {args.gaits!r})")
    defaults = QUICK if args.quick else {"alpha_deg": ALPHA_DEG, "omega_deg_s": OMEGA_DEG_S}
    alpha = args.alpha_deg or defaults["alpha_deg"]
    omega = args.omega_deg_s or defaults["omega_deg_s"]
    seconds = args.seconds if args.seconds is not None else defaults.get("seconds", SECONDS)
    if not (math.isfinite(seconds) and 1.0 <= seconds <= 3600.0):
        parser.error(f"--seconds must be in [1, 3600] (got {seconds:g})")
    alphas, omegas = grid(*alpha), grid(*omega)
    points: list[GaitPoint] = []
    for g in gaits:  # one family and delta at a time, with a progress line after each
        for d in grid(*args.delta_deg) if args.delta_deg else [None]:
            points += sweep((g,), alphas, omegas, seconds, delta_deg=d)
            print(f"  {len(points)} gaits measured ({g}, delta {points[-1].delta_deg:g} deg)")
    settings = {
        "gaits": list(gaits),
        "alpha_deg": list(alpha),
        "omega_deg_s": list(omega),
        "delta_deg": (
            list(args.delta_deg)
            if args.delta_deg
            else {g: REFERENCE_GAITS[g]["delta_deg"] for g in gaits}
        ),
        "seconds": seconds,
        "start": "on the path, aligned, at rest, no current",
        "steering": repr(LOSPolicy(config=SnakeTaskConfig())),
        "max_cross_track_m": MAX_CROSS_TRACK,
    }
    doc = summary(points, settings)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "gait_sweep.json").write_text(json.dumps(doc, indent=1) + "\n")
    plot(doc, out / "gait_sweep.png")
    print(f"{len(points)} gaits; front ({len(doc['front'])} gaits):")
    for p in doc["front"]:
        print(
            f"  {p['gait']:7s} alpha {p['alpha_deg']:4.0f} deg  omega {p['omega_deg_s']:4.0f} "
            f"deg/s  delta {p['delta_deg']:3.0f} deg  {p['speed_m_s']:.4f} m/s  "
            f"{p['energy_per_m_j']:6.1f} J/m"
        )
    if "commanded_speeds_m_s" in doc:
        lo, hi = doc["front_speed_range_m_s"]
        print(f"front speeds {lo:.4f}-{hi:.4f} m/s; commanded speeds {doc['commanded_speeds_m_s']}")
    print(f"wrote {out / 'gait_sweep.json'} and {out / 'gait_sweep.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
