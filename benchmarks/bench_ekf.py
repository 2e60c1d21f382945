"""Cost of the batoid EKF's step Jacobian, and what sensing adds to the training env's step.

    python benchmarks/bench_ekf.py [--json] [--quick] [--repeats N]

Question answered: how much faster is the Jacobian carried through the RK4 stages
(``BatoidBody.step_fin_law_linearized``, what ``envs/batoid/ekf.py`` uses) than the central
differences of the same step it replaced (12 perturbed copies of every robot and the
unperturbed one, step 1e-6, one batched ``step_fin_law`` call), and how fast does the native
vector env step with sensors on against off? Timed, interleaved over ``--repeats`` windows
(the machine's noise hits every figure alike), best window reported:

* ``tangent_us``, ``central_differences_us``, ``step_us``: one 0.25 s control period (10 RK4
  steps of 25 ms) of B = 64 robots: with its Jacobian by the tangent, with its Jacobian by
  central differences, and the plain step (the simulator's own share); ``ratio_tangent_vs_cd``
  and ``max_jacobian_difference`` (the largest entry of |tangent - central differences|).
* ``sensing_robot_steps_per_s``, ``exact_state_robot_steps_per_s``: robot-steps per second
  of ``BatoidWaypointVecEnv(64)`` with ``sensors=True`` and ``actuator_errors=True`` (the
  sensing configs' env) and with neither (the exact-state env), random gait actions,
  auto-reset; ``ratio_sensing_vs_exact_state``: the sensing env's step time over the
  exact-state env's.

``--json`` prints one JSON object on stdout; progress lines go to stderr. Exits 0 always.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
if str(REPO_ROOT) not in sys.path:  # run from a checkout without installing it
    sys.path.insert(0, str(REPO_ROOT))

import numpy as np  # noqa: E402

from benchmarks.common import LoadMeter, log, machine_meta, print_footer  # noqa: E402
from envs.batoid.dynamics import STATE_SIZE, BatoidBody  # noqa: E402
from envs.batoid.env import BatoidWaypointVecEnv  # noqa: E402
from envs.batoid.thrust import FinThrustMap  # noqa: E402

ROBOTS = 64
DT, N_STEPS = 0.025, 10  # the env's RK4 step and one 0.25 s control period
FD_STEP = 1e-6  # the central differences' step the filter used


def _central_differences(body: BatoidBody, states, stall, inv_slip) -> np.ndarray:
    """The Jacobian of the step as the filter took it until 2026-12-25 (B, 6, 6)."""
    reps = 2 * STATE_SIZE + 1
    probes = np.repeat(states[:, None, :], reps, axis=1)
    for j in range(STATE_SIZE):
        probes[:, 1 + j, j] += FD_STEP
        probes[:, 1 + STATE_SIZE + j, j] -= FD_STEP
    probes = probes.reshape(-1, STATE_SIZE)
    body.step_fin_law(
        probes, np.repeat(stall, reps, axis=0), np.repeat(inv_slip, reps, axis=0), DT, N_STEPS
    )
    values = probes.reshape(len(states), reps, STATE_SIZE)
    jac = (values[:, 1 : 1 + STATE_SIZE] - values[:, 1 + STATE_SIZE :]) / (2 * FD_STEP)
    return np.swapaxes(jac, 1, 2)


def _jacobian_benches() -> tuple[dict[str, Callable[[], object]], float]:
    """The three timed calls on swimming robots (gaits 20-30 deg at 1.0-1.4 Hz, speeds and
    headings spread), and the largest difference between the two Jacobians."""
    rng = np.random.default_rng(0)
    body = BatoidBody()
    thrust = FinThrustMap(body=body.params)
    states = np.column_stack(
        [
            rng.uniform(-5, 5, ROBOTS),
            rng.uniform(0.0, 0.2, ROBOTS),
            rng.uniform(-5, 5, ROBOTS),
            rng.uniform(-0.05, 0.05, ROBOTS),
            rng.uniform(-np.pi, np.pi, ROBOTS),
            rng.uniform(-0.3, 0.3, ROBOTS),
        ]
    )
    amplitude = np.radians(rng.uniform(20.0, 30.0, (ROBOTS, 2)))
    stall, inv_slip = thrust.law_coefficients(amplitude, rng.uniform(1.0, 1.4, (ROBOTS, 1)))
    tangent = body.step_fin_law_linearized(states.copy(), stall, inv_slip, DT, N_STEPS)
    difference = float(np.abs(tangent - _central_differences(body, states, stall, inv_slip)).max())
    benches = {
        "tangent": lambda: body.step_fin_law_linearized(
            states.copy(), stall, inv_slip, DT, N_STEPS
        ),
        "central_differences": lambda: _central_differences(body, states, stall, inv_slip),
        "step": lambda: body.step_fin_law(states.copy(), stall, inv_slip, DT, N_STEPS),
    }
    return benches, difference


def _vec_env_bench(**kwargs) -> Callable[[], object]:
    venv = BatoidWaypointVecEnv(ROBOTS, **kwargs)
    venv.seed(0)
    venv.reset()
    shape = (200, ROBOTS, *venv.action_space.shape)
    actions = np.random.default_rng(1).uniform(-1.0, 1.0, shape)
    counter = iter(range(10**12))
    for a in actions[:5]:  # warm-up
        venv.step(a)
    return lambda: venv.step(actions[next(counter) % len(actions)])


def _timed(call: Callable[[], object], calls: int) -> float:
    """Seconds per call over ``calls`` calls."""
    start = time.perf_counter()
    for _ in range(calls):
        call()
    return (time.perf_counter() - start) / calls


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")
    parser.add_argument("--quick", action="store_true", help="2 short windows per figure")
    parser.add_argument("--repeats", type=int, default=5, help="timed windows per figure")
    args = parser.parse_args(argv)
    if args.quick:
        args.repeats = 2
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")
    scale = 0.2 if args.quick else 1.0

    started = time.perf_counter()
    load_before = os.getloadavg() if hasattr(os, "getloadavg") else None
    log("warm-up: numba kernels, env construction ...")
    benches, difference = _jacobian_benches()
    calls = {name: int(400 * scale) for name in benches}
    benches["sensing"] = _vec_env_bench(sensors=True, actuator_errors=True)
    benches["exact_state"] = _vec_env_bench()
    calls["sensing"] = calls["exact_state"] = int(300 * scale)
    seconds: dict[str, list[float]] = {name: [] for name in benches}
    samples = []
    for repeat in range(args.repeats):  # interleaved
        for name, call in benches.items():
            with LoadMeter() as meter:
                seconds[name].append(_timed(call, calls[name]))
            samples.append({"figure": name, "other_cpus": meter.other_cpus})
        log(f"repeat {repeat + 1}/{args.repeats} done")
    best = {name: min(values) for name, values in seconds.items()}
    median = {name: float(np.median(values)) for name, values in seconds.items()}
    results = {
        "tangent_us": round(1e6 * best["tangent"], 1),
        "central_differences_us": round(1e6 * best["central_differences"], 1),
        "step_us": round(1e6 * best["step"], 1),
        "ratio_tangent_vs_cd": round(best["tangent"] / best["central_differences"], 3),
        "max_jacobian_difference": difference,
        "sensing_robot_steps_per_s": round(ROBOTS / best["sensing"]),
        "exact_state_robot_steps_per_s": round(ROBOTS / best["exact_state"]),
        "ratio_sensing_vs_exact_state": round(best["sensing"] / best["exact_state"], 3),
    }
    meta = machine_meta(samples, load_before)
    meta["total_run_s"] = round(time.perf_counter() - started, 1)
    meta.update({"robots": ROBOTS, "rk4_dt": DT, "rk4_steps": N_STEPS, "repeats": args.repeats})
    if args.json:
        median_us = {name: round(1e6 * value, 1) for name, value in median.items()}
        print(json.dumps({"results": results, "median_us": median_us, "meta": meta}, indent=2))
        return 0
    us = {name: (1e6 * best[name], 1e6 * median[name]) for name in best}
    print(f"| figure (B = {ROBOTS}, one 0.25 s period) | best [us] | median [us] |")
    print("|---|---:|---:|")
    for name, label in (
        ("tangent", "step + Jacobian, tangent through RK4"),
        ("central_differences", "step + Jacobian, central differences (13 copies)"),
        ("step", "step alone"),
        ("sensing", "vec env step, sensors and actuator errors on"),
        ("exact_state", "vec env step, exact state"),
    ):
        print(f"| {label} | {us[name][0]:,.0f} | {us[name][1]:,.0f} |")
    print(
        f"tangent / central differences: {results['ratio_tangent_vs_cd']:.2f}; largest "
        f"Jacobian difference {difference:.1e}; step time, sensing env / exact-state env: "
        f"{results['ratio_sensing_vs_exact_state']:.2f}"
    )
    print_footer(meta, "the best column is the least affected")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
