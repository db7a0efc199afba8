"""All of the study's figures from a results folder (written results only, no training;
the case study plays one greedy episode of each of its two saved policies).

Everything goes into RESULTS_DIR/figures; each file written is printed once.

usage: python analysis/make_figures.py RESULTS_DIR
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from _common import figures_of, results_dir, run_dirs

from dle_sumo.experiments.study.plan import CASE_SEED
from dle_sumo.experiments.study.policies import case_policies
from dle_sumo.regions import regions_of_pair

HERE = Path(__file__).resolve().parent


def run(script: str, *args: str) -> None:
    """One figure script in its own process (the case study's libsumo: one per process);
    it prints each file it writes."""
    done = subprocess.run([sys.executable, str(HERE / script), *args])
    if done.returncode != 0:
        sys.exit(f"error: analysis/{script} failed (exit {done.returncode}, its message above)")


def main() -> None:
    path = results_dir(sys.argv)
    pairs = json.loads((path / "results.json").read_text())["config"]["pairs"]
    for script in ("plot_training_curves.py", "plot_table.py", "plot_driving.py", "plot_params.py"):
        run(script, str(path))
    for pair in pairs:  # the paper's case study: LM_12 against DLE, on the pair's region 2
        runs = [run_dirs(path, pair, policy) for policy in case_policies()]
        if not all(runs):
            sys.exit(f"error: no {' or '.join(case_policies())} run under {path / pair}")
        region = regions_of_pair(pair)[-1].id
        case = ["--region", region, "--seed", str(CASE_SEED), "--out", str(figures_of(path))]
        run("plot_case_study.py", *(str(r[0]) for r in runs), *case, "--name", f"case_study_{pair}")


if __name__ == "__main__":
    main()
