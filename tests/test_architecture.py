"""The package's layering (docs/architecture.md), checked on the source itself.

Every ``import`` statement counts, at module level or inside a function: no import
cycle among emuscl's modules; no module that defines Numba kernels reaches (directly or
through other emuscl modules) a library of input, output, plots, the command line,
Dask or progress bars; matplotlib only under ``emuscl.plot``; no source file over 800
lines; importing emuscl writes nothing.
"""

from __future__ import annotations

import ast
import os
import shutil
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "emuscl"
MAX_LINES = 800
#: Libraries no kernel module may reach.
HEAVY = ("matplotlib", "xarray", "h5netcdf", "h5py", "argparse", "dask", "distributed",
         "pydantic", "tomllib", "tqdm")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _imports(name: str, path: Path, known: set[str], with_parents: bool
             ) -> tuple[set[str], set[str]]:
    """(emuscl modules, top-level external packages) that ``path`` imports anywhere;
    ``with_parents``: also the module's own package, whose ``__init__`` runs first."""
    tree = ast.parse(path.read_text(), str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    internal, external = set(), set()

    def add(target: str) -> None:
        if target.split(".")[0] != "emuscl":
            external.add(target.split(".")[0])
            return
        while target and target not in known:  # a name imported from a module
            target = target.rpartition(".")[0]
        if target:
            internal.add(target)

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            for alias in node.names:
                full = f"{module}.{alias.name}"
                add(full if full in known else module)
    parent = name.rpartition(".")[0]
    if with_parents and parent and parent != "emuscl":
        internal.add(parent)
    internal.discard(name)
    return internal, external


def _graph(with_parents: bool = False):
    modules = _modules()
    known = set(modules)
    edges, external = {}, {}
    for name, path in modules.items():
        edges[name], external[name] = _imports(name, path, known, with_parents)
    return modules, edges, external


def _reach(start: str, edges) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for nxt in edges[todo.pop()]:
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def test_no_import_cycle():
    _, edges, _ = _graph()
    # a package's __init__ re-exporting its submodules is not a cycle through the package
    cycles = []
    for name in edges:
        for other in _reach(name, edges):
            if name in _reach(other, edges) and name < other:
                if not (other.startswith(name + ".") or name.startswith(other + ".")):
                    cycles.append((name, other))
    assert not cycles, f"import cycles between: {cycles}"


def test_kernel_modules_reach_no_io_plot_or_cli_library():
    modules, edges, external = _graph(with_parents=True)
    offenders = {}
    for name, path in modules.items():
        if "@njit" not in path.read_text():
            continue
        reached = {name} | _reach(name, edges)
        libraries = set().union(*(external[m] for m in reached))
        bad = sorted(libraries & set(HEAVY))
        if bad:
            offenders[name] = bad
    assert not offenders, offenders


def test_matplotlib_only_under_plot():
    modules, _, external = _graph()
    users = sorted(n for n in modules if "matplotlib" in external[n]
                   and not (n == "emuscl.plot" or n.startswith("emuscl.plot.")))
    assert not users, users


def test_no_source_file_over_800_lines():
    long = {str(p.relative_to(PACKAGE)): n for p in PACKAGE.rglob("*.py")
            if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, long


def test_importing_emuscl_writes_nothing(tmp_path):
    """Into a copy of the package's sources (no cache, no stamp): the package's own
    directory may meanwhile get cache files from other test workers' runs."""
    copy = tmp_path / "src" / "emuscl"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    before = {p: p.stat().st_mtime_ns for p in copy.rglob("*") if p.is_file()}
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1", PYTHONPATH=str(copy.parent))
    subprocess.run([sys.executable, "-c", "import emuscl, emuscl.cli; emuscl.Simulation; "
                    f"assert emuscl.__file__.startswith({str(copy)!r}), emuscl.__file__"],
                   env=env, cwd=tmp_path, check=True)
    after = {p: p.stat().st_mtime_ns for p in copy.rglob("*") if p.is_file()}
    assert before == after
