"""``dle-sumo build-net REGION``: rebuild the net from the folder's plain XML inputs.

The manifest's ``netconvert`` field is a netconvert command line, parsed without a shell
and run with the netconvert of the installed eclipse-sumo wheel, in the region's folder.
A region folder is untrusted input (copying one is how a region is added), so the line
may run nothing but netconvert, may name no file outside the folder (symlinks followed,
no ``$`` or ``~``, which netconvert expands) and may write over none of the region's own
files or the line's inputs. Options are classified by netconvert's own option table.
"""

from __future__ import annotations

import argparse
import functools
import hashlib
import re
import shlex
import subprocess
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from dle_sumo.errors import DLEError
from dle_sumo.files.paths import leaves, real, sumo_expands
from dle_sumo.regions import MANIFEST, load_region
from dle_sumo.sim.binaries import sumo_binary, sumo_error

PROGRAM = "netconvert"
# options refused (by netconvert's own name, so their synonyms too), and why
REFUSED = {
    "configuration-file": "a configuration file could name files outside {folder}; put the "
    "options on the line",
    "output-prefix": "it renames every output (into region.toml, say); name each output in full",
    "output-suffix": "it renames every output; name each output in full",
}
NET_OUTPUT = "output-file"  # where netconvert writes the net
# short options are refused altogether: they cluster and take glued values (-vc f, -cf),
# so a short -c hides too easily; every netconvert option has a long name
_SHORT = re.compile(r"^-[A-Za-z]")
_NUMBER = re.compile(r"^-[\d.]")  # a negative number: a value, not an option
TIMEOUT_S = 600


@dataclass(frozen=True)
class Option:
    """One netconvert option as its option table has it."""

    name: str  # netconvert's own name, which its synonyms stand for
    section: str  # input, output, report, configuration, processing, ...
    kind: str  # FILE, BOOL, STR, FLOAT, ...

    @property
    def writes(self) -> bool:
        """A file netconvert writes: outputs, logs, saved configurations."""
        return self.kind == "FILE" and (
            self.section in ("output", "report") or self.name.startswith("save-")
        )


@functools.cache
def netconvert_options(binary: str) -> dict[str, Option]:
    """``--name`` -> option for every long name and synonym, from netconvert's own table
    (``--save-template``): ``--output`` is ``--output-file``, a newer version's outputs are
    outputs, without a list kept here."""
    with tempfile.TemporaryDirectory() as tmp:
        template = Path(tmp) / "options.xml"
        try:
            done = subprocess.run(
                [binary, "--save-template", str(template)], capture_output=True, text=True,
                timeout=60,
            )  # fmt: skip
            root = ET.parse(template).getroot()
        except (OSError, subprocess.SubprocessError, ET.ParseError) as exc:
            raise DLEError(f"cannot read the option table of {binary} ({exc})") from None
    options = {}
    for section in root:
        for elem in section:
            option = Option(elem.tag, section.tag, elem.get("type", ""))
            for name in [elem.tag, *elem.get("synonymes", "").split()]:
                if len(name) > 1:  # one letter: a short option
                    options[f"--{name}"] = option
    if not options:
        raise DLEError(f"{binary} listed no options ({sumo_error(done.stderr) or done.stderr})")
    return options


def _words(line: str, manifest: Path) -> list[str]:
    """The line split as a shell would, without one; it must run netconvert."""
    try:
        words = shlex.split(line)
    except ValueError as exc:
        raise DLEError(f"{manifest}: field 'netconvert' cannot be parsed ({exc})") from None
    if not words or words[0] != PROGRAM:
        first = words[0] if words else ""
        raise DLEError(
            f"{manifest}: field 'netconvert' must start with '{PROGRAM}' (the only program "
            f"build-net runs), got {first!r}"
        )
    return words[1:]


def _pairs(words: list[str], folder: Path, manifest: Path) -> list[tuple[str, str | None]]:
    """(option, value or None) as netconvert pairs them: ``--name=value`` or ``--name``
    then the next word unless that is an option. A word that follows no option is
    refused: netconvert reads a lone word as a configuration file."""
    pairs: list[tuple[str, str | None]] = []
    for word in words:
        if sumo_expands(word):
            raise DLEError(
                f"{manifest}: field 'netconvert' may not hold {word!r}: netconvert expands "
                f"${{VAR}} and ~, which can lead outside {folder}"
            )
        if word.startswith("-") and not _NUMBER.match(word):
            option, eq, value = word.partition("=")
            if _SHORT.match(option):
                raise DLEError(
                    f"{manifest}: field 'netconvert' may not use the short option {option} "
                    f"(short options can hide -c, a configuration file naming files outside "
                    f"{folder}): write the long name (e.g. --node-files for -n)"
                )
            pairs.append((option, value if eq else None))
        elif pairs and pairs[-1][1] is None:
            pairs[-1] = (pairs[-1][0], word)
        else:
            raise DLEError(
                f"{manifest}: field 'netconvert' holds {word!r}, which follows no option: "
                f"netconvert would read it as a configuration file"
            )
    return pairs


