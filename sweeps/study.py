"""A study: its definition (what every trial runs), its storage, and its one-time set-up.

The definition (kind, resolved config, search space, objective, seeds, number of trials,
controller) is written once into the study's user attributes by the worker that creates the
study; every other worker, on any machine, loads it from there and must bring the same one.

Exactly-once trials, also with many workers on one PostgreSQL database: the creating worker
enqueues every trial of the study before it marks the study ready (seeds: one trial per seed
with the seed fixed; searches: empty slots that the sampler fills when a worker claims them),
and workers only ever claim an enqueued trial by switching it from WAITING to RUNNING, which
the storage does atomically (a row lock in PostgreSQL; in SQLite the database lock, taken at
the start of every transaction, see :func:`_serialize_sqlite`). No worker
creates trials of its own, so no two can run the same one and the study has exactly the
trials it was defined with (:mod:`sweeps.worker`).
"""

from __future__ import annotations

import random
import time
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import optuna
from optuna.exceptions import DuplicatedStudyError, ExperimentalWarning
from optuna.storages import RetryHeartbeatStaleTrialCallback

from sweeps import SweepError

KINDS = ("seeds", "hyperparameters", "gains")
MAX_RETRIES = 2  # re-runs of a trial whose worker died (heartbeat stale) before it is given up
SETUP_TIMEOUT_S = 60.0  # how long a joining worker waits for the creator to enqueue the trials
SCHEMA_ATTEMPTS = 5  # tries to open a database whose tables another worker is creating


@dataclass
class StudyDefinition:
    """Everything a trial needs, stored with the study (JSON-compatible fields only)."""

    kind: str
    config: dict[str, Any]  # the resolved config (every default filled in)
    metric: str  # a key of the periodic evaluation (TensorBoard eval/<metric>)
    direction: str  # "maximize" or "minimize"
    seeds: list[int]  # seeds kind: one trial per seed; else every trial averages over them
    trials: int
    space: dict[str, Any] = field(default_factory=dict)  # name -> range (sweeps.space)
    controller: str | None = None  # gains kind: los, ilos or lqr
    pruning: bool = True
    first_trial: dict[str, Any] = field(default_factory=dict)  # fixed params of trial 0
    # gains kind, the objective over the trial's episodes (sweeps.trials.gains_objective):
    statistic: str = "mean"  # "mean" or "median" of the metric over the episodes
    missing: float | None = None  # the metric of an episode without one (None: left out)
    limits: dict[str, float] = field(default_factory=dict)  # metric -> max of its mean
    penalty: float = 0.0  # added per unit of relative excess over a limit

    def first_difference(self, other: StudyDefinition) -> str | None:
        """The first field (dotted path) where ``other`` differs, or None."""
        return _first_difference(asdict(self), asdict(other), "")

    def enqueued_params(self) -> list[dict[str, Any]]:
        """The fixed parameters of each trial, in order."""
        if self.kind == "seeds":
            return [{"seed": s} for s in self.seeds]
        return [dict(self.first_trial)] + [{} for _ in range(self.trials - 1)]


def _first_difference(a: Any, b: Any, path: str) -> str | None:
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            where = f"{path}.{key}" if path else str(key)
            if key not in a or key not in b:
                return where
            found = _first_difference(a[key], b[key], where)
            if found:
                return found
        return None
    return None if a == b else path or "(root)"


def default_storage_url(runs_dir: Path, study: str) -> str:
    """A SQLite file in the study's runs folder: ``runs/<study>/study.db``."""
    path = (runs_dir / study / "study.db").resolve()
    path.parent.mkdir(parents=True, exist_ok=True)
    return f"sqlite:///{path}"


def _display_url(url: str) -> str:
    try:
        import sqlalchemy

        return sqlalchemy.engine.make_url(url).render_as_string(hide_password=True)
    except Exception:  # noqa: BLE001 (an unparsable URL is shown as given)
        return url


def database_url(url: str) -> str:
    """``url`` with psycopg2 as the driver of a ``postgresql://`` URL that names none
    (SQLAlchemy 2.1's own default is psycopg 3; the project installs psycopg2-binary)."""
    return (
        "postgresql+psycopg2://" + url.removeprefix("postgresql://")
        if url.startswith("postgresql://")
        else url
    )


def _serialize_sqlite(engine) -> None:
    """Make every SQLite transaction take the write lock when it begins (``BEGIN IMMEDIATE``).

    Python's sqlite3 begins a transaction only before the first write, so the read-then-write
    of a claim (is the trial WAITING? then set it RUNNING) of two processes can interleave and
    both would claim the trial (tests/test_sweep.py races four processes for it). With the lock
    taken first the transactions run one after the other. This is SQLAlchemy's documented
    pysqlite recipe (no implicit BEGIN, emit our own), with IMMEDIATE.
    """
    import sqlalchemy

    @sqlalchemy.event.listens_for(engine, "connect")
    def _no_implicit_begin(dbapi_connection, connection_record) -> None:
        dbapi_connection.isolation_level = None

    @sqlalchemy.event.listens_for(engine, "begin")
    def _begin_immediate(connection) -> None:
        connection.exec_driver_sql("BEGIN IMMEDIATE")

    engine.dispose()  # connections opened before the listeners existed


