"""Top-view frames of a snake robot for ``render_mode="rgb_array"``: links, path, CM trace."""

from __future__ import annotations

import numpy as np

FRAME_PIXELS = 480
VIEW_HALF_WIDTH = 3.0  # [m] around the CM


def _figure(task):
    """One matplotlib figure per task, made on first use (Agg: no display needed)."""
    if getattr(task, "_figure", None) is None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        task._figure = Figure(figsize=(FRAME_PIXELS / 100, FRAME_PIXELS / 100), dpi=100)
        FigureCanvasAgg(task._figure)
    return task._figure


def render_frame(task, index: int) -> np.ndarray:
    """RGB array (H, W, 3) of robot ``index`` of a :class:`~envs.snake.task.SnakePathTask`."""
    fig = _figure(task)
    fig.clear()
    ax = fig.add_axes((0.12, 0.1, 0.84, 0.84))
    centre = task.sim.position[index]
    half = VIEW_HALF_WIDTH
    ends = task.path.from_frame(
        np.array([[task.path.to_frame(centre)[0] + s, 0.0] for s in (-3 * half, 3 * half)])
    )
    ax.plot(ends[:, 0], ends[:, 1], "--", color="0.4", lw=1, label="path")
    trace = np.array(task.traces[index]) if task.traces[index] else centre[None]
    ax.plot(trace[:, 0], trace[:, 1], color="tab:orange", lw=1, label="CM trace")
    points = task.sim.link_endpoints()[index]
    ax.plot(points[:, 0], points[:, 1], "-o", color="tab:blue", lw=4, ms=3, label="links")
    ax.plot(*points[-1], "o", color="tab:red", ms=6, label="head")
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"t = {task.steps[index] * task.control_period:.1f} s", fontsize=9)
    ax.legend(loc="upper right", fontsize=7)
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def close_figures(task) -> None:
    task._figure = None
