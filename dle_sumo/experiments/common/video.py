"""Frames to a video file with matplotlib's animation writers: a GIF through Pillow (no
extra), an mp4 through the ffmpeg binary inside the imageio-ffmpeg wheel (the ``video``
extra), never a system ffmpeg. Written atomically: a temp file in the same folder, moved
into place only when every frame is in, removed if anything fails.
"""

from __future__ import annotations

import contextlib
import os
import uuid
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib import animation
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from dle_sumo.errors import DLEError, writable_file

FORMATS = (".gif", ".mp4")


def check_video_path(path: Path) -> Path:
    """Refuses an unknown suffix, an mp4 without its encoder and an unwritable path,
    before any episode runs."""
    path = Path(path)
    if path.suffix.lower() not in FORMATS:
        raise DLEError(f"--video {path}: the file must end in .mp4 or .gif, not {path.suffix!r}")
    if path.suffix.lower() == ".mp4":
        _ffmpeg()
    return writable_file(path, "--video")


def _ffmpeg() -> str:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise DLEError(
            "--video: an mp4 needs the 'video' extra (the ffmpeg in the imageio-ffmpeg "
            "wheel): pip install -c constraints.txt -e '.[video]', or write a .gif"
        ) from None
    return imageio_ffmpeg.get_ffmpeg_exe()


class VideoWriter:
    """``with VideoWriter(path, fps) as video: video.add(frame)`` for (h, w, 3) uint8 frames."""

    def __init__(self, path: Path, fps: float):
        self.path = Path(path)
        self.fps = fps
        self.frames = 0
        self._stack = contextlib.ExitStack()
        self._tmp = self.path.parent / f".{self.path.stem}.{uuid.uuid4().hex[:8]}{self.path.suffix}"
        self._writer: Any = None  # a matplotlib animation writer, set by the first frame
        self._image: Any = None

    def __enter__(self) -> VideoWriter:
        return self

    def _start(self, frame: np.ndarray) -> None:
        height, width = frame.shape[:2]
        dpi = 100
        fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
        FigureCanvasAgg(fig)
        ax = fig.add_axes((0, 0, 1, 1))
        ax.set_axis_off()
        self._image = ax.imshow(frame, interpolation="none")
        if self.path.suffix.lower() == ".mp4":
            self._stack.enter_context(matplotlib.rc_context({"animation.ffmpeg_path": _ffmpeg()}))
            writer: Any = animation.FFMpegWriter(fps=self.fps, codec="h264", bitrate=-1)  # type: ignore[arg-type]
        else:
            writer = animation.PillowWriter(fps=self.fps)  # type: ignore[arg-type]
        writer.setup(fig, str(self._tmp), dpi=dpi)
        self._writer = writer

    def add(self, frame: np.ndarray) -> None:
        if self._writer is None:
            self._start(frame)
        else:
            self._image.set_data(frame)
        self._writer.grab_frame()
        self.frames += 1

    def __exit__(self, exc_type, exc, tb) -> None:
        try:
            if self._writer is not None:
                self._writer.finish()
            if exc_type is None:
                if not self.frames:
                    raise DLEError(f"--video {self.path}: no frames to write")
                os.replace(self._tmp, self.path)
        finally:
            self._stack.close()
            self._tmp.unlink(missing_ok=True)
