"""Command-line flags generated from the config dataclasses, so every field is settable.

A field ``n_step`` becomes ``--n-step``; a nested config's fields take its name, less
``_config``, as a prefix (``env_config.reward.mode`` is ``--env-reward-mode``), except
the configs a class names in ``FLAT`` (``TrainConfig``'s ``agent_config``: ``--lr``,
not ``--agent-lr``). The help is the comment written beside (else just above) the field
in its class, plus its default, its range and the ``LIMITS`` on products it is a factor
of. Values are checked while parsing: numbers finite and in the class's ``RANGES``,
strings among its ``CHOICES``; the limits when the config is made. A field's other
spellings come from its ``ALIASES``. Flags default to None, so ``config_from_args`` knows
what was given.
"""

from __future__ import annotations

import argparse
import dataclasses
import inspect
import io
import textwrap
import tokenize
import types
import typing
from dataclasses import dataclass, replace
from functools import cache
from typing import Any

from dle_sumo.errors import cli_number, describe, limit_terms

# the products a config bounds (errors.check_limits): LIMITS on its own fields, and
# REGION_LIMITS on them times a region's manifest fields (EnvConfig.check_region)
LIMIT_TABLES = ("LIMITS", "REGION_LIMITS")


@dataclass(frozen=True)
class Flag:
    path: tuple[str, ...]  # field names from the top config down
    option: str  # --name
    kind: Any  # the field's type
    help: str
    config: type  # the dataclass that holds the field
    limits: tuple[str, ...] = ()  # the bounded products it is a factor of, as text

    @property
    def dest(self) -> str:
        return "__".join(self.path)


@cache
def field_comments(cls: type) -> dict[str, str]:
    """Each field's comment in the class source: the one on its line, else the comment
    lines just above it."""
    source = textwrap.dedent(inspect.getsource(cls))
    comments: dict[int, str] = {}
    names: dict[int, str] = {}
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        row = tok.start[0]
        if tok.type == tokenize.COMMENT:
            comments[row] = tok.string.lstrip("#").strip()
        elif tok.type == tokenize.NAME and tok.start[1] == 4 and row not in names:
            names[row] = tok.string
    fields = {f.name for f in dataclasses.fields(cls)}
    out = {}
    for row, name in names.items():
        if name not in fields:
            continue
        if row in comments:
            out[name] = comments[row]
            continue
        above: list[str] = []
        r = row - 1
        while r in comments and r not in names:  # a block comment above the field
            above.insert(0, comments[r])
            r -= 1
        out[name] = " ".join(above)
    return out


def flags(cls: type, path: tuple[str, ...] = (), prefix: str = "") -> list[Flag]:
    """The flags of every (nested) field of ``cls``."""
    hints = typing.get_type_hints(cls)
    comments = field_comments(cls)
    out = []
    for f in dataclasses.fields(cls):
        kind = hints[f.name]
        if isinstance(kind, type) and dataclasses.is_dataclass(kind):
            inner = f"{prefix}{f.name.removesuffix('_config')}-"
            inner = "" if f.name in getattr(cls, "FLAT", ()) else inner
            out += flags(kind, (*path, f.name), inner)
            continue
        option = "--" + (prefix + f.name).replace("_", "-")
        out.append(Flag((*path, f.name), option, kind, comments.get(f.name, ""), cls))
    notes = limit_notes(cls)
    out = [replace(f, limits=f.limits + notes.get(f.path[len(path) :], ())) for f in out]
    seen: set[str] = set()
    for flag in out:
        if flag.option in seen:
            raise TypeError(f"two fields of {cls.__name__} map to {flag.option}")
        seen.add(flag.option)
    return out


def limit_notes(cls: type) -> dict[tuple[str, ...], tuple[str, ...]]:
    """Each field path of ``cls`` (nested ones dotted) -> the limits it is a factor of."""
    notes: dict[tuple[str, ...], tuple[str, ...]] = {}
    for table in LIMIT_TABLES:
        for factors, (bound, _what) in getattr(cls, table, {}).items():
            named = isinstance(bound, str)  # a bound that is a field is limited too
            text = f"{limit_terms(factors)[0]} <= {bound if named else f'{bound:g}'}"
            for factor in (*factors, bound) if named else factors:
                path = tuple(factor.lstrip("/").split("."))
                notes[path] = (*notes.get(path, ()), text)
    return notes


