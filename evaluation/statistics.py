"""Uncertainty of the evaluation's numbers: bootstrap confidence intervals and verdicts.

Every controller runs the same episodes (same scenarios, same seeds), so subject and baseline
are compared *paired*, episode by episode (Agarwal et al., "Deep RL at the edge of the
statistical precipice", NeurIPS 2021, for the probability of improvement):

- the 95 % confidence interval of a mean (or a median): percentile bootstrap over episodes
  (``scipy.stats.bootstrap``, :data:`RESAMPLES` resamples, fixed seed);
- the difference subject - baseline: the mean of the paired differences with its paired
  bootstrap interval; the verdict is ``better`` or ``worse`` when that interval excludes 0
  (in the metric's better direction), else ``no significant difference``;
- the probability of improvement: the fraction of paired episodes on which the subject is
  better (ties count one half).

Episodes where either controller has no value (e.g. no convergence time) are left out of the
pair; the ``converged`` rate carries that information.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.stats import bootstrap
from scipy.stats import t as t_distribution

CONFIDENCE = 0.95
RESAMPLES = 2000
SEED = 0  # the bootstrap's own seed: the same episodes give the same intervals


def _interval(samples: tuple[np.ndarray, ...], statistic) -> list[float] | None:
    if len(samples[0]) < 2:
        return None
    result = bootstrap(
        samples,
        statistic,
        paired=len(samples) > 1,
        vectorized=True,
        n_resamples=RESAMPLES,
        confidence_level=CONFIDENCE,
        method="percentile",
        rng=np.random.default_rng(SEED),
    )
    return [float(result.confidence_interval.low), float(result.confidence_interval.high)]


def _mean(x: np.ndarray, axis: int = -1) -> np.ndarray:
    return np.mean(x, axis=axis)


def _median(x: np.ndarray, axis: int = -1) -> np.ndarray:
    return np.median(x, axis=axis)


def _mean_difference(x: np.ndarray, y: np.ndarray, axis: int = -1) -> np.ndarray:
    return np.mean(x, axis=axis) - np.mean(y, axis=axis)


def t_half_width(values) -> float | None:
    """Half-width of the 95 % Student-t interval of the mean of independent replicates (e.g.
    training seeds, whose spread a bootstrap over so few would understate); None below 2."""
    x = np.asarray(values, dtype=float)
    if len(x) < 2:
        return None
    return float(t_distribution.ppf(0.5 + CONFIDENCE / 2, len(x) - 1) * np.std(x, ddof=1)) / (
        math.sqrt(len(x))
    )


def mean_interval(values: list[float]) -> list[float] | None:
    """95 % bootstrap interval [low, high] of the mean of ``values`` (None below 2 values)."""
    return _interval((np.asarray(values, dtype=float),), _mean)


def median_interval(values: list[float]) -> list[float] | None:
    """95 % bootstrap interval [low, high] of the median of ``values`` (None below 2 values;
    ``inf`` values, e.g. episodes that never converged, count as larger than any other)."""
    with np.errstate(invalid="ignore"):  # scipy's spread of a resample with inf values
        return _interval((np.asarray(values, dtype=float),), _median)


def ratio_interval(
    subject: list[float], baseline: list[float], statistic: str
) -> list[float] | None:
    """95 % paired bootstrap interval of statistic(subject) / statistic(baseline) (``statistic``
    "mean" or "median"; the lists pair the same episodes; None below 2 pairs)."""
    of = _median if statistic == "median" else _mean

    def ratio(x: np.ndarray, y: np.ndarray, axis: int = -1) -> np.ndarray:
        return of(x, axis) / of(y, axis)

    with np.errstate(invalid="ignore", divide="ignore"):
        samples = (np.asarray(subject, dtype=float), np.asarray(baseline, dtype=float))
        return _interval(samples, ratio)


def compare_paired(subject: list[Any], baseline: list[Any], better: str) -> dict[str, Any] | None:
    """Subject vs baseline on the same episodes (lists in the same order; None = no value).

    Returns ``n`` (pairs with both values), ``mean_difference`` (subject - baseline) with
    its ``difference_ci95``, ``probability_of_improvement`` and the ``verdict`` (None below
    2 pairs); None if the metric has no better direction (``better == "none"``).
    """
    if better == "none":
        return None
    pairs = [
        (float(s), float(b))
        for s, b in zip(subject, baseline, strict=True)
        if s is not None and b is not None
    ]
    out: dict[str, Any] = {
        "n": len(pairs),
        "mean_difference": None,
        "difference_ci95": None,
        "probability_of_improvement": None,
        "verdict": None,
    }
    if not pairs:
        return out
    x, y = (np.array(v) for v in zip(*pairs, strict=True))
    sign = 1.0 if better == "higher" else -1.0
    gain = sign * (x - y)
    out["mean_difference"] = float(np.mean(x - y))
    out["probability_of_improvement"] = float(np.mean((gain > 0) + 0.5 * (gain == 0)))
    ci = _interval((x, y), _mean_difference)
    out["difference_ci95"] = ci
    if ci is not None:
        low, high = sorted(sign * np.array(ci))
        if low > 0:
            out["verdict"] = "better"
        elif high < 0:
            out["verdict"] = "worse"
        else:
            out["verdict"] = "no significant difference"
    return out
