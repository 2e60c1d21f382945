"""Run a study on Optuna: a config over seeds, a hyperparameter search, or a baseline's gains.

    python sweep.py --config configs/smoke.yaml --study smoke-seeds --seeds 5
    python sweep.py --config configs/snake_ppo.yaml --study ppo-lr --kind hyperparameters \\
        --space space.yaml --trials 20 [--metric NAME --direction minimize] [--jobs 2]
    python sweep.py --config configs/snake_ppo.yaml --study los-gains --kind gains \\
        --space gains.yaml --trials 50 --seeds 8 \\
        --metric mean_abs_cross_track_m --direction minimize
    python sweep.py --config configs/snake_steer_ppo.yaml --study los-steer --kind gains \
        --space gains.yaml --trials 80 --seeds 20 --metric convergence_time_s \
        --direction minimize --statistic median --missing 120 \
        --limit steady_state_mean_abs_cross_track_m=0.02 --penalty 100
    python sweep.py --study smoke-seeds --summary

The study lives in ``--storage`` (default: the SQLite file ``<runs>/<study>/study.db``); the
same command on other machines with ``--storage postgresql://...`` adds workers to it. Every
option and the file formats: ``docs/sweeps.md``; ``--config`` and ``--set`` are those of
``train.py``. Exit codes: 0 done (also after Ctrl-C: the running trial is re-enqueued), 2 bad
input (one line on stderr).
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import subprocess
import sys
from pathlib import Path

from agents.stopping import STOP_SIGNALS
from sweeps import SweepError

DEFAULT_SEEDS = {"seeds": 5, "hyperparameters": 1, "gains": 5}
DEFAULT_TRIALS = 20
DEFAULT_METRIC = "mean_return"
STATISTICS = ("mean", "median")  # gains: of the metric over a trial's episodes


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2 (argparse prints the usage too)
        self.exit(2, f"{self.prog}: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="sweep.py",
        description="Studies on Optuna: seeds, hyperparameter searches, baseline gains. "
        "Options and file formats: docs/sweeps.md.",
    )
    p.add_argument("--config", type=Path, help="experiment YAML file, as for train.py")
    p.add_argument("--study", required=True, help="study name (runs go to <runs>/<study>/)")
    p.add_argument(
        "--kind",
        default="seeds",
        help="seeds (the config over --seeds seeds), hyperparameters (search --space over "
        "config keys), gains (search --space over a paper controller's gains); default seeds",
    )
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a config key, as for train.py (repeatable)",
    )
    p.add_argument("--space", type=Path, help="search-space file (YAML or JSON), searches only")
    p.add_argument(
        "--seeds",
        type=int,
        help="seeds: trials of a seeds study (default 5); training seeds per trial of a "
        "hyperparameter search (default 1); episodes per trial of a gains search (default 5)",
    )
    p.add_argument("--trials", type=int, help=f"trials of a search (default {DEFAULT_TRIALS})")
    p.add_argument(
        "--metric",
        default=DEFAULT_METRIC,
        help="objective: a metric of the periodic evaluation (TensorBoard eval/<metric>, "
        f"e.g. mean_abs_cross_track_m); default {DEFAULT_METRIC}",
    )
    p.add_argument(
        "--direction",
        help="maximize or minimize the metric (default maximize for mean_return; "
        "required for any other metric)",
    )
    p.add_argument("--controller", help="gains: los, ilos or lqr (default: the env's baseline)")
    p.add_argument(
        "--statistic",
        default="mean",
        help="gains: mean or median of the metric over a trial's episodes (default mean)",
    )
    p.add_argument(
        "--missing",
        type=float,
        metavar="VALUE",
        help="gains: the metric of an episode that has none, e.g. the convergence time of one "
        "that never converged (default: such episodes are left out)",
    )
    p.add_argument(
        "--limit",
        dest="limits",
        action="append",
        default=[],
        metavar="METRIC=MAX",
        help="gains: an upper limit of a metric's mean over the episodes, enforced by "
        "--penalty (repeatable)",
    )
    p.add_argument(
        "--penalty",
        type=float,
        default=0.0,
        help="gains: added to the objective per unit of relative excess over a --limit "
        "(penalty * (mean / MAX - 1)); default 0",
    )
    p.add_argument("--no-pruning", action="store_true", help="searches: never prune a trial")
    p.add_argument(
        "--storage", help="study database URL (default sqlite:///<runs>/<study>/study.db)"
    )
    p.add_argument("--runs-dir", type=Path, default=Path("runs"), help="runs folder (default runs)")
    p.add_argument(
        "--jobs", type=int, default=1, help="worker processes on this machine (default 1)"
    )
    p.add_argument(
        "--heartbeat",
        type=int,
        default=20,
        metavar="SECONDS",
        help="trial heartbeat period; a trial silent for 3x this is retried (default 20)",
    )
    p.add_argument("--sampler-seed", type=int, help="seed of the TPE sampler (default random)")
    p.add_argument(
        "--summary", action="store_true", help="only (re)write the study's summary and plot"
    )
    p.add_argument(
        "--no-summary", action="store_true", help="do not write the summary when the study ends"
    )
    return p


def _check_flags(args: argparse.Namespace) -> None:
    from sweeps.study import KINDS

    if args.kind not in KINDS:
        raise SweepError(f"--kind {args.kind}: unknown study kind; choose one of {list(KINDS)}")
    if args.config is None:
        raise SweepError("--config FILE is required (except with --summary)")
    search = args.kind != "seeds"
    if search and args.space is None:
        raise SweepError(f"--kind {args.kind} needs --space FILE")
    if not search and args.space is not None:
        raise SweepError("--space is for searches (--kind hyperparameters or gains)")
    if not search and args.trials is not None:
        raise SweepError("--trials is for searches; a seeds study has one trial per --seeds")
    if args.controller is not None and args.kind != "gains":
        raise SweepError("--controller is for --kind gains")
    for flag, value in (("--seeds", args.seeds), ("--trials", args.trials), ("--jobs", args.jobs)):
        if value is not None and value < 1:
            raise SweepError(f"{flag} {value}: must be >= 1")
    if args.heartbeat < 1:
        raise SweepError(f"--heartbeat {args.heartbeat}: must be >= 1 second")
    if args.direction is None and args.metric != DEFAULT_METRIC:
        raise SweepError(f"--metric {args.metric} needs --direction maximize or minimize")
    if args.direction not in (None, "maximize", "minimize"):
        raise SweepError(f"--direction {args.direction}: choose maximize or minimize")
    gains_flags = {
        "--statistic": args.statistic != "mean",
        "--missing": args.missing is not None,
        "--limit": bool(args.limits),
        "--penalty": args.penalty != 0.0,
    }
    for flag, given in gains_flags.items():
        if given and args.kind != "gains":
            raise SweepError(f"{flag} is for --kind gains")
    if args.statistic not in STATISTICS:
        raise SweepError(f"--statistic {args.statistic}: choose one of {list(STATISTICS)}")
    if not (math.isfinite(args.penalty) and args.penalty >= 0):
        raise SweepError(f"--penalty {args.penalty}: must be a finite number >= 0")
    if args.missing is not None and not math.isfinite(args.missing):
        raise SweepError(f"--missing {args.missing}: must be a finite number")
    if args.limits and args.penalty == 0.0:
        raise SweepError("--limit needs --penalty W > 0 (the weight that enforces it)")
    _limits(args.limits)


def _limits(texts: list[str]) -> dict[str, float]:
    """``--limit METRIC=MAX`` flags as a dict (MAX a finite number > 0)."""
    limits = {}
    for text in texts:
        name, sep, value = text.partition("=")
        try:
            limit = float(value)
        except ValueError:
            limit = math.nan
        if not sep or not name or not (math.isfinite(limit) and limit > 0):
            raise SweepError(f"--limit {text}: expected METRIC=MAX with MAX a number > 0")
        limits[name] = limit
    return limits


def _definition(args: argparse.Namespace):
    """Validate config, space and controller; the study's definition."""
    from agents.config import ConfigError, load_config
    from sweeps.space import load_space, space_to_data, yaml_text
    from sweeps.study import StudyDefinition

    config = load_config(args.config, args.overrides)
    space = load_space(args.space) if args.space is not None else []
    seeds = args.seeds or DEFAULT_SEEDS[args.kind]
    definition = StudyDefinition(
        kind=args.kind,
        config=config.model_dump(mode="json"),
        metric=args.metric,
        direction=args.direction or "maximize",
        seeds=[config.experiment.seed + k for k in range(seeds)],
        trials=seeds if args.kind == "seeds" else args.trials or DEFAULT_TRIALS,
        space=space_to_data(space),
        pruning=not args.no_pruning,
        statistic=args.statistic,
        missing=args.missing,
        limits=_limits(args.limits),
        penalty=args.penalty,
    )
    if args.kind == "hyperparameters":
        for param in space:
            if param.name.startswith("experiment."):
                raise SweepError(
                    f"{args.space}: parameters.{param.name}: the study sets experiment.*"
                )
            for value in param.extremes():
                try:
                    load_config(args.config, [*args.overrides, f"{param.name}={yaml_text(value)}"])
                except ConfigError as exc:
                    raise SweepError(
                        f"{args.space}: parameters.{param.name}={value}: {exc}"
                    ) from None
    if args.kind == "gains":
        from agents.registry import ENV_SPECS
        from evaluation import EvaluationError
        from evaluation.controllers import paper_controller
        from sweeps.trials import check_gains_space

        definition.controller = args.controller or ENV_SPECS[config.env.id].baseline_name
        try:
            paper_controller(definition.controller, config.env.id)
        except EvaluationError as exc:
            raise SweepError(f"--controller: {exc}") from None
        definition.first_trial = check_gains_space(definition, str(args.space))
    return definition


