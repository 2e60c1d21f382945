"""Cost of one SAC update against its network size, on the batoid sensing env's spaces.

    python benchmarks/bench_sac_update.py [--json] [--quick] [--repeats N] [--updates N]

Question answered: how much of the 10-min training budget do SAC's updates take, and what
does a smaller network buy? ``configs/batoid_sensing_residual_sac.yaml`` does one update of a
256-sample batch per 8 env samples, i.e. 25,000 updates in its 200k steps
(docs/sensing.md#sac-on-lqr). Each configuration is the config's SAC
(``agents.training.build_model`` with ``algo.net_arch`` overridden, on the config's env for the
observation and action spaces) with a replay buffer of random transitions; the timed call is
``model.train(gradient_steps=--updates)`` on the config's batch: critic and actor losses, the
entropy coefficient, the target networks' Polyak update.

Figure: ``ms_per_update`` for each ``net_arch`` (best of ``--repeats`` interleaved windows,
torch on one thread: the cost per core; the config trains on two), and ``ratio_vs_256`` against
[256, 256] in the same run; ``updates_s_per_200k`` = the run's updates (``meta.updates_per_run``)
x ms_per_update, the config's update time on one thread in seconds.

``--json`` prints one JSON object on stdout; progress lines go to stderr. Exits 0 always.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
if str(REPO_ROOT) not in sys.path:  # run from a checkout without installing it
    sys.path.insert(0, str(REPO_ROOT))

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402
from stable_baselines3 import SAC  # noqa: E402
from stable_baselines3.common.logger import configure  # noqa: E402

import envs  # noqa: E402, F401  (registers our env ids)
from agents.config import Config, load_config  # noqa: E402
from agents.training import build_model  # noqa: E402
from benchmarks.common import LoadMeter, log, machine_meta, print_footer  # noqa: E402

CONFIG = REPO_ROOT / "configs" / "batoid_sensing_residual_sac.yaml"
NET_ARCHS = ([256, 256], [128, 128], [64, 64])


def _updates_per_run(config: Config) -> int:
    """SAC's updates in the config's run: ``gradient_steps`` per ``train_freq`` vector steps."""
    sac = config.algo.sac
    steps = config.train.total_timesteps // config.env.n_envs
    return steps // sac.train_freq * sac.gradient_steps


def _model(config: Config, spaces: gym.Env, fill: int) -> SAC:
    """The config's SAC on ``spaces`` (only its spaces are used), ``fill`` random transitions
    stored."""
    model = build_model(config, spaces)
    rng = np.random.default_rng(0)
    obs_dim = spaces.observation_space.shape[0]
    act_dim = spaces.action_space.shape[0]
    for _ in range(fill):
        model.replay_buffer.add(
            rng.standard_normal((1, obs_dim)).astype(np.float32),
            rng.standard_normal((1, obs_dim)).astype(np.float32),
            rng.uniform(-1, 1, (1, act_dim)).astype(np.float32),
            rng.standard_normal(1).astype(np.float32),
            np.zeros(1, dtype=np.float32),
            [{}],
        )
    model.set_logger(configure(None, []))  # model.train records its losses here
    model.train(gradient_steps=5, batch_size=model.batch_size)  # warm-up
    return model


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")
    parser.add_argument("--quick", action="store_true", help="2 repeats of 50 updates")
    parser.add_argument("--repeats", type=int, default=5, help="timed windows per network")
    parser.add_argument("--updates", type=int, default=200, help="updates per timed window")
    args = parser.parse_args(argv)
    if args.quick:
        args.repeats, args.updates = 2, 50
    if args.repeats < 1 or args.updates < 1:
        parser.error("--repeats and --updates must be >= 1")

    started = time.perf_counter()
    load_before = os.getloadavg() if hasattr(os, "getloadavg") else None
    torch.set_num_threads(1)
    configs = {
        str(arch): load_config(CONFIG, [f"algo.net_arch=[{','.join(map(str, arch))}]"])
        for arch in NET_ARCHS
    }
    reference_config = configs[str(NET_ARCHS[0])]
    spaces = gym.make(reference_config.env.id, **reference_config.env.kwargs)
    models = {}
    for key, config in configs.items():
        log(f"building SAC {key}")
        models[key] = _model(config, spaces, fill=2_000)
    windows: dict[str, list[float]] = {key: [] for key in models}
    samples = []
    for repeat in range(args.repeats):  # interleaved: machine noise hits every network alike
        for key, model in models.items():
            with LoadMeter() as meter:
                start = time.perf_counter()
                model.train(gradient_steps=args.updates, batch_size=model.batch_size)
                seconds = time.perf_counter() - start
            windows[key].append(1e3 * seconds / args.updates)
            samples.append({"net_arch": key, "other_cpus": meter.other_cpus})
            log(f"repeat {repeat + 1}/{args.repeats} {key}: {windows[key][-1]:.2f} ms/update")

    reference = min(windows[str(NET_ARCHS[0])])
    updates_per_run = _updates_per_run(reference_config)
    results = {
        key: {
            "ms_per_update": round(min(values), 3),
            "median_ms_per_update": round(float(np.median(values)), 3),
            "ratio_vs_256": round(min(values) / reference, 3),
            "updates_s_per_200k": round(updates_per_run * min(values) / 1e3, 1),
        }
        for key, values in windows.items()
    }
    meta = machine_meta(samples, load_before)
    meta["total_run_s"] = round(time.perf_counter() - started, 1)
    meta.update(
        {
            "torch_threads": 1,
            "updates_per_run": updates_per_run,
            "updates_per_window": args.updates,
            "repeats": args.repeats,
            "obs_dim": int(spaces.observation_space.shape[0]),
            "action_dim": int(spaces.action_space.shape[0]),
        }
    )
    if args.json:
        settings = reference_config.algo.hyperparameters
        print(json.dumps({"results": results, "settings": settings, "meta": meta}, indent=2))
        return 0
    print("| net_arch | ms per update (best) | median | × [256, 256] | updates of a 200k run [s] |")
    print("|---|---:|---:|---:|---:|")
    for key, row in results.items():
        print(
            f"| {key} | {row['ms_per_update']:.2f} | {row['median_ms_per_update']:.2f} | "
            f"{row['ratio_vs_256']:.2f} | {row['updates_s_per_200k']:.0f} |"
        )
    print_footer(meta, "the best column is the least affected")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
