"""The code's structure: one adapter class, each helper defined once, no import cycles.

Read from the source with ``ast`` (function-level imports included, ``if TYPE_CHECKING:``
blocks left out, since they never run), so that a cycle or a second definition fails here
rather than at some caller's first import. Each check has its negative control on a small
synthetic package or source where the checked thing is deliberately wrong.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import harness
from harness.engines import Engine, EngineAdapter, engine, engine_names

ROOT = Path(harness.__file__).parent


def _module_name(path: Path, root: Path) -> str:
    parts = path.relative_to(root.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _imports(tree: ast.AST, package: str) -> set[str]:
    """Every module an import statement names, at any depth but under TYPE_CHECKING
    (``package``: the one relative imports start from)."""
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join([*package.split(".")[:len(package.split(".")) - node.level + 1],
                                 *([base] if base else [])])
            found.add(base)
            found.update(f"{base}.{alias.name}" for alias in node.names)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def import_graph(root: Path) -> dict[str, set[str]]:
    """Module -> the modules of the same package tree it imports."""
    paths = {_module_name(p, root): p for p in root.rglob("*.py")}
    graph = {}
    for name, path in paths.items():
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        imports = _imports(ast.parse(path.read_text(encoding="utf-8")), package)
        graph[name] = {m for m in imports if m in paths and m != name}
    return graph


def cycles(graph: dict[str, set[str]], within: str) -> list[tuple[str, ...]]:
    """Every import cycle among the modules whose names start with ``within``."""
    nodes = {n for n in graph if n.startswith(within)}
    found, state = [], {}

    def walk(node: str, path: list[str]) -> None:
        state[node] = "open"
        for nxt in sorted(graph[node] & nodes):
            if state.get(nxt) == "open":
                found.append(tuple(path[path.index(nxt):] + [nxt]))
            elif nxt not in state:
                walk(nxt, [*path, nxt])
        state[node] = "done"

    for node in sorted(nodes):
        if node not in state:
            walk(node, [node])
    return found


def _write(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root / "pkg"


# -- import cycles -----------------------------------------------------------------------------
def test_the_harness_has_no_import_cycle():
    """None at function level either (the house issue found benchmarks <-> floor, job <->
    computation, and summary <-> plots <-> record)."""
    assert cycles(import_graph(ROOT), "harness") == []


def test_the_analysis_imports_none_of_its_sinks():
    graph = import_graph(ROOT)
    assert not graph["harness.sweep.analysis"] & {"harness.sweep.summary",
                                                  "harness.sweep.plots",
                                                  "harness.sweep.record"}


def test_a_function_level_cycle_is_found_and_type_checking_is_not(tmp_path):
    """Negative control: a cycle closed by an import inside a function is a cycle; one closed
    only under ``if TYPE_CHECKING:`` is not."""
    pkg = _write(tmp_path, {
        "pkg/__init__.py": "",
        "pkg/a.py": "from pkg.b import f\n",
        "pkg/b.py": "def f():\n    from pkg import a\n    return a\n",
        "pkg/c.py": ("from typing import TYPE_CHECKING\n"
                     "if TYPE_CHECKING:\n    from pkg.d import x\n"),
        "pkg/d.py": "from pkg.c import y\n",
    })
    assert cycles(import_graph(pkg), "pkg") == [("pkg.a", "pkg.b", "pkg.a")]


# -- production code and the test helper --------------------------------------------------------
def _modules_importing(root: Path, target: str) -> list[str]:
    return sorted(name for name, imports in import_graph(root).items()
                  if target in imports and name != target)


def test_production_code_never_imports_the_test_helper():
    assert _modules_importing(ROOT, "harness.testing") == []


def test_an_import_of_the_test_helper_is_found(tmp_path):
    """Negative control: a module importing the helper, at function level, is named."""
    pkg = _write(tmp_path, {"pkg/__init__.py": "", "pkg/testing.py": "x = 1\n",
                            "pkg/user.py": "def f():\n    from pkg.testing import x\n"})
    assert _modules_importing(pkg, "pkg.testing") == ["pkg.user"]


# -- each definition once -------------------------------------------------------------------------
def definitions(root: Path, name: str) -> list[str]:
    """The modules that define a top-level class or function called ``name``."""
    out = []
    for path in sorted(root.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        if any(isinstance(n, ast.ClassDef | ast.FunctionDef) and n.name == name
               for n in tree.body):
            out.append(_module_name(path, root))
    return out


@pytest.mark.parametrize(("name", "home"), [("Axis", "harness.engines.axis"),
                                            ("relative_error", "harness.arrays"),
                                            ("relative_error_map", "harness.arrays"),
                                            ("EngineAdapter", "harness.engines.adapter")])
def test_each_helper_is_defined_once(name, home):
    assert definitions(ROOT, name) == [home]


def test_a_second_definition_is_found(tmp_path):
    """Negative control: the same class written in two modules is two definitions."""
    pkg = _write(tmp_path, {"pkg/__init__.py": "", "pkg/a.py": "class Axis:\n    pass\n",
                            "pkg/b.py": "class Axis:\n    pass\n"})
    assert definitions(pkg, "Axis") == ["pkg.a", "pkg.b"]


def test_the_engines_share_one_axis():
    from harness.engines.axis import Axis
    from harness.engines.drake.coordinates import Axis as DrakeAxis
    from harness.engines.mujoco.coordinates import Axis as MujocoAxis

    assert DrakeAxis is Axis and MujocoAxis is Axis


# -- the one adapter class ------------------------------------------------------------------------
def test_every_registered_engine_is_the_one_adapter_class():
    for name in engine_names():
        adapter = engine(name)
        assert type(adapter) is EngineAdapter and isinstance(adapter, Engine)
        assert adapter.name == name and adapter.default_integrator in adapter.Integrator


def test_no_engine_package_defines_an_engine_class():
    """Negative control for the count above is ``test_a_second_definition_is_found``."""
    classes = {n.name for p in (ROOT / "engines").rglob("__init__.py")
               for n in ast.parse(p.read_text()).body if isinstance(n, ast.ClassDef)}
    assert classes <= {"Engine", "EngineUnavailable"}


def _adapter(calls: list) -> EngineAdapter:
    import enum

    class Steps(enum.Enum):
        A = "a"
        B = "b"

    def simulate(model, excitation, *, t_end, dt, integrator):
        calls.append((model, excitation, t_end, dt, integrator))
        return "response"

    return EngineAdapter("toy", Steps, Steps.A, lambda m: ("built", m),
                         lambda m: ("matrices", m), simulate)


def test_the_adapter_forwards_and_supplies_the_default_integrator():
    calls: list = []
    toy = _adapter(calls)
    assert toy.build("m") == ("built", "m") and toy.matrices("m") == ("matrices", "m")
    assert toy.simulate("m", "x", t_end=1.0, dt=0.1) == "response"
    toy.simulate("m", "x", t_end=1.0, dt=0.1, integrator=toy.Integrator.B)
    assert [c[-1] for c in calls] == [toy.Integrator.A, toy.Integrator.B]


def test_a_default_integrator_of_another_engine_is_refused():
    import enum

    toy = _adapter([])
    Other = enum.Enum("Other", "X")
    with pytest.raises(ValueError, match="default integrator"):
        EngineAdapter("toy", toy.Integrator, Other.X, toy.build_fn, toy.matrices_fn,
                      toy.simulate_fn)


def test_a_patched_engine_object_is_what_the_sources_run(monkeypatch, half_car):
    """A test breaks an engine on the registry's object, and ``respond`` (the nightly job's
    way in) runs the broken one; patching the package's module function, the old way, no
    longer reaches it (the control: that patch leaves the engine working)."""
    import harness.engines.mujoco as mj
    from harness.inputs.excitation import Excitation
    from harness.sources import Source, respond

    road = Excitation.zero(half_car.input_names)

    def broken(*_args, **_kwargs):
        raise RuntimeError("solver exploded")

    monkeypatch.setattr(mj, "simulate", broken)
    assert respond(Source.MUJOCO, half_car, road, t_end=0.01, dt=1e-3).q.shape[0] == 11
    monkeypatch.setattr(engine("mujoco"), "simulate_fn", broken)
    with pytest.raises(RuntimeError, match="solver exploded"):
        respond(Source.MUJOCO, half_car, road, t_end=0.01, dt=1e-3)


# -- relative errors -----------------------------------------------------------------------------
def test_one_relative_error_everywhere():
    from harness import arrays, testing
    from harness.check import compare

    assert compare.relative_error is arrays.relative_error is testing.relative_error


def test_relative_error_refuses_other_shapes():
    """Broadcasting a row against a matrix would compare wrong entries; control: equal shapes
    compare."""
    from harness.arrays import relative_error

    with pytest.raises(ValueError, match="shapes differ"):
        relative_error([[1.0, 2.0], [3.0, 4.0]], [1.0, 2.0])
    assert relative_error([1.0, 2.5], [1.0, 2.0]) == 0.25