def _storage_url(args: argparse.Namespace, must_exist: bool) -> str:
    from sweeps.study import default_storage_url

    if args.storage:
        return args.storage
    db = args.runs_dir / args.study / "study.db"
    if must_exist and not db.is_file():
        raise SweepError(f"--study {args.study}: no study database at {db} (give --storage URL?)")
    return default_storage_url(args.runs_dir, args.study)


def _spawn_workers(args: argparse.Namespace, argv: list[str]) -> int:
    """``--jobs N``: N worker processes, each with one torch/OpenMP thread and an equal share
    of the cores for numba, so that they do not fight for the cores."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    if args.jobs > (cores or 1):
        print(f"sweep.py: warning: --jobs {args.jobs} > {cores} cores", file=sys.stderr)
    env = {
        **os.environ,
        "OMP_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
        "NUMBA_NUM_THREADS": str(max(1, (cores or 1) // args.jobs)),
    }
    command = [sys.executable, str(Path(__file__).resolve()), *argv, "--jobs", "1", "--no-summary"]
    # Own sessions: a terminal's Ctrl-C reaches only this process, which passes each stop signal
    # on exactly once (a second one would end a worker's trial at once, not cleanly).
    workers = [subprocess.Popen(command, env=env, start_new_session=True) for _ in range(args.jobs)]
    received: list[int] = []

    def forward(signum, frame) -> None:
        received.append(signum)
        for w in workers:
            if w.poll() is None:
                w.send_signal(signum)

    previous = {s: signal.signal(s, forward) for s in STOP_SIGNALS}
    try:
        codes = [w.wait() for w in workers]
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    if received:
        print(f"sweep.py: stopped by {signal.Signals(received[0]).name}", file=sys.stderr)
        return 128 + received[0]
    return max(codes)


def _raise_keyboard_interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = _parser().parse_args(argv)
    from agents.config import ConfigError

    try:
        return _run(args, argv)
    except (SweepError, ConfigError) as exc:
        print(f"sweep.py: error: {exc}", file=sys.stderr)
        return 2


def _run(args: argparse.Namespace, argv: list[str]) -> int:
    import optuna

    from sweeps.study import open_storage, open_study
    from sweeps.summary import summarize

    optuna.logging.set_verbosity(optuna.logging.WARNING)  # the workers log their own lines

    if args.summary:
        storage = open_storage(_storage_url(args, must_exist=True), args.heartbeat)
        study, definition = open_study(storage, args.study, None)
    else:
        _check_flags(args)
        definition = _definition(args)
        storage = open_storage(_storage_url(args, must_exist=False), args.heartbeat)
        study, definition = open_study(storage, args.study, definition, args.sampler_seed)
        if args.jobs > 1:
            code = _spawn_workers(args, argv)
            if code != 0:
                return code
        elif not _work(args, study, storage, definition):
            print("interrupted: the running trial was re-enqueued", file=sys.stderr)
            return 0
    if args.no_summary:
        return 0
    summarize(study, definition, args.runs_dir / args.study)
    print((args.runs_dir / args.study / "summary.md").read_text(), end="")
    return 0


def _work(args, study, storage, definition) -> bool:
    """Run this process's worker loop; False if it was interrupted."""
    from sweeps.trials import GainsObjective, TrainingObjective
    from sweeps.worker import run_worker

    # Installed explicitly: a background job inherits SIGINT as ignored, and SIGTERM/SIGHUP
    # (schedulers, a closed terminal) would otherwise end the worker without re-enqueueing.
    for stop_signal in STOP_SIGNALS:
        signal.signal(stop_signal, _raise_keyboard_interrupt)
    if definition.kind == "gains":
        objective = GainsObjective(definition)
    else:
        objective = TrainingObjective(definition, args.study, args.runs_dir)
    try:
        return not run_worker(study, storage, objective, args.heartbeat).interrupted
    except KeyboardInterrupt:  # between trials: nothing of this worker is running
        return False


if __name__ == "__main__":
    sys.exit(main())
