"""Learning curves over seeds (evaluation/curves.py): binning, the band, inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats
from torch.utils.tensorboard import SummaryWriter

from evaluation.curves import binned_band, main


def _run(folder, values_by_step):
    writer = SummaryWriter(str(folder / "tb" / "PPO_1"))
    for step, value in values_by_step.items():
        writer.add_scalar("task/energy_per_m_j", value, step)
    writer.close()
    return folder


def test_runs_logged_at_other_steps_share_the_bins_and_a_t_band(tmp_path):
    a = _run(tmp_path / "a", {10: 1.0, 30: 3.0, 60: 5.0, 90: 7.0})  # bins [0,50) [50,100]
    b = _run(tmp_path / "b", {20: 4.0, 70: 8.0, 100: 9.0})
    band = binned_band([a, b], "task/energy_per_m_j", bins=2)  # up to the shorter run: 90
    np.testing.assert_allclose(band["steps"], [22.5, 67.5])
    np.testing.assert_allclose(band["mean"], [(2.0 + 4.0) / 2, (6.0 + 8.0) / 2])
    half = stats.t.ppf(0.975, 1) * np.std([2.0, 4.0], ddof=1) / math.sqrt(2)
    np.testing.assert_allclose(band["half"], [half, half])


def test_the_command_writes_the_figure_and_names_a_missing_scalar(tmp_path, capsys):
    runs = [_run(tmp_path / f"s{k}", {s: float(s + k) for s in range(0, 100, 10)}) for k in (0, 1)]
    out = tmp_path / "curves.png"
    args = ["--tag", "task/energy_per_m_j", "--level", "task/energy_per_m_j:los=50", "--out"]
    assert main([*args, str(out), *map(str, runs)]) == 0 and out.stat().st_size > 1000
    assert main(["--tag", "task/nothing", "--out", str(out), *map(str, runs)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no TensorBoard scalar 'task/nothing'" in err[0]


@pytest.mark.parametrize("level", ["los=50", "task/x:los=inf", "task/x:los=abc"])
def test_a_bad_level_is_one_line(tmp_path, capsys, level):
    with pytest.raises(SystemExit) as exit_info:
        main(["--tag", "t", "--level", level, "--out", str(tmp_path / "x.png"), str(tmp_path)])
    assert exit_info.value.code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
