"""evaluate.py --physics and the snake's sim2sim suite (both physics side by side, the gap)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import evaluate
from envs.snake.task import ANALYTIC_ONLY, physics_overrides
from robots.snake import SUITES

TRIALS = [s.name for s in SUITES["paper"]]


def _run(argv: list[str], capsys) -> tuple[int, str]:
    try:
        code = evaluate.main(argv)
    except SystemExit as exc:
        code = exc.code
    return code, capsys.readouterr().err


def test_sim2sim_suite_pairs_every_paper_trial_with_both_physics():
    names = [s.name for s in SUITES["sim2sim"]]
    assert names == [f"{t}@{p}" for t in TRIALS for p in ("analytic", "mujoco")]
    for scenario in SUITES["sim2sim"]:
        trial = next(s for s in SUITES["paper"] if scenario.name.startswith(s.name + "@"))
        assert scenario.seed == trial.seed
        assert scenario.overrides["fluid_randomization"] == 0.0
    # A run's analytic-only arguments are reset on MuJoCo, kept on the analytic physics.
    assert physics_overrides("mujoco") == {"physics": "mujoco", **ANALYTIC_ONLY}
    assert physics_overrides("analytic") == {"physics": "analytic"}


@pytest.mark.slow
def test_los_on_both_physics_and_the_transfer_gap(tmp_path, capsys):
    """LOS converges on all six trials in both physics, on MuJoCo's later on the first trial
    (measured 19.7 s against 14.4 s analytic); the gap is MuJoCo - analytic of the
    per-scenario metrics, in metrics.json and report.md."""
    out = tmp_path / "s2s"
    argv = ["--controller", "los", "--suite", "sim2sim", "--max-seconds", "45"]
    assert _run([*argv, "--out", str(out)], capsys)[0] == 0
    doc = json.loads((out / "metrics.json").read_text())
    gaps = doc["transfer_gap"]["los"]
    assert sorted(gaps) == sorted(TRIALS)
    for trial, row in gaps.items():
        conv = row["convergence_time_s"]
        assert conv["analytic"] is not None and conv["mujoco"] is not None, trial
        assert conv["gap"] == pytest.approx(conv["mujoco"] - conv["analytic"])
        energy = row["energy_per_m_j"]
        assert energy["relative_gap"] == pytest.approx(energy["gap"] / energy["analytic"])
    assert gaps[TRIALS[0]]["convergence_time_s"]["gap"] > 2.0
    assert "## Transfer gap (MuJoCo - analytic)" in (out / "report.md").read_text()


def test_physics_flag_runs_a_suite_on_mujoco(tmp_path, capsys):
    """The same suite on each physics (5 s episodes): the physics is recorded, and the first
    trial's robot swims a different path on each (the converged times differ,
    test_los_on_both_physics_and_the_transfer_gap)."""
    paths = {}
    for physics in ("analytic", "mujoco"):
        out = tmp_path / physics
        argv = ["--controller", "los", "--suite", "paper", "--physics", physics]
        assert _run([*argv, "--max-seconds", "5", "--out", str(out)], capsys)[0] == 0
        doc = json.loads((out / "metrics.json").read_text())
        assert doc["env_kwargs"]["physics"] == physics
        metrics = doc["results"]["los"][TRIALS[0]]["metrics"]
        paths[physics] = (
            metrics["mean_abs_cross_track_m"]["mean"],
            metrics["energy_per_m_j"]["mean"],
        )
    assert paths["mujoco"] != pytest.approx(paths["analytic"], rel=1e-3)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--controller", "lqr", "--physics", "mujoco"], "--physics: BatoidWaypoint-v0 has one"),
        (
            ["--controller", "los", "--physics", "mujoco", "--suite", "sim2sim"],
            "--physics: suite sim2sim sets its scenarios' physics",
        ),
        (["--controller", "los", "--physics", "bullet"], "--physics"),
    ],
)
def test_bad_physics_exits_2_with_one_line(argv, message, tmp_path, capsys):
    code, err = _run([*argv, "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.slow
def test_video_on_mujoco_physics_is_mujocos_picture_as_gif_and_mp4(tmp_path, capsys):
    """--video on MuJoCo physics: MuJoCo's renderer (640 x 480 frames that change as the robot
    swims) written as GIF and MP4, both listed in metrics.json."""
    import imageio.v3 as iio

    out = tmp_path / "video"
    argv = ["--controller", "los", "--physics", "mujoco", "--suite", "paper"]
    assert _run([*argv, "--max-seconds", "3", "--video", "--out", str(out)], capsys)[0] == 0
    videos = json.loads((out / "metrics.json").read_text())["files"]["videos"]
    assert set(videos) == {"los", "los (mp4)"}
    for path in videos.values():
        frames = iio.imread(out / path, index=None)
        assert frames.shape[0] >= 5 and frames.shape[1:3] == (480, 640)
        assert np.abs(frames[-1].astype(float) - frames[0]).mean() > 0.5
