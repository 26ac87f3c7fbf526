"""The architecture, held by the code itself: layers that import only downwards, no cycle
among the modules (nor among the plugin's C files), modules that each name their one job, no
reaching into another module's privates, and a package list that ships every subpackage.

The layers, bottom to top (``docs/index.md``):
core -> controllers -> physics -> sim -> experiments -> suite -> gym -> training -> pictures
-> bench -> cli.
"""

from __future__ import annotations

import ast
import re
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "huauv_mj"
LAYERS = ("core", "controllers", "physics", "sim", "experiments", "suite", "gym", "training",
          "pictures", "bench", "cli")  # fmt: skip
JOB_CHARS = 330  # a module's first sentence, its job: four lines of a docstring at most
# private attributes of other libraries' objects that our modules read (MuJoCo's struct
# addresses, mujoco.Renderer's contexts, the passive viewer's simulation, namedtuple's
# _replace, dm_control Environment's step limit, base classes' hooks through super())
FOREIGN_PRIVATES = {"_address", "_gl_context", "_mjr_context", "_get_sim", "_replace",
                    "_step_limit", "_draw", "_start", "_mujoco", "_actions",
                    "_SubParsersAction", "_register_atexit"}  # fmt: skip


def _modules() -> dict[str, Path]:
    """Dotted name -> file, for huauv_mj and controllers."""
    out = {}
    for top in (PACKAGE, ROOT / "controllers"):
        for path in sorted(top.rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = path
    return out


MODULES = _modules()


def _layer(module: str) -> str | None:
    """The layer of a dotted module of ours (None: not ours, or the package root)."""
    parts = module.split(".")
    if parts[0] == "controllers":
        return "controllers"
    if parts[0] == "huauv_mj" and len(parts) > 1:
        return parts[1]
    return None


def _imports(path: Path) -> list[tuple[int, str]]:
    """Every module of ours that ``path`` imports, at any depth (function-level imports and
    ``if TYPE_CHECKING`` ones included: a type-only import is a dependency too): (line,
    dotted name)."""
    tree = ast.parse(path.read_text())
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for a in node.names:  # "from huauv_mj.x import y": y may be a module
                full = f"{node.module}.{a.name}"
                out.append((node.lineno, full if full in MODULES else node.module))
    return [(n, m) for n, m in out if m.split(".")[0] in ("huauv_mj", "controllers")]


def _cycles(graph: dict[str, list[str]]) -> list[list[str]]:
    """Tarjan's strongly connected components of more than one node: the cycles."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    cycles = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for v in graph:
        if v not in index:
            visit(v)
    return cycles


NATIVE = PACKAGE / "physics" / "native"


def _c_graph() -> dict[str, list[str]]:
    """The plugin's C files, each to the files whose functions it uses (calls, or takes
    the address of): from the definitions of non-static functions, comments and strings
    left out."""
    texts = {}
    for path in sorted(NATIVE.glob("*.c")):
        text = re.sub(r"/\*.*?\*/|//[^\n]*", "", path.read_text(), flags=re.S)
        texts[path.name] = re.sub(r'"(\\.|[^"\\])*"', '""', text)
    owner = {}
    for name, text in texts.items():
        for m in re.finditer(r"^(?!static)\w[\w \*]*?\b(\w+)\s*\([^;{]*\)\s*\{", text, re.M):
            owner[m.group(1)] = name
    graph = {}
    for name, text in texts.items():
        used = set(re.findall(r"\b(\w+)\b", text))
        graph[name] = sorted({f for fn, f in owner.items() if fn in used and f != name})
    return graph


def test_the_package_root_holds_only_the_layers():
    entries = {p.name for p in PACKAGE.iterdir() if p.name != "__pycache__"}
    assert entries == {"__init__.py", *(layer for layer in LAYERS if layer != "controllers")}
    assert (ROOT / "controllers").is_dir()


@pytest.mark.parametrize("module", sorted(MODULES))
def test_each_layer_imports_only_from_the_layers_below(module):
    own = _layer(module)
    if own is None:  # the package itself: only the OSMesa guard, standard library only
        targets = [target for _, target in _imports(MODULES[module])]
        assert targets == ["huauv_mj.core.gl_guard"], targets
        return
    for line, target in _imports(MODULES[module]):
        if target == "huauv_mj":
            continue  # the root (its __version__) imports nothing: it is below every layer
        theirs = _layer(target)
        assert theirs is not None, f"{module}:{line} imports the package root {target}"
        assert LAYERS.index(theirs) <= LAYERS.index(own), (
            f"{module}:{line} ({own}) imports {target} ({theirs}), a layer above it"
        )


def test_the_control_laws_import_only_the_core_and_no_mujoco():
    for module, path in MODULES.items():
        if _layer(module) != "controllers":
            continue
        tree = ast.parse(path.read_text())
        names = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
        names += [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module]
        assert not any(n.split(".")[0] in ("mujoco", "dm_control") for n in names), module
        for line, target in _imports(path):
            assert _layer(target) in ("core", "controllers"), f"{module}:{line}: {target}"


def test_no_import_cycle():
    """No cycle among every import of ours (lazy and type-only ones too)."""
    graph = {m: sorted({t for _, t in _imports(p) if t in MODULES and t != m})
             for m, p in MODULES.items()}  # fmt: skip
    cycles = _cycles(graph)
    # a package's __init__ that re-exports its own modules is not a cycle of modules
    cycles = [c for c in cycles if not all(m.startswith(c[0] + ".") or m == c[0] for m in c)]
    assert cycles == []
    assert _cycles({"a": ["b"], "b": ["a"], "c": []}) == [["a", "b"]]


def test_no_cycle_among_the_plugins_c_files():
    """The C stages use leaves (kinematics, checks, geometry) and never each other in a
    circle: the files' use of each other's functions has no cycle."""
    graph = _c_graph()
    assert {"hydro_body.c", "hydro_forces.c", "hydro_actuate.c"} <= graph.keys()
    assert "hydro_body.c" in graph["hydro_forces.c"]  # the graph sees the stages' calls
    assert _cycles(graph) == []


def _job(path: Path) -> str:
    """A module's first sentence: what its docstring says it is for."""
    doc = ast.get_docstring(ast.parse(path.read_text())) or ""
    return re.split(r"(?<=[.!?])\s+(?=[A-Z`*:])|\n\n", doc.strip())[0]


