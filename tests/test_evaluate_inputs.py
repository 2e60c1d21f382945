"""evaluate.py's argument checks (one line on stderr and exit code 2 before any work) and its
stop on a signal."""

from __future__ import annotations

import signal

import pytest

import evaluate
from tests.trainer_process import background_job, wait_for

BAD_ARGUMENTS = {
    "out is a file": ["--controller", "los", "--out", "{a_file}"],
    "max seconds inf": ["--controller", "lqr", "--max-seconds", "inf"],
    "max seconds nan": ["--controller", "lqr", "--max-seconds", "nan"],
    "max seconds negative": ["--controller", "lqr", "--max-seconds", "-3"],
    "max seconds zero": ["--controller", "lqr", "--max-seconds", "0"],
    "zero episodes": ["--controller", "los", "--episodes", "0"],
    "negative episodes": ["--controller", "los", "--episodes", "-2"],
    "fractional episodes": ["--controller", "los", "--episodes", "1.5"],
    "run pointer to nothing": ["--run", "{dangling_pointer}"],
    "action noise negative": ["--controller", "lqr", "--action-noise", "-0.5"],
    "action noise zero": ["--controller", "lqr", "--action-noise", "0"],
    "action noise nan": ["--controller", "lqr", "--action-noise", "nan"],
}


@pytest.mark.parametrize("case", list(BAD_ARGUMENTS))
def test_bad_argument_exits_2_with_one_line(case, tmp_path, capsys):
    a_file = tmp_path / "report.txt"
    a_file.write_text("not a folder")
    dangling = tmp_path / "latest"
    dangling.write_text("20200101-000000\n")
    argv = [a.format(a_file=a_file, dangling_pointer=dangling) for a in BAD_ARGUMENTS[case]]
    with pytest.raises(SystemExit) as exit_info:
        code = evaluate.main(argv)
        raise SystemExit(code)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "error" in err and "Traceback" not in err, err
    assert a_file.read_text() == "not a folder"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["latest", "report.txt"]


def test_model_help_says_loading_executes_code(capsys):
    with pytest.raises(SystemExit):
        evaluate.main(["--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert "executes code" in help_text and "sources you trust" in help_text


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_signal_stops_an_evaluation_with_one_line(signum, tmp_path):
    out = tmp_path / "report"
    args = ["--controller", "los", "--suite", "paper", "--episodes", "5", "--out", str(out)]
    with background_job("evaluate.py", args, tmp_path) as proc:
        wait_for(out.exists, proc, timeout=120)  # the suite is running
        proc.send_signal(signum)
        _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signum
    name = signal.Signals(signum).name
    assert (
        err.strip().splitlines()[-1]
        == f"evaluate.py: stopped by {name} before the report was finished"
    )
    assert "Traceback" not in err
