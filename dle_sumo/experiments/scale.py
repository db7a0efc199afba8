"""``dle-sumo scale``: the scaling study (many regions and unseen regions).

For each n_s of ``--n-s`` (2, 4, 8), DLE (one network whatever n_s), GM (n_s experts)
and LM_all (one network, no local data) are trained on the first n_s of a family's
generated regions with several seeds, a budget growing with log2(n_s), and tested on
those regions and on ``--held-out`` regions no policy trained on: DLE there with the
region's collected local data only (no retraining), with another held-out region's
data, and with none; GM with its nearest expert by global position; LM_all as is. An LM
trained on each held-out region alone is the reference its APR is normalised by; the
scripted rules and a parked car on each region's test seeds are the two ends of the
driving score D (one scripted job per region). On a family with a latent field
(``tjunction_hidden``: a continuum of regions) the held-out regions get
``--held-out-latent`` as its values, LM_oracle (told each region's true parameter) trains
beside the others, and the tables add APR and R_c per region against the latent value.

The regions are written first by ``make-regions`` into ``<out>/regions`` (reused when
there). Runs go through the same executors as ``reproduce`` (process pool or Ray), each
finished run writes ``test.json`` and an interrupted study resumes. Output: run
directories ``n_s_<n>/<policy>/seed_<k>/`` and ``own/<region>/LM_own/seed_<k>/``,
``results.json``, ``results.md``; at the end ``figures/``, drawn by
``python analysis/plot_scale.py <out>`` (``study/figures.py``).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

from dle_sumo.errors import DLEError, writable_dir
from dle_sumo.experiments.common.flags import add_config_flags, config_from_args
from dle_sumo.experiments.make_regions import (
    MARKER,
    GenerateConfig,
    generate,
    sampled_values,
    settings,
)
from dle_sumo.experiments.study.execute import check_settings, clear_stale_temps, execute, timing
from dle_sumo.experiments.study.executors import check_executor, ran_on
from dle_sumo.experiments.study.figures import add_figure_flag, draw_figures
from dle_sumo.experiments.study.plan import to_json, write
from dle_sumo.experiments.study.scale_plan import (
    SCALE_QUICK,
    ScaleConfig,
    jobs_of_scale,
    region_folders,
    run_scale_job,
)
from dle_sumo.experiments.study.scale_table import markdown_scale, summarise_scale
from dle_sumo.files.lock import FolderLock
from dle_sumo.files.paths import outside_regions
from dle_sumo.regions import load_region
from dle_sumo.regions.registry import FAMILIES


def generate_config(cfg: ScaleConfig):
    return GenerateConfig(
        family=cfg.family,
        count=max(cfg.n_s) + cfg.held_out,
        seed=cfg.region_seed,
        collect_runs=cfg.collect_runs,
        collect_seconds=cfg.collect_seconds,
        check_episodes=cfg.check_episodes,
        latent_last=cfg.latent_last,
    )


def ensure_regions(cfg: ScaleConfig, log=print) -> Path:
    """``<out>/regions``: make-regions output for this study, generated when missing."""
    folder = Path(cfg.out) / "regions"
    gen = generate_config(cfg)
    wanted = settings(gen)
    try:
        found = json.loads((folder / MARKER).read_text())
        if {k: found.get(k) for k in wanted} == wanted:
            return folder
    except (OSError, ValueError, AttributeError):
        pass
    log(f"generating {gen.count} {gen.family} regions into {folder}")
    generate(gen, folder, log=log)
    return folder


def latent_value(folder: str, field: str) -> float:
    """A generated region's latent value, as built (its sampled.json)."""
    value = sampled_values(folder).get(field)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise DLEError(f"{folder}/sampled.json: no number for the latent field {field!r}")
    return float(value)


def scale_study(cfg: ScaleConfig) -> dict:
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    with FolderLock(out, "study folder"):  # a second study on --out is refused
        check_settings(out, cfg)
        start = time.perf_counter()
        regions = ensure_regions(cfg)
        jobs = jobs_of_scale(cfg)
        clear_stale_temps(out, jobs)
        results = execute(run_scale_job, jobs, cfg, "scale runs")
        train, held = region_folders(cfg)
        positions = {g: load_region(g).global_position for g in train + held}
        latent = FAMILIES[cfg.family].latent
        latents = {g: latent_value(g, latent) for g in train + held} if latent else None
        summary = {
            **summarise_scale(cfg, results, positions, latents),
            **timing(cfg, results, start),
        }
        ranking_file = regions / "ranking.md"
        ranking = ranking_file.read_text() if ranking_file.is_file() else ""
        write(out / "results.json", to_json(summary))
        write(out / "results.md", markdown_scale(summary, ranking))
    return summary


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_config_flags(p, ScaleConfig)
    add_figure_flag(p, "plot_scale.py")


def main(args: argparse.Namespace) -> int:
    quick = bool(args.quick)
    cfg = config_from_args(args, ScaleConfig(**(SCALE_QUICK if quick else {}), quick=quick))
    if args.out is None:
        cfg = replace(cfg, out="results/scale_quick" if quick else ScaleConfig.out)
    check_executor(cfg.executor, cfg.address)
    writable_dir(cfg.out)
    outside_regions(cfg.out)
    summary = scale_study(cfg)
    print(markdown_scale(summary))
    where = ran_on(cfg.executor, summary["workers"])
    print(f"wall time {summary['wall_s']:.0f} s on {where}; results in {cfg.out}", flush=True)
    print(draw_figures(cfg.out, "plot_scale.py", not args.no_figures))
    return 0
