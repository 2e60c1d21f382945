"""Studies end to end (sweep.py): seeds, a two-parameter search and a gains search on SQLite; two
worker processes on a real PostgreSQL server; a worker killed mid-trial; bad input."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import optuna
import pytest
from optuna.trial import TrialState

import sweep
from evaluation.controllers import tuned_controller
from sweeps.study import StudyDefinition, open_storage
from sweeps.summary import mean_ci
from sweeps.trials import gains_objective
from tests.postgres import postgres_bin, postgres_server

ROOT = Path(__file__).resolve().parents[1]
SMOKE = ROOT / "configs" / "smoke.yaml"

# ~1,000 steps per run, two evaluations (one scenario of 5 s), checkpoints every 512 steps.
TINY = [
    "train.total_timesteps=1024",
    "train.eval_interval=512",
    "train.checkpoint_interval=512",
    "train.eval_scenarios=[lateral-parallel-0.89]",
    "env.n_envs=4",
    "env.kwargs.max_episode_seconds=5.0",
    "algo.net_arch=[16,16]",
    "algo.ppo.n_steps=64",
    "algo.ppo.batch_size=128",
    "algo.ppo.n_epochs=2",
]
SET_TINY = [arg for item in TINY for arg in ("--set", item)]
TWO_PARAMETERS = """
parameters:
  algo.ppo.learning_rate: {type: float, low: 1.0e-4, high: 1.0e-3, log: true}
  algo.ppo.n_epochs: {type: int, low: 1, high: 3}
"""


def study_args(name: str, runs: Path, *extra: str) -> list[str]:
    return ["--config", str(SMOKE), "--study", name, "--runs-dir", str(runs), *SET_TINY, *extra]


def load(name: str, url: str) -> optuna.Study:
    return optuna.load_study(study_name=name, storage=open_storage(url, 20))


def sqlite_url(runs: Path, name: str) -> str:
    return f"sqlite:///{(runs / name / 'study.db').resolve()}"


def run_summary(run_dir: str) -> dict:
    return json.loads((Path(run_dir) / "summary.json").read_text())


def worker(args: list[str], cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "OMP_NUM_THREADS": "1", "NUMBA_NUM_THREADS": "1"}
    return subprocess.Popen(
        [sys.executable, str(ROOT / "sweep.py"), *args, "--no-summary"],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def check_seeds_study(study: optuna.Study, seeds: list[int], summary: dict) -> None:
    """Each seed ran exactly once and completed; the summary's statistics are those of the run
    folders' own summary.json files."""
    trials = study.get_trials()
    assert [t.state for t in trials] == [TrialState.COMPLETE] * len(seeds)
    assert sorted(t.params["seed"] for t in trials) == seeds
    finals = []
    for t in trials:
        (run_dir,) = t.user_attrs["run_dirs"]
        own = run_summary(run_dir)
        assert own["seed"] == t.params["seed"] and own["num_timesteps"] == 1024
        assert t.value == pytest.approx(own["eval"]["mean_return"])
        finals.append(own["eval"]["mean_return"])
    stat = summary["metrics_over_seeds"]["metrics"]["mean_return"]
    assert stat["n"] == len(seeds)
    assert stat["mean"] == pytest.approx(np.mean(finals))
    half = 4.303 if len(seeds) == 3 else None  # t(0.975, 2)
    if half is not None:
        assert stat["ci95"] == pytest.approx(half * np.std(finals, ddof=1) / np.sqrt(3), rel=1e-3)
    assert summary["trials"]["complete"] == len(seeds)


