"""Matplotlib frames for ``render_mode="rgb_array"`` (Agg canvas: no display needed)."""

from __future__ import annotations

import numpy as np

FRAME_PIXELS = 480


def figure_for(task):
    """The task's figure, made on first use and cleared for a new frame; returns its axes."""
    if getattr(task, "_figure", None) is None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        task._figure = Figure(figsize=(FRAME_PIXELS / 100, FRAME_PIXELS / 100), dpi=100)
        FigureCanvasAgg(task._figure)
    task._figure.clear()
    return task._figure.add_axes((0.12, 0.1, 0.84, 0.84))


def finish_frame(task, ax, centre: np.ndarray, half_width: float, title: str) -> np.ndarray:
    """Square view of ``half_width`` metres around ``centre``; the frame as RGB (H, W, 3)."""
    ax.set_xlim(centre[0] - half_width, centre[0] + half_width)
    ax.set_ylim(centre[1] - half_width, centre[1] + half_width)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="upper right", fontsize=7)
    task._figure.canvas.draw()
    return np.asarray(task._figure.canvas.buffer_rgba())[..., :3].copy()


def close_figure(task) -> None:
    task._figure = None