def open_storage(url: str, heartbeat_s: int) -> optuna.storages.RDBStorage:
    """The study database (SQLite, PostgreSQL, MySQL: any SQLAlchemy URL) with heartbeats.

    A worker's running trial sends a heartbeat every ``heartbeat_s`` seconds; one that has not
    for ``3 * heartbeat_s`` is failed by the next worker that looks and re-enqueued with the
    same parameters (up to :data:`MAX_RETRIES` times). Connection problems exit with one line.
    """
    import sqlalchemy.exc

    engine_kwargs: dict[str, Any] = {"pool_pre_ping": True}
    if url.startswith("sqlite"):
        engine_kwargs["connect_args"] = {"timeout": 60}  # several local workers share the file
    elif url.startswith("postgresql"):
        engine_kwargs["connect_args"] = {"connect_timeout": 10}
    for attempt in range(SCHEMA_ATTEMPTS):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ExperimentalWarning)
                storage = optuna.storages.RDBStorage(
                    database_url(url),
                    engine_kwargs=engine_kwargs,
                    heartbeat_interval=heartbeat_s,
                    grace_period=3 * heartbeat_s,
                    heartbeat_stale_trial_callback=RetryHeartbeatStaleTrialCallback(
                        max_retry=MAX_RETRIES
                    ),
                )
            if url.startswith("sqlite"):
                _serialize_sqlite(storage.engine)
            return storage
        except sqlalchemy.exc.IntegrityError:
            # Workers that start together on an empty database all create its tables; the
            # losers of that race see a duplicate key and find the tables there on a retry.
            if attempt == SCHEMA_ATTEMPTS - 1:
                raise SweepError(
                    f"--storage {_display_url(url)}: cannot create the tables"
                ) from None
            time.sleep(0.2 + random.random())
        except (sqlalchemy.exc.SQLAlchemyError, optuna.exceptions.StorageInternalError) as exc:
            cause = str(getattr(exc, "orig", None) or exc).strip().splitlines()[0]
            raise SweepError(f"--storage {_display_url(url)}: cannot open ({cause})") from None
        except ImportError as exc:
            raise SweepError(f"--storage {_display_url(url)}: no database driver ({exc})") from None
    raise AssertionError("unreachable")


def _sampler(definition: StudyDefinition, seed: int | None) -> optuna.samplers.BaseSampler:
    if definition.kind == "seeds":  # every parameter is fixed by the enqueued trials
        return optuna.samplers.RandomSampler(seed=seed)
    return optuna.samplers.TPESampler(seed=seed)


def _pruner(definition: StudyDefinition) -> optuna.pruners.BasePruner:
    if definition.kind == "seeds" or not definition.pruning:
        return optuna.pruners.NopPruner()
    # Median rule: stop a trial whose intermediate value is worse than the median of the
    # earlier trials' at the same step, once two trials have finished.
    return optuna.pruners.MedianPruner(n_startup_trials=2, n_warmup_steps=0)


def load_definition(storage: optuna.storages.BaseStorage, name: str) -> StudyDefinition:
    """The definition of an existing study (for ``--summary``)."""
    try:
        study = optuna.load_study(study_name=name, storage=storage)
    except KeyError:
        names = optuna.get_all_study_names(storage)
        raise SweepError(f"--study {name}: no such study in the storage (found {names})") from None
    data = study.user_attrs.get("definition")
    if data is None:
        raise SweepError(f"--study {name}: not a sweep.py study (no definition stored)")
    return StudyDefinition(**data)


def open_study(
    storage: optuna.storages.BaseStorage,
    name: str,
    definition: StudyDefinition | None,
    sampler_seed: int | None = None,
) -> tuple[optuna.Study, StudyDefinition]:
    """Create the study (and enqueue its trials) or join it; ``definition=None`` only loads."""
    if definition is None:
        definition = load_definition(storage, name)
        return _load(storage, name, definition, sampler_seed), definition
    try:
        study = optuna.create_study(
            study_name=name,
            storage=storage,
            direction=definition.direction,
            sampler=_sampler(definition, sampler_seed),
            pruner=_pruner(definition),
        )
    except DuplicatedStudyError:
        return _join(storage, name, definition, sampler_seed), definition
    study.set_user_attr("definition", asdict(definition))
    for params in definition.enqueued_params():
        study.enqueue_trial(params)
    study.set_user_attr("ready", True)
    return study, definition


def _load(storage, name: str, definition: StudyDefinition, sampler_seed: int | None):
    return optuna.load_study(
        study_name=name,
        storage=storage,
        sampler=_sampler(definition, sampler_seed),
        pruner=_pruner(definition),
    )


def _join(storage, name: str, definition: StudyDefinition, sampler_seed: int | None):
    study = _load(storage, name, definition, sampler_seed)
    deadline = time.monotonic() + SETUP_TIMEOUT_S
    while not study.user_attrs.get("ready"):
        if time.monotonic() > deadline:
            raise SweepError(
                f"--study {name}: the study exists but its trials were never enqueued (its "
                "creating worker stopped during set-up); choose another --study name"
            )
        time.sleep(0.5)
    stored = StudyDefinition(**study.user_attrs["definition"])
    difference = stored.first_difference(definition)
    if difference is not None:
        raise SweepError(
            f"--study {name}: exists with a different definition ({difference} differs); "
            "run the same command as its other workers, or choose another --study name"
        )
    return study