def test_seeds_study_end_to_end_with_two_local_workers(tmp_path, capsys):
    args = study_args("seeds", tmp_path, "--seeds", "3", "--set", "experiment.seed=7")
    assert sweep.main([*args, "--jobs", "2"]) == 0
    assert "# Study seeds (seeds)" in capsys.readouterr().out
    summary = json.loads((tmp_path / "seeds" / "summary.json").read_text())
    study = load("seeds", sqlite_url(tmp_path, "seeds"))
    check_seeds_study(study, [7, 8, 9], summary)
    assert len({t.user_attrs["worker"] for t in study.trials}) == 2  # --jobs 2: two processes
    curve = summary["curves"]["all seeds"]
    assert curve["steps"] == [512, 1024] and curve["n"] == 3
    assert curve["mean"][-1] == pytest.approx(
        summary["metrics_over_seeds"]["metrics"]["mean_return"]["mean"], rel=1e-5
    )  # the last evaluation is the one summary.json keeps (float32 in TensorBoard)
    assert (tmp_path / "seeds" / "curves.png").stat().st_size > 10_000
    # Re-running the finished study runs nothing more; --summary rewrites the same summary.
    assert sweep.main(args) == 0
    assert sweep.main(["--study", "seeds", "--runs-dir", str(tmp_path), "--summary"]) == 0
    assert len(load("seeds", sqlite_url(tmp_path, "seeds")).trials) == 3
    assert json.loads((tmp_path / "seeds" / "summary.json").read_text()) == summary


def test_two_parameter_search_averages_over_seeds(tmp_path, capsys):
    space = tmp_path / "space.yaml"
    space.write_text(TWO_PARAMETERS)
    args = ["--kind", "hyperparameters", "--space", str(space), "--trials", "3", "--seeds", "2"]
    assert sweep.main(study_args("hp", tmp_path, *args, "--no-pruning", "--sampler-seed", "1")) == 0
    study = load("hp", sqlite_url(tmp_path, "hp"))
    assert [t.state for t in study.trials] == [TrialState.COMPLETE] * 3
    for t in study.trials:
        assert 1e-4 <= t.params["algo.ppo.learning_rate"] <= 1e-3
        assert t.params["algo.ppo.n_epochs"] in (1, 2, 3)
        finals = []
        for seed, run_dir in zip((0, 1), t.user_attrs["run_dirs"], strict=True):
            own = run_summary(run_dir)
            config = (Path(run_dir) / "config.yaml").read_text()
            assert own["seed"] == seed  # the trial's parameters reached the run's config:
            assert f"learning_rate: {t.params['algo.ppo.learning_rate']}" in config
            assert f"n_epochs: {t.params['algo.ppo.n_epochs']}" in config
            finals.append(own["eval"]["mean_return"])
        assert t.value == pytest.approx(np.mean(finals))
        assert sorted(t.intermediate_values) == [512, 1024, 1536, 2048]  # seed 1 after seed 0
    summary = json.loads((tmp_path / "hp" / "summary.json").read_text())
    best = max(study.trials, key=lambda t: t.value)
    assert summary["best_trials"][0]["number"] == best.number
    assert summary["best_trials"][0]["metric_over_seeds"]["n"] == 2
    assert set(summary["importances"]["values"]) == {"algo.ppo.learning_rate", "algo.ppo.n_epochs"}
    assert list(summary["curves"]) == [
        f"trial {t.number}" for t in sorted(study.trials, key=lambda t: -t.value)
    ]
    capsys.readouterr()
    # Joining the study with another definition is refused before anything runs.
    changed = study_args("hp", tmp_path, *args[:-1], "3", "--no-pruning")
    assert sweep.main(changed) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "different definition (seeds differs)" in err


def test_gains_search_tunes_los_by_rollouts(tmp_path):
    import gymnasium as gym

    from agents.rollout import rollout
    from baselines.los import LOSPolicy
    from sweeps.trials import GAINS_SEED_OFFSET

    space = tmp_path / "gains.yaml"
    space.write_text(
        "parameters:\n"
        "  look_ahead_distance: {type: float, low: 0.3, high: 3.0}\n"
        "  heading_gain: {type: float, low: 0.1, high: 2.0}\n"
    )
    args = ["--kind", "gains", "--space", str(space), "--trials", "5", "--seeds", "2"]
    metric = ["--metric", "mean_abs_cross_track_m", "--direction", "minimize"]
    assert sweep.main(study_args("gains", tmp_path, *args, *metric, "--sampler-seed", "0")) == 0
    study = load("gains", sqlite_url(tmp_path, "gains"))
    assert len(study.trials) == 5
    assert all(t.state in (TrialState.COMPLETE, TrialState.PRUNED) for t in study.trials)
    assert study.trials[0].params == {"look_ahead_distance": 0.9, "heading_gain": 0.5}  # defaults
    # The best trial's value is what its gains give in an independent rollout of the same episodes.
    best = study.best_trial
    env = gym.make("SnakePathFollowing-v0", gait="lateral", max_episode_seconds=5.0)
    policy = LOSPolicy(env, **best.params)
    values = [rollout(env, policy, seed=GAINS_SEED_OFFSET + k).metrics for k in (0, 1)]
    assert best.value == pytest.approx(np.mean([m["mean_abs_cross_track_m"] for m in values]))
    assert best.value <= study.trials[0].value
    # gains.json: the best gains, as evaluate.py --gains reads them.
    gains = json.loads((tmp_path / "gains" / "gains.json").read_text())
    assert gains["controller"] == "los" and gains["gains"] == best.params
    assert gains["budget"] == {"trials": 5, "episodes_per_trial": 2, "sampler": "TPE"}
    assert gains["episode_seeds"] == [GAINS_SEED_OFFSET, GAINS_SEED_OFFSET + 1]
    tuned = tuned_controller(tmp_path / "gains" / "gains.json")
    assert tuned.name == "gains" and tuned.tunes == "los"


