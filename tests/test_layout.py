"""The package's layout rules: what the top level holds, no import circle, and the
observation contract importable without registering the env."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "dle_sumo"
TOP_LEVEL = {"__init__.py", "cli.py", "errors.py", "spec.py"}


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports() -> dict[str, set[str]]:
    """Every dle_sumo module and the dle_sumo modules it imports, also inside functions."""
    modules = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        found: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                targets = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                continue
            found |= {t for t in targets if t in modules and t != name}
        graph[name] = found
    return graph


def test_top_level_holds_only_the_entry_modules_and_packages():
    files = {p.name for p in PACKAGE.glob("*.py")}
    assert files <= TOP_LEVEL, f"move {sorted(files - TOP_LEVEL)} into a package"


def test_no_import_circle():
    graph = _imports()
    state: dict[str, int] = {}

    def visit(name: str, path: list[str]) -> None:
        state[name] = 1
        for dep in sorted(graph[name]):
            if dep.startswith(name + "."):  # a package importing its own modules
                continue
            if state.get(dep) == 1:
                raise AssertionError("import circle: " + " -> ".join(path + [dep]))
            if dep not in state:
                visit(dep, path + [dep])
        state[name] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name, [name])


def test_the_observation_contract_registers_no_env():
    code = "import gymnasium as gym, dle_sumo.spec; print('DLESumo-v0' in gym.registry)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_functions_read_in_one_screen():
    """No function in the package over 60 lines: each reads in one screen."""
    long = []
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            functions = (ast.FunctionDef, ast.AsyncFunctionDef)
            if isinstance(node, functions) and node.end_lineno - node.lineno + 1 > 60:
                long.append(f"{path.relative_to(PACKAGE)}:{node.lineno} {node.name}")
    assert not long, long


def test_no_circle_between_packages():
    """The packages form layers (regions and sim below env, env below agents and
    experiments): no package imports one that imports it back."""
    edges: dict[str, set[str]] = {}
    for name, deps in _imports().items():
        here = ".".join(name.split(".")[:2])
        for dep in deps:
            there = ".".join(dep.split(".")[:2])
            if there != here and there != "dle_sumo":
                edges.setdefault(here, set()).add(there)
    circles = sorted(f"{a} <-> {b}" for a in edges for b in edges[a] if a in edges.get(b, ()))
    assert not circles, circles


def test_the_readme_is_a_front_page():
    """At most 12 kB: install, run, env, regions, train, watch, the results, links; the
    rest lives in docs/."""
    readme = PACKAGE.parent / "README.md"
    assert len(readme.read_bytes()) <= 12_000
    assert not [line for line in readme.read_text().splitlines() if len(line) > 200]


def test_no_branch_on_a_policy_name():
    """The package and the figure scripts branch on what a policy is (its record in
    ``experiments/study/policies.py``), not on its name: no ``== "dle"``, ``!= "GM"`` or
    ``in ("LM_1", ...)`` outside the agent registry and the policy registry."""
    from dle_sumo.agents.factory import AGENTS
    from dle_sumo.experiments.study.policies import SCALE, STUDY

    names = {*AGENTS, *(a.upper() for a in AGENTS), *STUDY, *SCALE}
    registries = {PACKAGE / "agents" / "factory.py", PACKAGE / "experiments/study/policies.py"}
    scripts = sorted((PACKAGE.parent / "analysis").glob("*.py"))

    def named(node: ast.AST) -> bool:
        if isinstance(node, ast.Constant):
            return node.value in names
        return isinstance(node, ast.Tuple | ast.List | ast.Set) and any(map(named, node.elts))

    found = []
    for path in sorted(set(PACKAGE.rglob("*.py")) - registries) + scripts:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Compare) and any(map(named, [node.left, *node.comparators])):
                found.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}")
    assert not found, f"policy-name comparisons: {found}"
