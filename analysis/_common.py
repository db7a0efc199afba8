"""Shared bits of the figure scripts: reading a study's written results, saving figures."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from dle_sumo.experiments.study.policies import colours  # noqa: E402


def colour(policy: str) -> str:
    """A policy's colour in every figure, from the studies' policy registry."""
    return colours()[policy]


def results_dir(argv: list[str]) -> Path:
    if len(argv) < 2:
        sys.exit(f"usage: python {argv[0]} RESULTS_DIR")
    path = Path(argv[1])
    if not (path / "results.json").is_file():
        sys.exit(f"error: {path / 'results.json'} not found (run 'dle-sumo reproduce' first)")
    return path


def load_results(path: Path) -> dict:
    return json.loads((path / "results.json").read_text())


def run_dirs(path: Path, pair: str, policy: str) -> list[Path]:
    return sorted((path / pair / policy).glob("seed_*"))


def figures_of(path: Path) -> Path:
    """Where a results folder's figures go: RESULTS_DIR/figures."""
    return path / "figures"


def save(fig: plt.Figure, folder: Path, name: str) -> list[Path]:
    """Writes NAME.png and NAME.pdf into ``folder`` (made if missing), printing each path
    once as it is written."""
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for ext in ("png", "pdf"):
        target = folder / f"{name}.{ext}"
        fig.savefig(target, dpi=150, bbox_inches="tight")
        print(target)
        written.append(target)
    plt.close(fig)
    return written
