"""Studies on Optuna: seeds, hyperparameter searches and baseline gains (``sweep.py`` is the CLI).

One module per job: :mod:`sweeps.space` reads a search-space file, :mod:`sweeps.study` defines a
study and opens its storage, :mod:`sweeps.worker` claims and runs trials (heartbeat, retries),
:mod:`sweeps.trials` is what one trial does (train, or roll out a paper controller),
:mod:`baselines.gains` lists the controllers' tunable gains, :mod:`sweeps.summary` writes the
results. The whole design is in ``docs/sweeps.md``.
"""


class SweepError(Exception):
    """Bad sweep input (flags, search-space file, storage): the message is one line."""