def _episode(convergence_time, steady, energy_per_m):
    metrics = {
        "convergence_time_s": convergence_time,
        "converged": convergence_time is not None,
        "steady_state_mean_abs_cross_track_m": steady,
        "energy_per_m_j": energy_per_m,
    }
    return SimpleNamespace(metrics=metrics, episode_return=0.0)


def test_gains_objective_median_missing_and_penalized_limits():
    """median over episodes, `missing` for an episode that never converged, and the penalty
    per unit of relative excess of a limited metric's mean (docs/sweeps.md)."""
    episodes = [_episode(10.0, 0.01, 50.0), _episode(20.0, 0.01, 50.0), _episode(None, 0.04, 80.0)]
    base = {"kind": "gains", "config": {}, "metric": "convergence_time_s", "seeds": [0]}
    plain = StudyDefinition(**base, direction="minimize", trials=1)
    assert gains_objective(plain, episodes) == pytest.approx(15.0)  # mean of the converged
    median = StudyDefinition(
        **base, direction="minimize", trials=1, statistic="median", missing=120.0
    )
    assert gains_objective(median, episodes) == pytest.approx(20.0)  # median of 10, 20, 120
    limited = StudyDefinition(
        **base,
        direction="minimize",
        trials=1,
        statistic="median",
        missing=120.0,
        limits={"steady_state_mean_abs_cross_track_m": 0.02, "energy_per_m_j": 100.0},
        penalty=100.0,
    )
    # steady mean 0.02 (at its limit: no penalty); energy within; then tighter limits.
    assert gains_objective(limited, episodes) == pytest.approx(20.0)
    limited.limits = {"steady_state_mean_abs_cross_track_m": 0.01, "energy_per_m_j": 50.0}
    assert gains_objective(limited, episodes) == pytest.approx(20.0 + 100.0 * (1.0 + 0.2))


def test_mean_ci_is_the_student_t_interval():
    stat = mean_ci([1.0, 2.0, 3.0, 4.0])
    assert stat["mean"] == 2.5 and stat["n"] == 4
    assert stat["ci95"] == pytest.approx(3.182446 * np.std([1, 2, 3, 4], ddof=1) / 2, rel=1e-6)
    assert mean_ci([5.0])["ci95"] is None


@pytest.fixture(scope="module")
def postgres_url():
    bin_dir = postgres_bin()
    if bin_dir is None:
        if os.environ.get("CI"):
            pytest.fail("PostgreSQL is not installed (.ci/run installs Debian's postgresql)")
        pytest.skip("PostgreSQL is not installed (apt-get install postgresql)")
    with postgres_server(bin_dir) as url:
        yield url


def _claim_until_none(url: str, name: str) -> list[int]:
    """A bare worker: claim enqueued trials as fast as possible, finish each at once."""
    from sweeps.worker import claim_trial

    storage = open_storage(url, 20)
    study = optuna.load_study(study_name=name, storage=storage)
    claimed = []
    while (trial_id := claim_trial(study, storage)) is not None:
        trial = optuna.Trial(study, trial_id)
        claimed.append(trial.number)
        study.tell(trial, float(os.getpid()))
    return claimed


