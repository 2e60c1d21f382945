"""Train a PPO or SAC agent on a swimming-robot env from a YAML config.

    python train.py --config configs/smoke.yaml [--set algo.ppo.n_steps=64 ...] [--run-dir DIR]
    python train.py --resume runs/<name>/<timestamp> [--set train.total_timesteps=200000]

The config reference (every key, its default and its unit) is the README's "Config reference"
section and the schema in agents/config.py. Exit codes: 0 done (also after Ctrl-C, which saves
a checkpoint first), 2 bad input (one line on stderr naming the file or key path).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="train.py",
        description="Train PPO/SAC on SnakePathFollowing-v0 (and the other registered envs). "
        "Every config key is documented in the README's 'Config reference' "
        "and in agents/config.py.",
    )
    p.add_argument("--config", type=Path, help="experiment YAML file (see configs/)")
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a config key by its dotted path, e.g. --set algo.ppo.n_steps=64 "
        "(values are parsed as YAML; repeatable)",
    )
    p.add_argument("--run-dir", type=Path, help="run folder (default runs/<name>/<timestamp>/)")
    p.add_argument(
        "--resume",
        type=Path,
        metavar="RUN_DIR",
        help="continue the run in RUN_DIR from its last checkpoint (its config.yaml is used; "
        "--set may change e.g. train.total_timesteps)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def link_latest(run_dir: Path) -> None:
    """Point ``<run_dir>/../latest`` at a new timestamped run folder (best effort)."""
    run_dir.mkdir(parents=True, exist_ok=True)
    latest = run_dir.parent / "latest"
    if latest.is_symlink() or not latest.exists():
        latest.unlink(missing_ok=True)
        latest.symlink_to(run_dir.name, target_is_directory=True)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if (args.config is None) == (args.resume is None):
        print(
            "train.py: error: give exactly one of --config FILE or --resume RUN_DIR",
            file=sys.stderr,
        )
        return 2
    from agents.config import ConfigError, load_config

    try:
        if args.resume is not None:
            if args.run_dir is not None:
                raise ConfigError("--run-dir cannot be combined with --resume")
            run_dir = args.resume
            if not (run_dir / "config.yaml").is_file():
                raise ConfigError(f"{run_dir}: not a run folder (no config.yaml)")
            config = load_config(run_dir / "config.yaml", args.overrides)
        else:
            config = load_config(args.config, args.overrides)
            run_dir = args.run_dir or Path("runs") / config.experiment.name / time.strftime(
                "%Y%m%d-%H%M%S"
            )
            if run_dir.exists() and any(run_dir.iterdir()):
                raise ConfigError(f"{run_dir}: run folder exists and is not empty (use --resume)")
        from agents.training import train

        if args.resume is None and args.run_dir is None:
            link_latest(run_dir)
        result = train(
            config, run_dir, resume=args.resume is not None, progress=not args.no_progress
        )
    except ConfigError as exc:
        print(f"train.py: error: {exc}", file=sys.stderr)
        return 2
    s = result.summary
    state = "interrupted, checkpoint saved" if result.interrupted else "done"
    print(
        f"{state}: {s['num_timesteps']} steps ({s['steps_per_s'] or 0:.0f} steps/s)"
        f" -> {result.run_dir}"
    )
    for label, key in (("agent", "eval"), (f"baseline ({s['baseline_name']})", "baseline")):
        m = s[key]
        if m:
            print(
                f"  {label:16s} return {m['mean_return']:8.2f}   mean|cross-track| "
                f"{m.get('mean_abs_cross_track_m', float('nan')):.3f} m"
                f"   success {m.get('success_rate', 0):.2f}"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
