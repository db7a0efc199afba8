"""The commands (one module per ``dle-sumo`` subcommand: train, evaluate, play,
region_check, make_regions, reproduce, scale), with what they share in ``common/``, the
study machinery in ``study/`` and the benchmarks in ``bench/``."""
