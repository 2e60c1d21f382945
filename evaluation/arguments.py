"""Command-line argument types shared by the evaluation commands (``evaluate.py``,
``python -m evaluation.results``): a bad value is one line and exit code 2."""

from __future__ import annotations

import argparse
import math


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line (no usage block), exit code 2."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message}\n")


def positive(kind):
    """An argument type: a finite number of ``kind`` (int or float) > 0."""

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
        if not (math.isfinite(value) and value > 0):
            raise argparse.ArgumentTypeError(f"must be a finite number > 0 (got {text})")
        return value

    return parse


def nonnegative_int(text: str) -> int:
    """An argument type: an integer >= 0 (a seed)."""
    if not text.isdigit():
        raise argparse.ArgumentTypeError(f"must be an integer >= 0 (got {text!r})")
    return int(text)


def add_episode_arguments(parser: argparse.ArgumentParser, episodes: int) -> None:
    """``--episodes N`` (default ``episodes``), ``--seed S`` and ``--max-seconds T``: which held-out
    episodes of a suite an evaluation command runs, and how long."""
    parser.add_argument(
        "--episodes",
        type=positive(int),
        default=episodes,
        metavar="N",
        help=f"episodes per scenario (default {episodes})",
    )
    parser.add_argument(
        "--seed",
        type=nonnegative_int,
        default=0,
        metavar="S",
        help="added to every scenario seed (default 0)",
    )
    parser.add_argument(
        "--max-seconds",
        type=positive(float),
        metavar="T",
        help="cap every episode at T simulated seconds (quick looks and tests)",
    )
