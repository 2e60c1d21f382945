"""Top-view frames of a snake robot for ``render_mode="rgb_array"``: links, path, CM trace."""

from __future__ import annotations

import numpy as np

from envs.common.render import figure_for, finish_frame

VIEW_HALF_WIDTH = 3.0  # [m] around the CM


def render_frame(task, index: int) -> np.ndarray:
    """RGB array (H, W, 3) of robot ``index`` of a :class:`~envs.snake.task.SnakePathTask`."""
    ax = figure_for(task)
    centre = task.sim.position[index]
    reach = 3 * VIEW_HALF_WIDTH
    along = task.path.to_frame(centre)[0]
    ends = task.path.from_frame(np.array([[along - reach, 0.0], [along + reach, 0.0]]))
    ax.plot(ends[:, 0], ends[:, 1], "--", color="0.4", lw=1, label="path")
    trace = np.array(task.traces[index]) if task.traces[index] else centre[None]
    ax.plot(trace[:, 0], trace[:, 1], color="tab:orange", lw=1, label="CM trace")
    points = task.sim.link_endpoints()[index]
    ax.plot(points[:, 0], points[:, 1], "-o", color="tab:blue", lw=4, ms=3, label="links")
    ax.plot(*points[-1], "o", color="tab:red", ms=6, label="head")
    title = f"t = {task.stats.time[index]:.1f} s"
    return finish_frame(task, ax, centre, VIEW_HALF_WIDTH, title)