@pytest.mark.parametrize("backend", ["sqlite", "postgresql"])
def test_racing_claims_take_each_enqueued_trial_once(backend, tmp_path, request):
    """Four processes race for 60 enqueued trials: every trial is claimed by exactly one."""
    import multiprocessing

    url = f"sqlite:///{tmp_path / 'race.db'}"
    if backend == "postgresql":
        url = request.getfixturevalue("postgres_url")
    study = optuna.create_study(study_name="race", storage=open_storage(url, 20))
    for k in range(60):
        study.enqueue_trial({"k": k})
    with multiprocessing.get_context("spawn").Pool(4) as pool:
        claims = pool.starmap(_claim_until_none, [(url, "race")] * 4)
    assert sorted(n for c in claims for n in c) == list(range(60))
    assert sum(1 for c in claims if c) >= 2  # the processes did race
    trials = load("race", url).trials
    assert len(trials) == 60 and {t.state for t in trials} == {TrialState.COMPLETE}


def test_two_workers_share_a_postgresql_study(postgres_url, tmp_path):
    """Both workers start at once (both try to create the study); every trial runs once."""
    seeds = study_args("pg-seeds", tmp_path, "--seeds", "4", "--storage", postgres_url)
    workers = [worker([*seeds, "--heartbeat", "2"], tmp_path) for _ in range(2)]
    outputs = [w.communicate(timeout=300) for w in workers]
    assert [w.returncode for w in workers] == [0, 0], outputs
    study = load("pg-seeds", postgres_url)
    assert len({t.user_attrs["worker"] for t in study.trials}) == 2  # both did work
    assert (
        sweep.main(
            [
                "--study",
                "pg-seeds",
                "--runs-dir",
                str(tmp_path),
                "--summary",
                "--storage",
                postgres_url,
            ]
        )
        == 0
    )
    summary = json.loads((tmp_path / "pg-seeds" / "summary.json").read_text())
    check_seeds_study(study, [0, 1, 2, 3], summary)

    space = tmp_path / "space.json"
    space.write_text(
        json.dumps(
            {
                "parameters": {
                    "algo.ppo.learning_rate": {
                        "type": "float",
                        "low": 1e-4,
                        "high": 1e-3,
                        "log": True,
                    },
                    "algo.net_arch": {"type": "categorical", "choices": [[16], [16, 16]]},
                }
            }
        )
    )
    search = study_args(
        "pg-hp",
        tmp_path,
        "--kind",
        "hyperparameters",
        "--space",
        str(space),
        "--trials",
        "4",
        "--no-pruning",
        "--storage",
        postgres_url,
    )
    workers = [worker([*search, "--heartbeat", "2"], tmp_path) for _ in range(2)]
    outputs = [w.communicate(timeout=300) for w in workers]
    assert [w.returncode for w in workers] == [0, 0], outputs
    study = load("pg-hp", postgres_url)
    assert [t.state for t in study.trials] == [TrialState.COMPLETE] * 4
    assert len({t.user_attrs["worker"] for t in study.trials}) == 2
    for t in study.trials:  # one run folder per trial, with the trial's parameters
        (run_dir,) = t.user_attrs["run_dirs"]
        config = (Path(run_dir) / "config.yaml").read_text()
        arch = json.loads(t.params["algo.net_arch"])
        assert "net_arch:\n" + "".join(f"  - {w}\n" for w in arch) in config
    assert len({d for t in study.trials for d in t.user_attrs["run_dirs"]}) == 4


