"""The house keeps its shape: layers without back-arrows or cycles, jsbsim in the flight layer
alone, no reaching into private names, small modules, ``__all__`` on every public module, and
numpydoc parameter sections that match the signatures."""

from __future__ import annotations

import ast
import importlib
import inspect
import re
from pathlib import Path

import pytest
from helpers import REPO

PKG = REPO / "horizon_plugin"

#: The package's folders are its layers, lowest first: a module may import from its own folder or
#: below, never above. The package's root holds only its entry points and the public API.
LAYER_FOLDERS: tuple[str, ...] = (
    "core",
    "instrument",
    "loop",
    "log",
    "export",
    "importers",
    "flight",
    "paper",
    "analysis",
    "figures",
    "report",
    "study",
    "cli",
)
ROOT_MODULES = {"__init__", "__main__"}
LAYERS: tuple[frozenset[str], ...] = (
    frozenset(ROOT_MODULES - {"__main__"}),
    *(frozenset({folder}) for folder in LAYER_FOLDERS),
    frozenset({"__main__"}),
)
LAYER = {name: i for i, names in enumerate(LAYERS) for name in names}
#: Names with a leading underscore that are public API (NamedTuple's, os._exit).
PUBLIC_UNDERSCORED = {"_fields", "_asdict", "_replace", "_make", "_exit"}
#: numba's extension point for cache locators (no public one), used by instrument/compiling.py only
NUMBA_LOCATORS = {"_locator_classes", "_CacheImpl"}
MAX_LINES = 600


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PKG).with_suffix("").parts)
    if parts[-1] == "__init__" and len(parts) > 1:
        parts = parts[:-1]
    return ".".join(parts)


def _internal_imports(path: Path) -> set[str]:
    """The package's own modules a file imports (dotted, relative to the package)."""
    name = _module_name(path)
    here = name.split(".") if path.name == "__init__.py" and name != "__init__" else name.split(".")[:-1]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level > 0:
            base = here[: len(here) - (node.level - 1)]
            if node.module:
                out.add(".".join([*base, node.module]))
            else:
                out |= {".".join([*base, a.name]) for a in node.names if a.name != "__version__"}
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "horizon_plugin":
            base = node.module.removeprefix("horizon_plugin").lstrip(".")
            for a in node.names:
                sub = PKG.joinpath(*base.split("."), a.name) if base else PKG / a.name
                is_module = sub.with_suffix(".py").is_file() or (sub / "__init__.py").is_file()
                out.add(f"{base}.{a.name}".lstrip(".") if is_module else base or "__init__")
    return {m for m in out if m}


def _top(module: str) -> str:
    return module.split(".")[0]


FILES = sorted(PKG.rglob("*.py"))


def test_the_folders_are_the_layers():
    folders = {d.name for d in PKG.iterdir() if (d / "__init__.py").is_file()}
    assert folders == set(LAYER_FOLDERS), (
        f"packages not in LAYER_FOLDERS, or layers without a folder: {folders ^ set(LAYER_FOLDERS)}"
    )
    root = {p.stem for p in PKG.glob("*.py")}
    assert root == ROOT_MODULES, (
        f"modules at the package's root beside its entry points: {sorted(root - ROOT_MODULES)}"
    )


def test_every_module_has_a_layer():
    missing = sorted({_top(_module_name(p)) for p in FILES} - set(LAYER))
    assert not missing, f"modules without a layer in LAYERS: {missing}"


def test_no_back_arrows():
    back = []
    for p in FILES:
        me = _top(_module_name(p))
        for dep in _internal_imports(p):
            if _top(dep) != me and LAYER[_top(dep)] > LAYER[me]:
                back.append(f"{_module_name(p)} -> {dep}")
    assert not back, back


def test_no_import_cycles():
    graph: dict[str, set[str]] = {}
    for p in FILES:
        graph.setdefault(_module_name(p), set()).update(_internal_imports(p))
    state: dict[str, int] = {}
    cycle: list[str] = []

    def visit(node: str, stack: list[str]) -> bool:
        state[node] = 1
        for dep in sorted(graph.get(node, ())):
            if dep not in graph:
                continue
            if state.get(dep) == 1:
                cycle.extend([*stack, node, dep])
                return True
            if state.get(dep) is None and visit(dep, [*stack, node]):
                return True
        state[node] = 2
        return False

    for node in sorted(graph):
        if state.get(node) is None and visit(node, []):
            break
    assert not cycle, " -> ".join(cycle)


