"""Scenario rollouts, metrics and reports: learned policies beside the papers' controllers.

``evaluate.py`` is the command line; the schema of its ``metrics.json`` is in
``evaluation/README.md``.
"""


class EvaluationError(Exception):
    """Bad evaluation input (missing run, unknown suite, ...): the message is one line."""