def _argparse_kwargs(flag: Flag, default: Any) -> dict:
    name = flag.path[-1]
    lo, hi, *rest = getattr(flag.config, "RANGES", {}).get(name, (None, None))
    shown = "required" if default is dataclasses.MISSING else f"default {default}"
    shown = "default: none" if default == () else shown
    bounds = [describe(lo, hi, bool(rest and rest[0]))] if (lo, hi) != (None, None) else []
    shown = "; ".join([shown, *bounds, *flag.limits])
    text = f"{flag.help} ({shown})".lstrip().replace("%", "%%")  # argparse %-formats help
    kwargs: dict[str, Any] = {"default": None, "help": text, "metavar": name.upper()}
    kind, args = typing.get_origin(flag.kind), typing.get_args(flag.kind)
    if flag.kind is bool:
        kwargs.update(action=argparse.BooleanOptionalAction, metavar=None)
    elif flag.kind in (int, float):
        kwargs["type"] = cli_number(flag.kind, lo, hi, bool(rest and rest[0]))
    elif flag.kind is str:
        choices = getattr(flag.config, "CHOICES", {}).get(name)
        kwargs.update(choices=choices, metavar=None) if choices else None
    elif kind is tuple and args[-1] is Ellipsis:  # a comma-separated list
        item = cli_number(args[0], lo, hi) if args[0] in (int, float) else str
        kwargs.update(type=lambda text: tuple(item(t) for t in text.split(",") if t), metavar="A,B")
    elif kind is tuple:  # a fixed-length tuple of numbers
        kwargs.update(nargs=len(args), type=cli_number(args[0], lo, hi), metavar=name.upper())
    elif kind in (typing.Union, types.UnionType):  # X | None: the field's own type
        inner = next(a for a in args if a is not type(None))
        return _argparse_kwargs(dataclasses.replace(flag, kind=inner), default)
    else:
        raise TypeError(f"no command-line form for {flag.path} of type {flag.kind}")
    return kwargs


def _default(cls: type, path: tuple[str, ...]) -> Any:
    value: Any = cls
    for name in path:
        f = {f.name: f for f in dataclasses.fields(value)}[name]
        if f.default is not dataclasses.MISSING:
            value = f.default
        elif f.default_factory is not dataclasses.MISSING:
            value = f.default_factory()
        else:
            return dataclasses.MISSING
        value = type(value) if dataclasses.is_dataclass(value) else value
    return value


def add_config_flags(parser: argparse.ArgumentParser, cls: type, skip: tuple = ()) -> None:
    """One flag per field of ``cls`` (nested configs too), but the ``skip`` paths."""
    for flag in flags(cls):
        if flag.path[0] in skip or flag.dest in skip:
            continue
        options = [flag.option, *getattr(flag.config, "ALIASES", {}).get(flag.path[-1], ())]
        parser.add_argument(
            *options, dest=flag.dest, **_argparse_kwargs(flag, _default(cls, flag.path))
        )


def given_flags(args: argparse.Namespace, cls: type) -> list[Flag]:
    return [f for f in flags(cls) if getattr(args, f.dest, None) is not None]


def config_from_args(args: argparse.Namespace, base: Any) -> Any:
    """``base`` with the fields given on the command line replaced (nested ones too)."""
    changes: dict[str, Any] = {}
    for flag in given_flags(args, type(base)):
        value = getattr(args, flag.dest)
        node = changes
        for name in flag.path[:-1]:
            node = node.setdefault(name, {})
        node[flag.path[-1]] = tuple(value) if isinstance(value, list) else value
    return _apply(base, changes)


def _apply(config: Any, changes: dict[str, Any]) -> Any:
    values = {
        name: _apply(getattr(config, name), value) if isinstance(value, dict) else value
        for name, value in changes.items()
    }
    return dataclasses.replace(config, **values)