@pytest.mark.filterwarnings("ignore::optuna.exceptions.ExperimentalWarning")
def test_killed_worker_loses_only_its_trial(tmp_path):
    """SIGKILL mid-trial: the trial's heartbeat stops, a second worker fails it, re-runs its seed
    and finishes the study."""
    args = study_args(
        "killed",
        tmp_path,
        "--seeds",
        "2",
        "--heartbeat",
        "1",
        "--set",
        "train.total_timesteps=4096",
    )
    first = worker(args, tmp_path)
    checkpoints = tmp_path / "killed" / "trial-0000" / "seed-0" / "checkpoints"
    deadline = time.monotonic() + 120
    while not list(checkpoints.glob("*/state.json")) and time.monotonic() < deadline:
        time.sleep(0.2)
    first.send_signal(signal.SIGKILL)
    first.communicate()
    url = sqlite_url(tmp_path, "killed")
    assert [t.state for t in load("killed", url).trials] == [TrialState.RUNNING, TrialState.WAITING]
    second = worker(args, tmp_path)
    out, err = second.communicate(timeout=300)
    assert second.returncode == 0, err
    trials = load("killed", url).trials
    assert [t.state for t in trials] == [TrialState.FAIL, TrialState.COMPLETE, TrialState.COMPLETE]
    assert sorted(t.params["seed"] for t in trials[1:]) == [0, 1]
    retry = next(t for t in trials[1:] if t.params["seed"] == 0)
    assert optuna.storages.RetryHeartbeatStaleTrialCallback.retried_trial_number(retry) == 0


BAD_INPUTS = [
    ("unknown kind", ["--kind", "bogus"], None, "--kind bogus"),
    (
        "missing space file",
        ["--kind", "hyperparameters", "--space", "no/such.yaml"],
        None,
        "no/such.yaml",
    ),
    (
        "space YAML syntax",
        ["--kind", "hyperparameters", "--space", "SPACE"],
        "parameters: [1\n",
        "YAML syntax error",
    ),
    (
        "space unknown key path",
        ["--kind", "hyperparameters", "--space", "SPACE"],
        "parameters:\n  algo.ppo.n_step: {type: int, low: 8, high: 64}\n",
        "algo.ppo.n_step",
    ),
    (
        "space low > high",
        ["--kind", "hyperparameters", "--space", "SPACE"],
        "parameters:\n  algo.ppo.gamma: {type: float, low: 0.99, high: 0.9}\n",
        "low < high",
    ),
    (
        "space value out of range",
        ["--kind", "hyperparameters", "--space", "SPACE"],
        "parameters:\n  algo.ppo.gamma: {type: float, low: 0.9, high: 1.5}\n",
        "algo.ppo.gamma",
    ),
    (
        "space unknown type",
        ["--kind", "hyperparameters", "--space", "SPACE"],
        "parameters:\n  algo.ppo.gamma: {type: real, low: 0.9, high: 0.99}\n",
        "'type'",
    ),
    (
        "space not a mapping",
        ["--kind", "hyperparameters", "--space", "SPACE"],
        "- 1\n",
        "'parameters'",
    ),
    (
        "unknown gain",
        ["--kind", "gains", "--space", "SPACE"],
        "parameters:\n  gain: {type: float, low: 0.1, high: 1}\n",
        "not a gain of los",
    ),
    (
        "gain beyond actuator limit",
        ["--kind", "gains", "--space", "SPACE"],
        "parameters:\n  max_joint_offset_deg: {type: float, low: 10, high: 60}\n",
        "actuator limit",
    ),
    (
        "controller of another robot",
        ["--kind", "gains", "--space", "SPACE", "--controller", "lqr"],
        "parameters:\n  max_force: {type: float, low: 0.1, high: 1}\n",
        "--controller",
    ),
    (
        "unreachable storage",
        ["--storage", "postgresql://postgres@127.0.0.1:1/none"],
        None,
        "cannot open",
    ),
    ("unknown storage scheme", ["--storage", "nosuchdb://x"], None, "--storage nosuchdb://x"),
    ("metric without direction", ["--metric", "energy_j"], None, "--direction"),
    ("space for a seeds study", ["--space", "SPACE"], "parameters: {}\n", "--space"),
    ("bad config override", ["--set", "algo.ppo.n_step=3"], None, "algo.ppo.n_step"),
    ("zero seeds", ["--seeds", "0"], None, "--seeds 0"),
    ("statistic of a seeds study", ["--statistic", "median"], None, "--statistic is for"),
    (
        "unknown statistic",
        ["--kind", "gains", "--space", "SPACE", "--statistic", "mode"],
        "parameters:\n  heading_gain: {type: float, low: 0.1, high: 1}\n",
        "--statistic mode",
    ),
    (
        "limit without penalty",
        ["--kind", "gains", "--space", "SPACE", "--limit", "energy_per_m_j=60"],
        "parameters:\n  heading_gain: {type: float, low: 0.1, high: 1}\n",
        "--penalty",
    ),
    (
        "limit not a number",
        ["--kind", "gains", "--space", "SPACE", "--limit", "energy_per_m_j", "--penalty", "1"],
        "parameters:\n  heading_gain: {type: float, low: 0.1, high: 1}\n",
        "METRIC=MAX",
    ),
    (
        "episodes reach the held-out seeds",
        ["--kind", "gains", "--space", "SPACE", "--set", "experiment.seed=80000"],
        "parameters:\n  heading_gain: {type: float, low: 0.1, high: 1}\n",
        "held-out",
    ),
]


