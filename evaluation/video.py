"""Animated GIFs from rendered frames (Pillow, installed with matplotlib)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image


def write_gif(frames: list[np.ndarray], path: Path, fps: float) -> Path:
    """Write RGB frames (H, W, 3) as a looping GIF played at ``fps`` frames per second."""
    if not frames:
        raise ValueError("no frames to write")
    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]
    path.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(
        path, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0
    )
    return path