def test_only_the_flight_layer_imports_jsbsim():
    users = []
    for p in FILES:
        for node in ast.walk(ast.parse(p.read_text())):
            names = (
                [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else [node.module or ""]
                if isinstance(node, ast.ImportFrom) and node.level == 0
                else []
            )
            if any(n.split(".")[0] == "jsbsim" for n in names):
                users.append(str(p.relative_to(PKG)))
    assert users == ["flight/jsbsim_env.py"], users


def test_no_module_reaches_into_private_names():
    found = []
    for p in FILES:
        for node in ast.walk(ast.parse(p.read_text())):
            if (
                isinstance(node, ast.Attribute)
                and node.attr.startswith("_")
                and not node.attr.startswith("__")
            ):
                if isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"):
                    continue
                if node.attr in PUBLIC_UNDERSCORED:
                    continue
                if node.attr in NUMBA_LOCATORS and p.name == "compiling.py":
                    continue
                found.append(f"{p.relative_to(PKG)}:{node.lineno} {ast.unparse(node)}")
            if isinstance(node, ast.ImportFrom):
                found += [
                    f"{p.relative_to(PKG)}:{node.lineno} import {a.name}"
                    for a in node.names
                    if a.name.startswith("_") and not a.name.startswith("__")
                ]
    assert not found, found


def test_no_module_over_600_lines():
    long = {str(p.relative_to(PKG)): n for p in FILES if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, long


def _public_modules() -> list[str]:
    return [
        "horizon_plugin." + _module_name(p)
        for p in FILES
        if not p.name.startswith("_") or (p.name == "__init__.py" and p.parent != PKG)
    ]


@pytest.mark.parametrize("name", _public_modules())
def test_public_modules_declare_all(name):
    mod = importlib.import_module(name)
    assert hasattr(mod, "__all__"), f"{name} has no __all__"
    missing = [n for n in mod.__all__ if not hasattr(mod, n)]
    assert not missing, (name, missing)


def _documented_parameters(doc: str) -> list[str] | None:
    """The names in a numpydoc ``Parameters`` section, or ``None`` if there is none."""
    m = re.search(r"^Parameters\n-+\n(.*?)(?:\n\n[A-Z][a-z]+\n-+\n|\Z)", doc, re.S | re.M)
    if m is None:
        return None
    names = []
    for line in m.group(1).splitlines():
        if line and not line.startswith(" "):
            for n in line.split(":")[0].split(","):
                names.append(n.strip().lstrip("*"))
    return names


def _public_callables():
    for name in _public_modules():
        mod = importlib.import_module(name)
        for attr in getattr(mod, "__all__", []):
            obj = getattr(mod, attr)
            if getattr(obj, "__module__", None) != mod.__name__:
                continue
            if inspect.isfunction(obj):
                yield f"{name}.{attr}", obj
            elif inspect.isclass(obj):
                for meth_name, meth in vars(obj).items():
                    if inspect.isfunction(meth) and not meth_name.startswith("_"):
                        yield f"{name}.{attr}.{meth_name}", meth


def test_numpydoc_parameters_match_signatures():
    # python-control's docstrings_test: every parameter of a public function is documented in
    # its numpydoc Parameters section, and the section names no parameter the signature lacks
    problems = []
    for qual, fn in _public_callables():
        params = [
            p for p in inspect.signature(fn).parameters if p not in ("self", "cls") and not p.startswith("_")
        ]
        doc = inspect.getdoc(fn) or ""
        if not doc:
            problems.append(f"{qual}: no docstring")
            continue
        documented = _documented_parameters(doc)
        if documented is None:
            if len(params) >= 2:
                problems.append(f"{qual}: no Parameters section for {params}")
            continue
        if sorted(documented) != sorted(params):
            problems.append(f"{qual}: documents {documented}, signature has {params}")
    assert not problems, "\n".join(problems)


def test_the_readmes_layout_table_is_the_packages():
    from helpers import tool

    readme = (REPO / "README.md").read_text()
    begin, end = "<!-- layout table: begin -->\n", "<!-- layout table: end -->"
    held = readme[readme.index(begin) + len(begin) : readme.index(end)]
    made = tool("layout_table").table(LAYER_FOLDERS)
    assert held == made, "README.md's layout table is not the package's: run python tools/layout_table.py"
