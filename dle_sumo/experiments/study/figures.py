"""A study's figures: drawn at its end by the analysis script a reader would run by hand."""

from __future__ import annotations

import argparse
import shlex
import subprocess
import sys
from pathlib import Path

from dle_sumo.errors import DLEError

# The figure scripts, in a clone of the repository (a wheel does not ship them)
ANALYSIS = Path(__file__).resolve().parents[3] / "analysis"


def draw_figures(out: str, script: str, draw: bool = True) -> str:
    """Runs ``python analysis/SCRIPT OUT``, the very command a reader would, so the figures
    a study draws and the ones redrawn by hand are the same code; returns the last line
    to print: where the figures went, or why none were drawn, with the command either way."""
    path = ANALYSIS / script
    shown = path.relative_to(Path.cwd()) if path.is_relative_to(Path.cwd()) else path
    command = f"python {shown} {shlex.quote(out)}"
    if not draw or not path.is_file():
        why = f"no {path}: it comes with a clone" if draw else "--no-figures"
        return f"figures not drawn ({why}); draw them with: {command}"
    print(f"drawing the figures: {command}", file=sys.stderr, flush=True)
    # its messages shown as they come, on stderr (fd 2): stdout holds the table and summary
    done = subprocess.run([sys.executable, str(path), out], stdout=2)
    if done.returncode != 0:
        raise DLEError(
            f"{command} failed (exit {done.returncode}, its message above); the study's "
            f"results are in {out}"
        )
    return f"figures in {Path(out) / 'figures'} (redraw: {command})"


FIGURES_EPILOG = (
    "At the end the figures are drawn into OUT/figures by 'python analysis/{script} OUT' "
    "(the same script redraws them without training; --no-figures skips it)."
)


def add_figure_flag(p: argparse.ArgumentParser, script: str) -> None:
    p.add_argument("--no-figures", action="store_true", help=f"do not run analysis/{script}")
    p.epilog = FIGURES_EPILOG.format(script=script)
