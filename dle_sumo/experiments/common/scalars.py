"""Training's scalars for TensorBoard (``dle-sumo train --tensorboard DIR``, the optional
``tensorboard`` extra): each ``metrics.jsonl`` line as it is written, its numbers under
``train/<key>`` at the line's env step. The JSON lines stay the record; this is a view.
"""

from __future__ import annotations

import math
from pathlib import Path

from dle_sumo.errors import DLEError, writable_dir


class ScalarLogger:
    def __init__(self, folder: str | Path, prefix: str = "train"):
        folder = writable_dir(folder, "--tensorboard")
        try:
            from torch.utils.tensorboard import SummaryWriter
        except ImportError:
            raise DLEError(
                "--tensorboard: needs the 'tensorboard' extra: "
                "pip install -c constraints.txt -e '.[tensorboard]'"
            ) from None
        self.prefix = prefix
        self._writer = SummaryWriter(log_dir=str(folder))

    def log(self, line: dict) -> None:
        """The line's finite numbers (booleans as 0/1; text and missing values skipped)."""
        step = int(line["step"])
        for key, value in line.items():
            if key == "step" or value is None or isinstance(value, str):
                continue
            if isinstance(value, bool | int | float) and math.isfinite(value):
                self._writer.add_scalar(f"{self.prefix}/{key}", float(value), step)
        self._writer.flush()

    def close(self) -> None:
        self._writer.close()
