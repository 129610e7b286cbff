"""The package's layers: every import (at module level or inside a function) points down, and the
module graph has no cycle.

Layers, lowest first (the order of ``LAYERS``): a module may import modules of its own layer or
of a lower one.  ``symbolic`` derives formulas and imports nothing of the rest; the compiled
``agents`` (policies, controllers) sit below ``sim`` because the game loop calls them.

``figures`` stands apart: it draws data it is given, so it imports ``core`` and ``figures``
alone (:func:`figure_imports`), and whatever computes a figure's data lives below it.
"""
import ast
from pathlib import Path

import hydrotheory

PACKAGE = Path(hydrotheory.__file__).parent
LAYERS = ["core", "symbolic", "physics", "agents", "sim", "theory", "analysis", "learning", "figures", "sweep",
          "reproduce", "commands", "cli"]


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph() -> dict:
    graph = {}
    for path in PACKAGE.rglob("*.py"):
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("hydrotheory"):
                deps.add(node.module)
                deps.update(f"{node.module}.{a.name}" for a in node.names)
            elif isinstance(node, ast.Import):
                deps.update(a.name for a in node.names if a.name.startswith("hydrotheory"))
        graph[_module_name(path)] = deps
    known = set(graph)
    return {m: {d for d in deps if d in known and d != m} for m, deps in graph.items()}


def layer(module: str) -> int:
    parts = module.split(".")
    return -1 if len(parts) == 1 else LAYERS.index(parts[1])


def test_every_module_belongs_to_a_layer():
    stray = [m for m in import_graph() if m != "hydrotheory" and m.split(".")[1] not in LAYERS]
    assert not stray, f"modules outside the layers {LAYERS}: {stray}"


def upward_imports(graph) -> list:
    return sorted(f"{m} -> {d}" for m, deps in graph.items() for d in deps if m != "hydrotheory" and layer(d) > layer(m))


def test_imports_point_down():
    upward = upward_imports(import_graph())
    assert not upward, "upward imports:\n" + "\n".join(upward)


def test_no_import_cycle():
    graph = import_graph()
    # a package's __init__ is a parent of its modules, not a dependant: drop parent edges
    graph = {m: {d for d in deps if not m.startswith(d + ".")} for m, deps in graph.items()}
    state, stack, cycles = {}, [], []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for d in sorted(graph[m]):
            if state.get(d) == 1:
                cycles.append(stack[stack.index(d):] + [d])
            elif d not in state:
                visit(d)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_the_checker_sees_a_planted_upward_import():
    """The test can fail: a core module importing the learner is reported."""
    graph = import_graph()
    graph["hydrotheory.core.params"] = graph["hydrotheory.core.params"] | {"hydrotheory.learning.nac"}
    assert upward_imports(graph) == ["hydrotheory.core.params -> hydrotheory.learning.nac"]


#: What the drawing layer may import: a figure takes its data as arguments.
FIGURES_MAY_IMPORT = ("core", "figures")


def figure_imports(graph) -> list:
    """Imports of a ``figures`` module of anything but ``core`` and ``figures``."""
    return sorted(f"{m} -> {d}" for m, deps in graph.items() for d in deps
                  if m.split(".")[1:2] == ["figures"] and d.split(".")[1:2] not in [[p] for p in FIGURES_MAY_IMPORT])


def test_figures_import_only_core_and_figures():
    beyond = figure_imports(import_graph())
    assert not beyond, "figures/ computes (it may import only core and figures):\n" + "\n".join(beyond)


def test_the_checker_sees_a_figure_that_plays_a_game():
    """The test can fail: a figure module importing the game loop is reported, one importing core is not."""
    graph = import_graph()
    graph["hydrotheory.figures.fig1_model"] = graph["hydrotheory.figures.fig1_model"] | {
        "hydrotheory.sim.game", "hydrotheory.core.params"}
    assert figure_imports(graph) == ["hydrotheory.figures.fig1_model -> hydrotheory.sim.game"]
