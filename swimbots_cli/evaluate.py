"""Evaluate learned policies beside the papers' controllers on scenario suites; write a report.

``swimbots-evaluate`` (installed) or ``python evaluate.py`` (repository root):

    swimbots-evaluate --run RUN_DIR [--baseline {los,ilos,lqr}] [--suite NAME] ...
    swimbots-evaluate --model PATH [--env ID] [--baseline ...] ...
    swimbots-evaluate --controller {los,ilos,lqr} [--baseline ...] [--suite NAME] ...
      common: [--gains FILE] [--action-noise STD] [--episodes N] [--seed S] [--max-seconds T]
              [--out DIR] [--video]
      --run/--model: [--all-gaits]

The controller and suite choices are the robots' declarations (``robots/``). Every controller
runs the same scenarios with the same seeds (the robots' suites). A learned policy is evaluated
on the scenarios it was trained for (its gait): the others are skipped, with one line saying
so, unless ``--all-gaits``. ``--gains FILE`` (a gains study's ``gains.json``) runs the paper
controller it names with tuned gains, named after the file: the subject with ``--controller``
(compared with the paper gains by default), else the baseline. ``--action-noise STD`` adds
seeded Gaussian noise to the subject's actions (named ``<name>+noise<STD>``; the baseline runs
clean, so ``--controller lqr --baseline lqr --action-noise 0.5`` compares the two). Writes
``metrics.json`` (schema: evaluation/README.md), ``report.md``, ``plots/<scenario>.png`` and,
with ``--video``, ``videos/<controller>-<scenario>.gif`` to ``--out`` (default
``reports/<label>-<timestamp>/``). Progress goes to stderr. Exit codes: 0 done, 2 bad input
(one line on stderr), 128 + the signal number after SIGINT, SIGTERM or SIGHUP (report unfinished).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from agents.stopping import StopRequest
from evaluation.arguments import OneLineParser, add_episode_arguments, positive

FRAME_EVERY = 5  # video: every 5th control step ...
GIF_FPS = 10  # ... played at 10 frames/s (5x real time at the 0.1 s control period)


def _suites_help() -> str:
    from robots import robots

    listed = "; ".join(
        f"{name}: {', '.join(robot.suites)}" for name, robot in sorted(robots().items())
    )
    return f"scenario suite ({listed}; default: the robot's first)"


def _parser(prog: str) -> argparse.ArgumentParser:
    from evaluation.controllers import paper_controller_names

    controllers = paper_controller_names()
    p = OneLineParser(
        prog=prog,
        description="Learned policies and the papers' controllers side by side: metrics.json, "
        "report.md and plots (schema: evaluation/README.md).",
    )
    who = p.add_mutually_exclusive_group(required=True)
    who.add_argument("--run", type=Path, metavar="RUN_DIR", help="a training run folder")
    who.add_argument(
        "--model",
        type=Path,
        metavar="PATH",
        help="an SB3 model zip (PPO or SAC). Loading a zip (and a vecnormalize.pkl beside it) "
        "executes code stored in it: load only files from sources you trust",
    )
    who.add_argument("--controller", choices=controllers, help="evaluate a paper controller")
    p.add_argument(
        "--baseline",
        choices=controllers,
        help="controller to compare with (default for --run/--model: the robot's paper "
        "controller; none for --controller)",
    )
    p.add_argument(
        "--no-baseline",
        action="store_true",
        help="run the subject alone (e.g. each training seed of a claim whose baselines run "
        "once, in another evaluation of the same episodes: python -m evaluation.seeds)",
    )
    p.add_argument(
        "--env",
        metavar="ID",
        help="env of a --model outside a run folder (default: the one env whose default "
        "observation and action spaces fit the model), or of a --controller (default: its "
        "robot's first env)",
    )
    p.add_argument("--suite", help=_suites_help())
    p.add_argument(
        "--gains",
        type=Path,
        metavar="FILE",
        help="tuned gains of a paper controller (JSON written by sweep.py --kind gains, "
        "docs/controllers.md), named after the file: with --controller (the file's) the "
        "subject, compared with the paper gains unless --baseline; else the baseline",
    )
    p.add_argument(
        "--all-gaits",
        action="store_true",
        help="--run/--model: also the suite's scenarios the policy was not trained for (e.g. "
        "another gait; by default they are skipped, and the report says so)",
    )
    p.add_argument(
        "--physics",
        choices=["analytic", "mujoco"],
        help="snake physics for every controller (default: the run's, else analytic; "
        "docs/mujoco.md); the sim2sim suite runs both",
    )
    p.add_argument(
        "--action-noise",
        type=positive(float),
        metavar="STD",
        help="add white Gaussian noise of this std (normalized action units, clipped to the "
        "action space; seeded per episode) to the evaluated controller's actions, e.g. the "
        "dither of a residual agent's exploration (docs/sensing.md#noise-alone); the "
        "baseline runs without it",
    )
    add_episode_arguments(p, episodes=1)
    p.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="output folder (default reports/<label>-<timestamp>/)",
    )
    p.add_argument(
        "--video",
        action="store_true",
        help="GIF of the first scenario's first episode per controller (on MuJoCo physics: "
        "MuJoCo's 3-D picture, as MP4 too)",
    )
    return p


def _evaluate(args: argparse.Namespace, command: list[str], stop: StopRequest) -> Path:
    from evaluation import EvaluationError
    from evaluation.controllers import (
        default_baseline,
        paper_controller,
        tuned_controller,
        with_action_noise,
    )
    from evaluation.learned import load_model, load_run
    from evaluation.plots import scenario_figure
    from evaluation.report import metrics_document, render_report, write_json
    from evaluation.runner import run_suite
    from evaluation.sim2sim import gap_table, transfer_gap
    from evaluation.suites import get_suite, trained_scenarios
    from evaluation.video import write_gif
    from robots import robot_for_env

    tuned = tuned_controller(args.gains, args.env) if args.gains else None
    if args.controller and tuned:
        if tuned.tunes != args.controller:
            raise EvaluationError(
                f"--gains {args.gains}: gains of {tuned.tunes}, not of --controller "
                f"{args.controller}"
            )
        subject, env_kwargs, label = tuned, {}, tuned.name
    elif args.controller:
        subject = paper_controller(args.controller, args.env)
        env_kwargs, label = {}, args.controller
    else:
        learned = load_run(args.run) if args.run else load_model(args.model, args.env)
        subject, env_kwargs, label = learned.controller, learned.env_kwargs, learned.label
    if args.action_noise is not None:
        subject = with_action_noise(subject, args.action_noise)
        label += f"-noise{args.action_noise:g}"
    env_id = subject.env_id
    robot = robot_for_env(env_id)
    if args.env is not None and args.env != env_id:
        raise EvaluationError(f"--env {args.env}: the evaluated controller drives {env_id}")
    suite, scenarios = get_suite(env_id, args.suite)
    skipped: list[str] = []
    if args.controller and args.all_gaits:
        raise EvaluationError("--all-gaits is for a learned policy (--run or --model)")
    if not args.controller and not args.all_gaits:
        scenarios, skipped = trained_scenarios(env_id, scenarios, env_kwargs)
        if not scenarios:
            raise EvaluationError(
                f"suite {suite}: the policy was trained for none of its scenarios "
                "(--all-gaits to evaluate it anyway)"
            )
    if args.physics is not None:
        config_cls = robot.envs[robot.env_ids.index(env_id)].config_cls
        if "physics" not in config_cls.__dataclass_fields__:
            raise EvaluationError(f"--physics: {env_id} has one physics only")
        if any("physics" in s.overrides for s in scenarios):
            raise EvaluationError(f"--physics: suite {suite} sets its scenarios' physics")
        from envs.snake.task import physics_overrides

        env_kwargs = {**env_kwargs, **physics_overrides(args.physics)}
    if args.no_baseline:
        if args.baseline is not None or (tuned and not args.controller):
            raise EvaluationError("--no-baseline: drop --baseline (and a baseline's --gains)")
        baseline = None
    elif tuned and not args.controller:  # the tuned controller is the baseline
        if args.baseline is not None:
            raise EvaluationError("--gains with --run/--model is the baseline: drop --baseline")
        baseline = tuned
    else:
        name = args.baseline or (tuned.tunes if tuned else None)
        name = name or (None if args.controller else default_baseline(env_id))
        baseline = paper_controller(name, env_id) if name else None
    if baseline is not None and baseline.name == subject.name:
        raise EvaluationError(f"--baseline {baseline.name} is the evaluated controller itself")
    if baseline is not None and baseline.env_id != env_id:
        raise EvaluationError(f"--gains {args.gains}: its controller drives {baseline.env_id}")
    controllers = [subject]
    baseline_name = baseline.name if baseline else None
    if baseline is not None:
        controllers.append(baseline)
        label += f"-vs-{baseline_name}"
    out = args.out or Path("reports") / f"{label}-{time.strftime('%Y%m%d-%H%M%S')}"
    out.mkdir(parents=True, exist_ok=True)

    names = ", ".join(c.name for c in controllers)
    for line in skipped:
        print(line, file=sys.stderr)
    print(
        f"evaluating {names} on {env_id}, suite {suite}: "
        f"{len(scenarios)} scenarios x {args.episodes} episode(s)",
        file=sys.stderr,
    )
    results = run_suite(
        env_id,
        env_kwargs,
        controllers,
        scenarios,
        args.episodes,
        args.seed,
        args.max_seconds,
        FRAME_EVERY if args.video else None,
        stop=stop,
    )
    plots = {}
    for r in results:
        episodes = {name: run.first for name, run in r.runs.items()}
        path = out / "plots" / f"{r.scenario.name}.png"
        scenario_figure(
            f"{env_id} / {suite} / {r.scenario.name}",
            episodes,
            r.reference_path,
            path,
            r.convergence_band,
            robot.command_panel,
        )
        plots[r.scenario.name] = str(path.relative_to(out))
    videos = {}
    if args.video:
        first = results[0]
        for name, run in first.runs.items():
            path = out / "videos" / f"{name}-{first.scenario.name}.gif"
            write_gif(run.first.frames, path, GIF_FPS)
            videos[name] = str(path.relative_to(out))
            if first.env_kwargs.get("physics") == "mujoco":  # MuJoCo's 3-D frames: MP4 too
                from envs.snake.mujoco.render import write_video

                mp4 = write_video(run.first.frames, path.with_suffix(".mp4"), GIF_FPS)
                videos[f"{name} (mp4)"] = str(mp4.relative_to(out))
    document = metrics_document(
        env_id=env_id,
        suite=suite,
        controllers=controllers,
        baseline=baseline_name,
        env_kwargs=env_kwargs,
        episodes=args.episodes,
        seed=args.seed,
        max_seconds=args.max_seconds,
        results=results,
        plots=plots,
        videos=videos,
        command=command,
        created=time.strftime("%Y-%m-%dT%H:%M:%S"),
        skipped=skipped,
    )
    report = render_report(document)
    gaps = transfer_gap(results)  # a suite of trials on both physics (sim2sim)
    if gaps:
        document["transfer_gap"] = gaps
        report += "\n" + gap_table(gaps)
    write_json(document, out / "metrics.json")
    (out / "report.md").write_text(report)
    return out


def main(argv: list[str] | None = None, prog: str = "swimbots-evaluate") -> int:
    """The command line; ``prog`` names it in messages (``evaluate.py`` from the root wrapper)."""
    command = list(sys.argv[1:] if argv is None else argv)
    parser = _parser(prog)
    args = parser.parse_args(command)
    if args.out is not None and args.out.exists() and not args.out.is_dir():
        parser.error(f"--out {args.out}: exists and is not a folder")
    from agents.stopping import StopSignal, exit_code, raising_stop_signals
    from evaluation import EvaluationError

    try:
        with raising_stop_signals() as stop:
            out = _evaluate(args, command, stop)
    except EvaluationError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except StopSignal as stop:
        print(f"{prog}: stopped by {stop} before the report was finished", file=sys.stderr)
        return exit_code(stop.signum)
    print(f"report: {out / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