@pytest.mark.parametrize("module", sorted(MODULES))
def test_each_module_names_its_one_job(module):
    """Files by job, not by size: each module opens with one sentence saying what it is
    for, short enough to be one job (a module that needs more to say what it does is two)."""
    job = _job(MODULES[module])
    assert job, f"{module}: no docstring naming its job"
    assert len(job) <= JOB_CHARS, f"{module}: its job takes {len(job)} characters: {job[:80]}..."


def _defined_privates(tree: ast.Module) -> set[str]:
    """Private names a module defines itself: attributes it assigns, its functions and
    classes, and its methods."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            names.add(node.attr)
        elif isinstance(node, ast.FunctionDef | ast.ClassDef | ast.AsyncFunctionDef):
            names.add(node.name)
    return {n for n in names if n.startswith("_")}


@pytest.mark.parametrize("module", sorted(MODULES))
def test_modules_meet_through_public_names(module):
    """No ``other._private`` read of something another module of ours defines, and no
    ``from x import _private``."""
    tree = ast.parse(MODULES[module].read_text())
    own = _defined_privates(tree) | FOREIGN_PRIVATES
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr.startswith("_"):
            if node.attr.startswith("__") or node.attr in own:
                continue
            if isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"):
                continue
            pytest.fail(f"{module}:{node.lineno} reads {ast.unparse(node)}")
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.split(".")[0] in ("huauv_mj", "controllers"):
                private = [a.name for a in node.names if a.name.startswith("_")]
                private = [n for n in private if n != "__version__"]
                assert not private, f"{module}:{node.lineno} imports {private}"


def test_the_wheel_lists_every_subpackage():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(config["packages"])
    found = {m for m, p in MODULES.items() if p.name == "__init__.py"}
    assert found <= listed
    data = {k for k in config["package-dir"] if k}
    assert listed - found == data  # the data folders mapped into the package
    for name, folder in config["package-dir"].items():
        assert (ROOT / folder).is_dir(), name


def test_each_model_folder_has_menageries_layout():
    """models/NAME/: NAME.xml, scene.xml, its model card README.md and a LICENSE; common/ the
    ocean; each vehicle's files are its own folder's."""
    from huauv_mj.core.vehicles import MODELS_DIR, VEHICLES

    assert {p.name for p in MODELS_DIR.iterdir() if p.is_dir()} == {*VEHICLES, "common"}
    for name, vehicle in VEHICLES.items():
        folder = MODELS_DIR / name
        assert vehicle.vehicle == folder / f"{name}.xml" and vehicle.scene == folder / "scene.xml"
        for file in ("README.md", "LICENSE", f"{name}.xml", "scene.xml"):
            assert (folder / file).is_file(), f"models/{name}/{file}"
        assert "../common/ocean.xml" in vehicle.scene.read_text()
    for file in ("ocean.xml", "README.md", "LICENSE"):
        assert (MODELS_DIR / "common" / file).is_file(), f"models/common/{file}"
