"""The package type-checks clean under mypy's basic mode (pyproject's [tool.mypy])."""

from __future__ import annotations

from pathlib import Path

from mypy import api

ROOT = Path(__file__).resolve().parents[1]


def test_mypy_finds_no_errors(monkeypatch):
    monkeypatch.chdir(ROOT)
    out, err, code = api.run(["--config-file", str(ROOT / "pyproject.toml")])
    assert code == 0, out + err
