"""evaluate.py --gains FILE: a paper controller with tuned gains (a gains study's gains.json)
beside its paper gains, and one-line errors for a bad file."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import pytest

import evaluate
from agents.rollout import rollout
from baselines.gains import GAINS, check_gains, read_gains
from baselines.los import LOSPolicy

ROOT = Path(__file__).resolve().parents[1]


def write(path, document) -> str:
    path.write_text(document if isinstance(document, str) else json.dumps(document))
    return str(path)


BAD_FILES = {
    "no such file": (None, "no such file"),
    "not JSON": ("{look_ahead", "not a JSON file"),
    "not an object": ([1, 2], "expected an object"),
    "no gains": ({"controller": "los"}, "expected an object"),
    "unknown controller": ({"controller": "pid", "gains": {}}, "'pid'"),
    "unknown gain": ({"controller": "los", "gains": {"delta": 0.4}}, "'delta' is not a gain"),
    "gain not a number": ({"controller": "los", "gains": {"heading_gain": "1"}}, "numbers"),
    "beyond the actuator limit": (
        {"controller": "los", "gains": {"max_joint_offset_deg": 60.0}},
        "actuator limit",
    ),
    "gains of another controller": ({"controller": "ilos", "gains": {}}, "not of --controller"),
}


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_a_bad_gains_file_exits_2_with_one_line(case, tmp_path, capsys):
    document, message = BAD_FILES[case]
    path = tmp_path / "gains.json"
    if document is not None:
        write(path, document)
    argv = ["--controller", "los", "--gains", str(path), "--out", str(tmp_path / "out")]
    assert evaluate.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err and "--gains" in err, err
    assert not (tmp_path / "out").exists()


def test_gains_with_a_run_are_the_baseline_not_beside_another(tmp_path, capsys):
    path = write(tmp_path / "los-short.json", {"controller": "los", "gains": {}})
    run = ROOT / "pretrained" / "snake_steer_ppo"
    argv = ["--run", str(run), "--gains", path, "--baseline", "ilos", "--out", str(tmp_path)]
    assert evaluate.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "drop --baseline" in err, err


def test_tuned_los_runs_beside_the_paper_gains(tmp_path, capsys):
    """The tuned controller is named after its file, compared with the paper gains, and its
    episodes are those of LOS with the file's gains (an independent rollout)."""
    path = write(
        tmp_path / "los-short.json", {"controller": "los", "gains": {"look_ahead_distance": 0.4}}
    )
    out = tmp_path / "report"
    argv = ["--controller", "los", "--gains", path, "--suite", "randomized", "--max-seconds", "20"]
    assert evaluate.main([*argv, "--out", str(out)]) == 0, capsys.readouterr().err
    doc = json.loads((out / "metrics.json").read_text())
    assert list(doc["controllers"]) == ["los-short", "los"] and doc["baseline"] == "los"
    assert "tuned gains (look_ahead_distance=0.4)" in doc["controllers"]["los-short"]["description"]
    scenario = doc["scenarios"][0]
    env = gym.make("SnakePathFollowing-v0", **scenario["env_kwargs"])
    for name, policy in (
        ("los-short", LOSPolicy(env, look_ahead_distance=0.4)),
        ("los", LOSPolicy(env)),
    ):
        (episode,) = doc["results"][name][scenario["name"]]["episodes"]
        expected = rollout(env, policy, seed=episode["seed"]).metrics
        assert episode["mean_abs_cross_track_m"] == pytest.approx(
            expected["mean_abs_cross_track_m"]
        )
    first = doc["results"]["los-short"][scenario["name"]]["episodes"][0]
    paper = doc["results"]["los"][scenario["name"]]["episodes"][0]
    assert first["mean_abs_cross_track_m"] != paper["mean_abs_cross_track_m"]  # other gains


@pytest.mark.parametrize(
    "path", sorted(ROOT.glob("baselines/tuned/*/*-tuned.json")), ids=lambda p: p.parent.name
)
def test_every_shipped_gains_file_drives_the_env_it_was_tuned_on(path):
    name, gains = read_gains(path)
    env = json.loads(path.read_text())["env"]
    check_gains(name, gains, env["id"], env["kwargs"])  # raises on a gain the controller refuses
    assert gains and name in GAINS