def netconvert_words(
    line: str, folder: Path, manifest: Path, protected: tuple[Path, ...] = ()
) -> list[str]:
    """The netconvert arguments of a manifest line, every path-like value inside ``folder``,
    no output over the manifest, ``protected`` files or the line's inputs."""
    return _checked(line, folder, manifest, protected)[0]


def _checked(
    line: str, folder: Path, manifest: Path, protected: tuple[Path, ...]
) -> tuple[list[str], Path]:
    """netconvert_words, and the net file the line writes (its last --output-file)."""
    words = _words(line, manifest)
    table = netconvert_options(sumo_binary(PROGRAM))
    reads: list[Path] = []
    writes: list[tuple[str, Path]] = []
    nets: list[Path] = []
    for name, value in _pairs(words, folder, manifest):
        option = table.get(name)  # None: unknown to netconvert, which refuses it
        if option is not None and option.name in REFUSED:
            why = REFUSED[option.name].format(folder=folder)
            raise DLEError(f"{manifest}: field 'netconvert' may not use {name}: {why}")
        if "/" in name or "\\" in name:  # a path where an option name belongs
            _check_inside("/", folder, manifest, shown=name)
        for part in (value or "").split(","):  # netconvert takes comma-separated file lists
            file = _check_inside(part, folder, manifest)
            if file is None or option is None or option.kind != "FILE":
                continue
            if not option.writes:
                reads.append(file)
                continue
            writes.append((name, file))
            if option.name == NET_OUTPUT:
                nets.append(file)
    if not nets:
        raise DLEError(
            f"{manifest}: field 'netconvert' writes no net: give --{NET_OUTPUT} (the region's "
            f"net file)"
        )
    _check_writes(writes, [folder / MANIFEST, *protected, *reads], manifest)
    return words, nets[-1]


def _check_inside(value: str, folder: Path, manifest: Path, shown: str = "") -> Path | None:
    """Refuses a value that, read as a path, leaves the folder (absolute, '..', symlink);
    returns the path it names (None for an empty value)."""
    if not value:
        return None
    target = folder / value
    if Path(value).is_absolute() or ".." in Path(value).parts or leaves(target, folder):
        raise DLEError(
            f"{manifest}: field 'netconvert' names {shown or value!r}, outside the region folder "
            f"{folder}; inputs and output must be files inside it"
        )
    return target


def _check_writes(writes: list[tuple[str, Path]], kept: list[Path], manifest: Path) -> None:
    """Refuses an output over a file that must be kept, or one whose name starts the kept
    file's (a prefix output such as --plain-output-prefix writes PREFIX.nod.xml ...)."""
    for name, file in writes:
        target = str(real(file))
        hit = next((k for k in kept if str(real(k)).startswith(target)), None)
        if hit is not None:
            raise DLEError(
                f"{manifest}: field 'netconvert' would write {name} {file.name} over "
                f"{hit.name} (the region's own file or an input of the line)"
            )


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("region", help="region name or folder")


def _stamp(path: Path) -> tuple[int, str] | None:
    """The file's time and content digest: unchanged after a run that built nothing (a
    rebuild changes the net's "generated on" comment, however coarse the file times)."""
    if not path.is_file():
        return None
    return path.stat().st_mtime_ns, hashlib.sha256(path.read_bytes()).hexdigest()


def run_netconvert(
    folder: Path, line: str, manifest: Path, net: Path | None = None,
    protected: tuple[Path, ...] = (),
) -> None:  # fmt: skip
    """Runs a manifest's netconvert line in ``folder`` (checked by netconvert_words); the
    net it writes must be ``net`` if given, and must have been written."""
    args, written = _checked(line, folder, manifest, protected)
    if net is not None and real(written) != real(net):
        raise DLEError(
            f"{manifest}: field 'netconvert' writes {written.name}, but the manifest's net is "
            f"{net.name}"
        )
    before = _stamp(written)
    words = [sumo_binary(PROGRAM), *args]
    try:
        done = subprocess.run(words, cwd=folder, capture_output=True, text=True, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        raise DLEError(f"netconvert for {folder} ran past {TIMEOUT_S} s") from None
    except OSError as exc:
        raise DLEError(f"cannot run {words[0]} for {folder}: {exc}") from None
    if done.returncode != 0:
        last = sumo_error(done.stderr) or (done.stderr.strip().splitlines() or ["(no message)"])[-1]
        raise DLEError(f"netconvert failed for {folder}: {last}")
    if _stamp(written) in (before, None):
        raise DLEError(
            f"netconvert for {folder} exited without writing {written.name} (an option such "
            f"as --help, --version or --save-configuration stops it before the build)"
        )


def main(args: argparse.Namespace) -> int:
    region = load_region(args.region)
    manifest = region.folder / MANIFEST
    if not region.netconvert:
        raise DLEError(f"{manifest}: no 'netconvert' field to rebuild from")
    kept = (region.route_file, region.local_data_file)
    run_netconvert(region.folder, region.netconvert, manifest, region.net_file, kept)
    print(f"rebuilt {region.net_file}")
    return 0
