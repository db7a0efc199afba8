"""The one error type the command line prints as a single line, and the value checks
that raise it.

Anything a user can get wrong (a file, a field, a value) is raised as a DLEError whose
message names the culprit; the CLI prints ``error: <message>`` and exits 2 instead of a
traceback from deep inside SUMO or numpy. Types alone let NaN, inf and out-of-range
numbers through to SUMO and the model (NaN rewards, ZeroDivisionError mid-episode, hangs),
so the manifest, container and command-line layers check values with the helpers below,
each naming where the value came from, the value and the range allowed.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import math
import os
import sys
import tempfile
import typing
from pathlib import Path
from typing import Any, ClassVar, Self


class DLEError(Exception):
    """A user-facing error: its message is one line naming the file, field or value."""


def describe(lo: float | None, hi: float | None, lo_open: bool = False) -> str:
    """The allowed range in words, e.g. '> 0', 'in [0, 3600]'."""
    if lo is not None and hi is not None:
        return f"in {'(' if lo_open else '['}{lo:g}, {hi:g}]"
    if lo is not None:
        return f"{'>' if lo_open else '>='} {lo:g}"
    if hi is not None:
        return f"<= {hi:g}"
    return "finite"


def in_range(
    value: float, lo: float | None = None, hi: float | None = None, lo_open: bool = False
) -> bool:
    """Finite and within [lo, hi] (or (lo, hi] with ``lo_open``)."""
    if not math.isfinite(value):
        return False
    if lo is not None and (value <= lo if lo_open else value < lo):
        return False
    return hi is None or value <= hi


def number(
    where: str,
    value: float,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
) -> float:
    """``value`` if finite and in range, else a DLEError naming ``where`` (file and field)."""
    if not in_range(value, lo, hi, lo_open):
        kind = "a finite number" if lo is None and hi is None else "finite and"
        rule = "" if lo is None and hi is None else " " + describe(lo, hi, lo_open)
        raise DLEError(f"{where} must be {kind}{rule}, got {value!r}")
    return value


def check_fields(config, where: str) -> None:
    """A config dataclass's values against its ``RANGES`` ((lo, hi[, lo_open]) per field,
    each item of a tuple field; an int ``lo`` marks an integer field), its nested configs'
    types, its ``bool`` fields, ``CHOICES`` and ``LIMITS`` (``check_limits``): one
    DLEError naming the field."""
    cls: type = type(config)
    for name, kind in _nested_configs(cls).items():
        value = getattr(config, name)
        if not isinstance(value, kind):  # a dict or a string where a config belongs
            raise DLEError(f"{where}: {name} must be a {kind.__name__}, got {type(value).__name__}")
    for name, (lo, hi, *rest) in getattr(config, "RANGES", {}).items():
        value = getattr(config, name)
        for item in value if isinstance(value, tuple) else (value,):
            if isinstance(item, bool) or not isinstance(item, int | float):
                raise DLEError(f"{where}: {name} must be a number, got {item!r}")
            if type(lo) is int and not isinstance(item, int):  # an integer field's range
                raise DLEError(f"{where}: {name} must be an integer, got {item!r}")
            number(f"{where}: {name}", item, lo, hi, bool(rest and rest[0]))
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        if f.type in ("bool", bool) and not isinstance(value, bool):
            raise DLEError(f"{where}: {f.name} must be true or false, got {value!r}")
    for name, allowed in getattr(config, "CHOICES", {}).items():
        value = getattr(config, name)
        if value not in allowed:
            raise DLEError(f"{where}: {name} must be one of {', '.join(allowed)}, got {value!r}")
    check_limits(config, where)


class Config:
    """The base of the typed config dataclasses: their values checked on construction
    (``check_fields``), their asdict() round trip through a run's files, and what a field
    added after the first saved runs meant before it existed.

    ``OLD_VALUES`` maps each such field to the value that behaves as the code did before
    the field was added (``NetSize.dueling``: False, the plain head). A config saved
    without it loads with that value and says so on stderr; a missing field without an
    old value is refused. The first saved runs are those of observation layout 2
    (``spec.LAYOUT_VERSION``): older ones are refused by their layout, whatever they
    hold, as their weights read other inputs."""

    WHERE: ClassVar[str] = "config"  # names the config in its errors
    OLD_VALUES: ClassVar[dict[str, Any]] = {}

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        for name, value in cls.__dict__.get("OLD_VALUES", {}).items():
            if name not in cls.__dict__.get("__annotations__", {}):
                raise TypeError(f"{cls.__name__}.OLD_VALUES names no field {name!r}")
            if OLD_VALUES.setdefault(name, value) != value:
                raise TypeError(f"two configs' field {name!r} had different old values")

    def __post_init__(self):
        check_fields(self, self.WHERE)

    def to_dict(self) -> dict:
        return dataclasses.asdict(typing.cast(Any, self))

    @classmethod
    def from_dict(cls, data: dict, where: str | None = None) -> Self:
        return from_plain(cls, data, where or cls.WHERE)


# every config's OLD_VALUES by field name (no two configs give one name two old values):
# what a comparison of saved settings takes a field missing on one side to have been
OLD_VALUES: dict[str, Any] = {}


def from_plain(cls, data, where: str):
    """A (nested) config dataclass from its asdict() form. Unknown fields are refused;
    missing ones take their ``OLD_VALUES`` (one line on stderr naming them all) or are
    refused: either way a one-line error names them (a config of another version)."""
    filled: list[tuple[str, Any]] = []
    config = _from_plain(cls, data, where, "", filled)
    if filled:
        names = ", ".join(name for name, _ in filled)
        values = ", ".join(repr(value) for _, value in filled)
        print(
            f"{where}: written before {names}; filled with their old values ({values})",
            file=sys.stderr,
        )
    return config


def _from_plain(cls, data, where: str, prefix: str, filled: list) -> Any:
    if not isinstance(data, dict):
        raise DLEError(f"{where}: expected a table of settings, got {type(data).__name__}")
    known = {f.name: f for f in dataclasses.fields(cls)}
    old = getattr(cls, "OLD_VALUES", {})
    unknown = sorted(set(data) - set(known))
    missing = sorted(set(known) - set(data) - set(old))
    if unknown or missing:
        parts = [f"unknown field(s) {', '.join(unknown)}"] if unknown else []
        parts += [f"records no {', '.join(missing)}"] if missing else []
        raise DLEError(
            f"{where}: {'; '.join(parts)} (written by another version of dle-sumo; retrain it)"
        )
    values = {}
    for name in known:
        if name not in data:
            values[name] = old[name]
            filled.append((prefix + name, old[name]))
            continue
        value = data[name]
        kind = _nested_configs(cls).get(name)
        if kind is not None:
            value = _from_plain(kind, value, f"{where}: {name}", f"{prefix}{name}.", filled)
        elif isinstance(value, list):
            value = tuple(value)
        values[name] = value
    return cls(**values)


@functools.cache
def _nested_configs(cls: type) -> dict[str, type]:
    """The fields of ``cls`` that hold a config dataclass, and its type."""
    if not dataclasses.is_dataclass(cls):
        return {}
    hints = typing.get_type_hints(cls)
    return {
        f.name: hints[f.name]
        for f in dataclasses.fields(cls)
        if isinstance(hints[f.name], type) and dataclasses.is_dataclass(hints[f.name])
    }


def check_limits(config, where: str, limits: dict | None = None) -> None:
    """Bounds on products of fields: settings each in its range can multiply into a run
    that never finishes (a 60 s decision of 1 ms SUMO steps). ``limits`` (by default the
    config's ``LIMITS``) maps factors to (bound, what the product counts); a factor is a
    field, dotted into nested configs, or with a leading '/' a divisor; a bound is a
    number or a field."""
    limits = getattr(config, "LIMITS", {}) if limits is None else limits
    for factors, (bound, what) in limits.items():
        names, shown, product = limit_terms(factors, lambda name: _dotted(config, name))
        top = _dotted(config, bound) if isinstance(bound, str) else bound
        if not product <= top:
            limit = f"{bound} = {top:g}" if isinstance(bound, str) else f"{top:g}"
            values = f"{shown} = {product:g}" if len(factors) > 1 else f"{product:g}"
            raise DLEError(f"{where}: {names} = {values} must be <= {limit} ({what})")


def limit_terms(factors: tuple[str, ...], value=None) -> tuple[str, str, float]:
    """A ``LIMITS`` key as text ('a x b / c'), its values as text and their product
    (``value``: a factor's value by name; None: names only)."""
    names, shown, product = "", "", 1.0
    for i, factor in enumerate(factors):
        name = factor.lstrip("/")
        op = (" / " if factor.startswith("/") else " x ") if i else ""
        names += op + name
        if value is not None:
            v = float(value(name))
            shown += f"{op}{v:g}"
            product = product / v if factor.startswith("/") else product * v
    return names, shown, product


def _dotted(config, name: str):
    for part in name.split("."):
        config = getattr(config, part)
    return config


# -- argparse types: a bad value is refused while parsing, before any work ------------------
def cli_number(
    kind: type = float, lo: float | None = None, hi: float | None = None, lo_open: bool = False
):
    """An argparse ``type`` for a finite int or float in range (NaN, inf refused)."""

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"must be {'an integer' if kind is int else 'a number'}, got {text!r}"
            ) from None
        if not in_range(float(value), lo, hi, lo_open):
            bounds = "" if lo is None and hi is None else f" {describe(lo, hi, lo_open)}"
            what = "an integer" if kind is int else "finite and" if bounds else "finite"
            raise argparse.ArgumentTypeError(f"must be {what}{bounds}, got {text!r}")
        return value

    parse.__name__ = kind.__name__  # argparse names the type in its messages
    return parse


positive_int = cli_number(int, 1)
nonneg_int = cli_number(int, 0)


def region_list(text: str) -> list[str]:
    """Comma-separated region names, none twice (a GM's task id would alias)."""
    names = [r for r in text.split(",") if r]
    if not names:
        raise DLEError(f"--regions: no region named in {text!r}")
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise DLEError(f"--regions: {', '.join(twice)} given more than once in {text!r}")
    return names


# -- output paths: checked before the work, not found unwritable after it -------------------
def _nearest_existing(path: Path) -> Path:
    for candidate in (path, *path.parents):
        if candidate.exists():
            return candidate
    return Path(".")


def _probe(folder: Path, what: str, path: Path) -> None:
    """Creates and removes a file in ``folder``: os.access is no test for root or a
    read-only file system."""
    try:
        with tempfile.TemporaryFile(dir=folder, prefix=".dle_sumo_probe_"):
            pass
    except OSError as exc:
        raise DLEError(f"{what} {path}: cannot write in {folder} ({exc.strerror})") from None


def writable_dir(path: str | Path, what: str = "--out", shown: Path | None = None) -> Path:
    """A directory that exists and is writable or can be created; not a file."""
    path = Path(path)
    shown = shown or path
    if path.exists() and not path.is_dir():
        raise DLEError(f"{what} {shown}: {path} is a file, not a directory")
    base = _nearest_existing(path)
    if not base.is_dir():
        raise DLEError(f"{what} {shown}: {base} is a file, so no directory can be made in it")
    _probe(base, what, shown)
    return path


def writable_file(path: str | Path, what: str = "--out") -> Path:
    """A file path that can be written: not a directory, its folder writable or creatable.
    The folder is made here, before the work whose result the file is: a write at the
    end must not fail on a missing folder and lose that work."""
    path = Path(path)
    if path.is_dir():
        raise DLEError(f"{what} {path}: is a directory, not a file")
    if path.exists() and not os.access(path, os.W_OK):
        raise DLEError(f"{what} {path}: exists and is not writable")
    writable_dir(path.parent, what, shown=path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return path