@pytest.mark.parametrize(
    ("label", "args", "space", "names"), BAD_INPUTS, ids=[b[0] for b in BAD_INPUTS]
)
def test_bad_input_exits_2_with_one_line(label, args, space, names, tmp_path, capsys):
    if space is not None:
        (tmp_path / "space.yaml").write_text(space)
        args = [str(tmp_path / "space.yaml") if a == "SPACE" else a for a in args]
    assert sweep.main(study_args("bad", tmp_path, *args)) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and names in err, err
    assert not (tmp_path / "bad" / "trial-0000").exists()


def test_unknown_metric_stops_the_study_with_one_line(tmp_path):
    space = tmp_path / "gains.yaml"
    space.write_text("parameters:\n  heading_gain: {type: float, low: 0.1, high: 2.0}\n")
    args = study_args(
        "metric",
        tmp_path,
        "--kind",
        "gains",
        "--space",
        str(space),
        "--trials",
        "3",
        "--metric",
        "speed",
        "--direction",
        "maximize",
    )
    result = subprocess.run(
        [sys.executable, str(ROOT / "sweep.py"), *args],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert result.returncode == 2 and "Traceback" not in result.stderr
    errors = [line for line in result.stderr.splitlines() if "error" in line]
    assert len(errors) == 1 and "--metric speed" in errors[0] and "mean_return" in errors[0]


def test_cli_usage_error_is_one_line():
    result = subprocess.run(
        [sys.executable, str(ROOT / "sweep.py"), "--config", str(SMOKE)],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1
    assert "--study" in result.stderr


def test_every_option_is_documented():
    docs = (ROOT / "docs" / "sweeps.md").read_text()
    options = [o for a in sweep._parser()._actions for o in a.option_strings if o.startswith("--")]
    missing = [o for o in options if o != "--help" and o not in docs]
    assert len(options) > 15 and not missing, missing


def test_stop_signal_to_the_jobs_parent_reaches_every_worker(tmp_path):
    """SIGTERM to ``--jobs 2`` (started as a background job, SIGINT ignored): both workers stop,
    re-enqueue their trials and exit, the parent exits 143 and leaves no process behind."""
    args = study_args(
        "stopped", tmp_path, "--seeds", "2", "--jobs", "2", "--set", "train.total_timesteps=1000000"
    )
    parent = subprocess.Popen(
        [sys.executable, str(ROOT / "sweep.py"), *args],
        cwd=tmp_path,
        env={**os.environ, "OMP_NUM_THREADS": "1"},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN),
    )
    try:
        runs = tmp_path / "stopped"
        deadline = time.monotonic() + 180
        while len(list(runs.glob("trial-*/seed-*/checkpoints/*/state.json"))) < 2:
            assert time.monotonic() < deadline, "the workers never started training"
            time.sleep(0.2)
        parent.send_signal(signal.SIGTERM)
        _, err = parent.communicate(timeout=120)
    finally:
        if parent.poll() is None:
            parent.kill()
        workers = subprocess.run(["pgrep", "-f", f"sweep.py.*{tmp_path}"], capture_output=True)
        for pid in workers.stdout.split():
            os.kill(int(pid), signal.SIGKILL)  # never leave a worker behind, even on failure
    assert parent.returncode == 128 + signal.SIGTERM, err
    assert "stopped by SIGTERM" in err
    study = load("stopped", sqlite_url(tmp_path, "stopped"))
    assert [t.state for t in study.trials].count(TrialState.COMPLETE) == 0
    assert TrialState.RUNNING not in [t.state for t in study.trials]
    assert not workers.stdout.split(), f"workers still running after the parent: {workers.stdout}"
