"""``dle-sumo``: the command line. Each subcommand lives in the module that does its work.

A subcommand module exposes ``add_arguments(parser)`` and ``main(args)``; modules are
imported only when their subcommand runs, so ``dle-sumo regions`` does not load torch.
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import sys
from types import ModuleType

from dle_sumo.errors import DLEError

SUBCOMMANDS = {
    "regions": ("dle_sumo.regions.cli", "list the regions found, with their manifest fields"),
    "build-net": ("dle_sumo.sim.netconvert", "rebuild a region's .net.xml with netconvert"),
    "make-regions": (
        "dle_sumo.experiments.make_regions",
        "write N region folders of one family, sampled from documented ranges",
    ),
    "check-regions": (
        "dle_sumo.experiments.region_check",
        "scripted ego policies per region: the ranking flip between regions of a pair",
    ),
    "check-context": (
        "dle_sumo.experiments.context_check",
        "a classifier: does one observation, or its local data, tell a pair's regions apart",
    ),
    "local-effect": (
        "dle_sumo.experiments.local_effect",
        "does a policy's local data move its Q-values (own data, another region's, none)",
    ),
    "collect": ("dle_sumo.local.collect", "build a region's local-data container"),
    "train": ("dle_sumo.experiments.train", "train a DLE, LM or GM policy"),
    "evaluate": ("dle_sumo.experiments.evaluate", "evaluate a trained policy"),
    "play": (
        "dle_sumo.experiments.play",
        "watch a policy drive: sumo-gui, a video, or a trace of every scene",
    ),
    "reproduce": ("dle_sumo.experiments.reproduce", "the paper's study: Table III and figures"),
    "scale": (
        "dle_sumo.experiments.scale",
        "the scaling study: n_s = 2, 4, 8 generated regions and held-out ones (zero-shot)",
    ),
    "bench": (
        "dle_sumo.experiments.bench.command",
        "speed and memory benchmarks (env, train, graph, memory)",
    ),
}


# what argparse takes for a negative number rather than an option: its own pattern
# misses e-notation and inf/nan, so '--env-reward-collision -1e-3' read as an unknown option
NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.I)


def _once(base: type[argparse.Action]) -> type[argparse.Action]:
    """``base`` refusing its option a second time: argparse keeps the last value silently
    (``--agent lm ... --agent gm`` would train gm)."""

    class Once(base):  # type: ignore[valid-type,misc]
        def __call__(self, parser, namespace, values, option_string=None):
            if self.dest in parser.given:
                first = parser.given[self.dest]
                both = "" if first == option_string else f" (as {first} and {option_string})"
                raise argparse.ArgumentError(self, f"given more than once{both}: give it once")
            parser.given[self.dest] = option_string
            super().__call__(parser, namespace, values, option_string)

    return Once


class OneLineParser(argparse.ArgumentParser):
    """argparse's errors as one line, like a DLEError (its usage block buries the cause);
    an option that takes one value refused when given twice; negative numbers in
    e-notation read as values."""

    SINGLE = ("store", "store_const", "store_true", "store_false", argparse.BooleanOptionalAction)
    given: dict[str, str | None]  # dest -> the option that set it, in the parse under way

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_NUMBER
        for name in (None, *self.SINGLE):  # None: add_argument's default, "store"
            base = self._registry_get("action", name or "store", name or "store")
            self.register("action", name, _once(base))
        self.given = {}

    def parse_known_args(self, args=None, namespace=None):
        self.given = {}
        return super().parse_known_args(args, namespace)

    def error(self, message: str):
        message = " ".join(message.split())
        self.exit(2, f"error: {self.prog}: {message} (see {self.prog} --help)\n")


def build_parser(argv: list[str]) -> tuple[argparse.ArgumentParser, ModuleType | None]:
    parser = OneLineParser(
        prog="dle-sumo",
        description="DLE planner on SUMO: regions, local data, training, the paper's study",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    chosen = next((a for a in argv if not a.startswith("-")), None)
    module = None
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if name == chosen:
            module = importlib.import_module(module_name)
            module.add_arguments(p)
    return parser, module


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser, module = build_parser(argv)
    args = parser.parse_args(argv)
    assert module is not None  # parse_args exits without a subcommand
    try:
        return int(module.main(args) or 0)
    except DLEError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (| head): Python's documented recipe,
        # stdout to devnull so that the flush at exit does not fail a second time
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


if __name__ == "__main__":
    sys.exit(main())
