"""Per-scenario figures overlaying the controllers, like RAM Figs. 10-21 (Agg, no display)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from evaluation.metrics import CONVERGENCE_BAND_M
from evaluation.rollout import Episode

COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red")
LINE_STYLES = ("-", "--", ":", "-.")


def _plot_series(ax, episodes: dict[str, Episode], key: str, scale: float = 1.0) -> None:
    for (name, episode), color in zip(episodes.items(), COLORS, strict=False):
        if key in episode.series:
            ax.plot(
                episode.series["time"], scale * episode.series[key], color=color, lw=1, label=name
            )
    if not ax.lines:
        ax.text(0.5, 0.5, "not recorded", ha="center", va="center", transform=ax.transAxes)


def _plot_path(ax, episodes: dict[str, Episode], reference: np.ndarray | None) -> None:
    if reference is not None:
        ax.plot(reference[:, 0], reference[:, 1], "--", color="0.4", lw=1, label="path")
    for (name, episode), color in zip(episodes.items(), COLORS, strict=False):
        position = episode.series["position"]
        ax.plot(position[:, 0], position[:, 1], color=color, lw=1, label=name)
        ax.plot(*position[0], "o", color=color, ms=4)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set(xlabel="x [m]", ylabel="y [m]", title="CM path (o: start)")


def _plot_fin_commands(ax, episodes: dict[str, Episode]) -> None:
    """Commanded amplitude per fin (left solid, right dashed) and frequency (dotted, right axis)."""
    freq_ax = ax.twinx()
    for (name, episode), color in zip(episodes.items(), COLORS, strict=False):
        time = episode.series["time"]
        amplitude = np.degrees(episode.series["fin_amplitudes"])
        ax.plot(time, amplitude[:, 0], "-", color=color, lw=1, label=f"{name} A left")
        ax.plot(time, amplitude[:, 1], "--", color=color, lw=1, label=f"{name} A right")
        frequency = episode.series["fin_frequencies"]
        freq_ax.plot(time, frequency.mean(axis=1), ":", color=color, lw=1)
    freq_ax.set(ylabel="f (mean of the fins, dotted) [Hz]", ylim=(0.0, 2.5))
    ax.set(ylabel="A [deg]", title="fin commands")


def _plot_steering(ax, episodes: dict[str, Episode]) -> None:
    """Joint offset phi_0 (snake), fin commands (batoid), else the raw actions."""
    if all("joint_offset" in e.series for e in episodes.values()):
        _plot_series(ax, episodes, "joint_offset", math.degrees(1.0))
        ax.set(ylabel="phi_0 [deg]", title="joint offset")
        return
    if all("fin_amplitudes" in e.series for e in episodes.values()):
        _plot_fin_commands(ax, episodes)
        return
    for (name, episode), color in zip(episodes.items(), COLORS, strict=False):
        time = episode.series["time"]
        for k, style in zip(range(episode.actions.shape[1]), LINE_STYLES * 4, strict=False):
            ax.plot(time, episode.actions[:, k], style, color=color, lw=1, label=f"{name} a{k}")
    ax.set(ylabel="action [-]", title="commands (normalized actions)")


def scenario_figure(
    title: str, episodes: dict[str, Episode], reference: np.ndarray | None, path: Path
) -> Path:
    """Six panels against time (path, p_y, heading, velocity, steering, power) to ``path``."""
    fig = Figure(figsize=(12, 10), layout="constrained")
    axes = fig.subplots(3, 2)
    _plot_path(axes[0, 0], episodes, reference)
    ax = axes[0, 1]
    _plot_series(ax, episodes, "cross_track_error")
    ax.axhspan(-CONVERGENCE_BAND_M, CONVERGENCE_BAND_M, color="0.9", zorder=0)
    ax.set(ylabel="p_y [m]", title=f"cross-track error (band +-{CONVERGENCE_BAND_M} m)")
    _plot_series(axes[1, 0], episodes, "heading_error", math.degrees(1.0))
    axes[1, 0].set(ylabel="heading error [deg]", title="heading relative to the path")
    _plot_series(axes[1, 1], episodes, "forward_velocity")
    axes[1, 1].set(ylabel="v [m/s]", title="forward velocity")
    _plot_steering(axes[2, 0], episodes)
    _plot_series(axes[2, 1], episodes, "mean_power")
    axes[2, 1].set(ylabel="P [W]", title="actuator power")
    for ax in axes.flat[1:]:
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
    for ax in axes.flat:
        if ax.lines:
            ax.legend(fontsize=7, loc="best")
    fig.suptitle(title)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    return path
