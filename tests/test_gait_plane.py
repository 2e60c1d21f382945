"""python -m evaluation.gait_plane: the plane's points over seeds (by hand) and both figures."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from matplotlib.image import imread
from scipy import stats

from evaluation.gait_plane import WAVE_SERIES, baseline_points, main, plot_trace, seed_points

ROOT = Path(__file__).resolve().parents[1]
SPEEDS = {"speed-0.045": 0.045, "speed-0.100": 0.1}


def _document(policy: dict[str, list[tuple[float, float]]], baseline=None) -> dict:
    """A minimal metrics.json: per scenario the (steady speed, steady J/m) of each episode."""

    def episodes(pairs):
        return [
            {
                "seed": k,
                "steady_state_along_path_speed_m_s": v,
                "steady_state_energy_per_m_j": e,
            }
            for k, (v, e) in enumerate(pairs)
        ]

    results = {"policy": {name: {"episodes": episodes(p)} for name, p in policy.items()}}
    if baseline:
        results["los-sweep"] = {n: {"episodes": episodes(p)} for n, p in baseline.items()}
    return {
        "suite": "gait-modulation",
        "scenarios": [
            {"name": n, "seeds": [0, 1], "env_kwargs": {"commanded_speed": SPEEDS[n]}}
            for n in policy
        ],
        "results": results,
    }


def _write(tmp_path: Path, documents: list[dict]) -> list[Path]:
    paths = []
    for k, document in enumerate(documents):
        path = tmp_path / f"seed-{k}.json"
        path.write_text(json.dumps(document))
        paths.append(path)
    return paths


SEEDS = [
    {"speed-0.045": [(0.040, 20.0), (0.044, 22.0)], "speed-0.100": [(0.09, 40.0), (0.11, 44.0)]},
    {"speed-0.045": [(0.046, 24.0), (0.046, 24.0)], "speed-0.100": [(0.10, 38.0), (0.10, 38.0)]},
]


def test_points_are_seed_means_with_a_t_interval_over_seeds(tmp_path):
    points = seed_points(_write(tmp_path, [_document(s) for s in SEEDS]))
    slow, fast = points
    assert slow["commanded_speed"] == 0.045 and fast["scenario"] == "speed-0.100"
    # Seed means: speeds 0.042 and 0.046, energies 21 and 24 at the slow speed.
    assert slow["speed_per_seed"] == pytest.approx([0.042, 0.046])
    assert slow["speed"] == pytest.approx(0.044)
    assert slow["energy"] == pytest.approx(22.5)
    # Two seeds: t(0.975, 1) * s / sqrt(2), s the sample std of (21, 24) = 3 / sqrt(2).
    assert slow["energy_half"] == pytest.approx(stats.t.ppf(0.975, 1) * 1.5)
    assert fast["energy_per_seed"] == pytest.approx([42.0, 38.0])
    assert fast["speed_half"] == pytest.approx(0.0, abs=1e-12)  # both seeds at 0.1 m/s
    (one,) = seed_points(_write(tmp_path, [_document({"speed-0.045": SEEDS[0]["speed-0.045"]})]))
    assert one["energy_half"] is None  # one seed: no interval


def test_baselines_are_their_episode_means(tmp_path):
    doc = _document(SEEDS[0], baseline=SEEDS[1])
    (path,) = _write(tmp_path, [doc])
    points = baseline_points([path])
    assert list(points) == ["los-sweep"]
    assert points["los-sweep"][0] == pytest.approx((0.046, 24.0))
    assert points["los-sweep"][1] == pytest.approx((0.10, 38.0))


def test_the_plane_is_written(tmp_path, capsys):
    sweep = {
        "points": [
            {"speed_m_s": 0.03, "energy_per_m_j": 20.0},
            {"speed_m_s": 0.1, "energy_per_m_j": 45.0},
        ],
        "front": [
            {"speed_m_s": 0.03, "energy_per_m_j": 20.0},
            {"speed_m_s": 0.1, "energy_per_m_j": 40.0},
        ],
    }
    (tmp_path / "sweep.json").write_text(json.dumps(sweep))
    seeds = _write(tmp_path, [_document(s, baseline=SEEDS[1]) for s in SEEDS])
    out = tmp_path / "plane.png"
    assert (
        main(
            ["plane", *map(str, seeds), "--sweep", str(tmp_path / "sweep.json"), "--out", str(out)]
        )
        == 0
    )
    assert imread(out).shape[0] > 100
    assert "speed-0.045: speed 0.0440 m/s" in capsys.readouterr().out


def test_the_trace_of_the_pretrained_policy_is_written(tmp_path):
    out = tmp_path / "trace.png"
    run = ROOT / "pretrained" / "snake_gait_ppo"
    assert main(["trace", "--run", str(run), "--max-seconds", "2", "--out", str(out)]) == 0
    assert imread(out).shape[1] > 300


def test_the_trace_plots_the_waves_shape_beside_omega_and_alpha(tmp_path, monkeypatch):
    """A policy that shapes the wave (modulate_wave) has its delta and tapers drawn on the
    gait panel, in degrees."""
    import matplotlib.axes
    import numpy as np

    t = np.arange(0.0, 5.0, 0.1)
    series = {
        "time": t,
        "omega": np.full_like(t, 2.0),
        "alpha": np.full_like(t, 0.5),
        "joint_offset": np.zeros_like(t),
        "filtered_path_speed": np.full_like(t, 0.1),
        "commanded_speed": np.full_like(t, 0.1),
        **{k: np.full_like(t, 0.1 * (i + 1)) for i, k in enumerate(WAVE_SERIES)},
    }
    labels = []
    plot = matplotlib.axes.Axes.plot

    def recording_plot(self, *args, **kwargs):
        labels.append((kwargs.get("label"), np.asarray(args[1])[0]))
        return plot(self, *args, **kwargs)

    monkeypatch.setattr(matplotlib.axes.Axes, "plot", recording_plot)
    out = tmp_path / "trace.png"
    plot_trace(out, {"speed-0.100": series}, "wave")
    assert imread(out).shape[1] > 300
    drawn = dict(labels)
    for i, key in enumerate(WAVE_SERIES):
        assert drawn[f"{key} [deg]"] == pytest.approx(np.degrees(0.1 * (i + 1)))


def test_an_evaluation_without_commanded_speeds_fails_with_one_line(tmp_path, capsys):
    doc = _document(SEEDS[0])
    for scenario in doc["scenarios"]:
        scenario["env_kwargs"] = {}
    (path,) = _write(tmp_path, [doc])
    assert main(["plane", str(path), "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "has no commanded speed" in err[0]
