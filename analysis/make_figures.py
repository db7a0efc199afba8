"""All of the study's figures from a results folder (written results only, no training).

usage: python analysis/make_figures.py RESULTS_DIR
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from _common import results_dir

HERE = Path(__file__).resolve().parent


def main() -> None:
    path = results_dir(sys.argv)
    pairs = json.loads((path / "results.json").read_text())["config"]["pairs"]
    scripts = [["plot_training_curves.py"], ["plot_table.py"], ["plot_params.py"]]
    scripts += [["plot_case_study.py", pair] for pair in pairs]
    for script, *extra in scripts:
        subprocess.run([sys.executable, str(HERE / script), str(path), *extra], check=True)


if __name__ == "__main__":
    main()
