"""The figure scripts write exactly where they are told and print each file once; the
studies draw their figures through the same scripts."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from dle_sumo.experiments.study.figures import ANALYSIS, draw_figures


def run(script: str, *args: str) -> list[str]:
    done = subprocess.run(
        [sys.executable, str(ANALYSIS / script), *args], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    return done.stdout.split()


@pytest.fixture
def params_results(tmp_path) -> Path:
    """A results folder with what plot_params.py reads."""
    (tmp_path / "results.json").write_text("{}")
    counts = {"n_s": [1, 2], "GM": [10, 20], "DLE": [12, 12], "LM": [10, 10]}
    (tmp_path / "params.json").write_text(json.dumps(counts))
    return tmp_path


def test_a_results_script_writes_into_figures_and_prints_each_file_once(params_results):
    printed = run("plot_params.py", str(params_results))
    figures = params_results / "figures"
    assert printed == [
        str(figures / "params_vs_regions.png"),
        str(figures / "params_vs_regions.pdf"),
    ]
    assert sorted(p.name for p in figures.iterdir()) == [
        "params_vs_regions.pdf",
        "params_vs_regions.png",
    ]


def test_the_case_study_writes_into_out_itself(road_region, tmp_path):
    out = tmp_path / "D"
    printed = run(
        "plot_case_study.py", "keep_lane", "anticipate", "--region", str(road_region),
        "--out", str(out), "--name", "cs",
    )  # fmt: skip
    names = ["cs_keep_lane.json", "cs_anticipate.json", "cs.png", "cs.pdf"]
    assert printed == [str(out / n) for n in names]
    assert sorted(p.name for p in out.iterdir()) == sorted(names)  # no D/figures


def test_two_runs_seed_folders_get_two_traces(tmp_path):
    sys.path.insert(0, str(ANALYSIS))
    try:
        from plot_case_study import trace_names
    finally:
        sys.path.remove(str(ANALYSIS))
    runs = [tmp_path / policy / "seed_0" for policy in ("LM_12", "DLE")]
    for run_dir in runs:
        run_dir.mkdir(parents=True)
    targets = trace_names([str(r) for r in runs], tmp_path, "case")
    assert [t.name for t in targets] == ["case_LM_12_seed_0.json", "case_DLE_seed_0.json"]
    same = trace_names(["keep_lane", "keep_lane"], tmp_path, "case")
    assert [t.name for t in same] == ["case_keep_lane_a.json", "case_keep_lane_b.json"]


def test_a_study_draws_through_the_script_or_says_how(params_results, capsys):
    line = draw_figures(str(params_results), "plot_params.py")
    assert line == (
        f"figures in {params_results / 'figures'} (redraw: python analysis/plot_params.py "
        f"{params_results})"
    ) or line.startswith(f"figures in {params_results / 'figures'} (redraw: python /")
    assert (params_results / "figures" / "params_vs_regions.png").is_file()
    skipped = draw_figures(str(params_results), "plot_scale.py", draw=False)
    assert skipped.startswith("figures not drawn (--no-figures); draw them with: python ")
    assert skipped.endswith(f"plot_scale.py {params_results}")
