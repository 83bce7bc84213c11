"""Rules of the package's shape (issue 12), read from the source with ``ast`` (nothing is imported):

* the installed library never runs git: run scripts may (``runs/_common.py``), ``src/marsflap`` may not;
* imports run only downward through the layers
  physics <- cfd <- surrogate <- components <- groups <- problems <- campaign, explore <- api, cli, n2,
  lazy (function-level) imports included, except the known exceptions listed below with their reason;
* no import circle inside a layer, function-level imports included (issue 21);
* no module is over MAX_MODULE_LINES lines: a longer one is split by job (issue 21).
"""

import ast
import re
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "marsflap"

#: layer of each subpackage or top-level module of marsflap; a module may import its own layer and
#: the layers below.  ``solver`` is the deprecated alias of ``cfd``; the package root only holds
#: ``__version__``.
LAYERS = {
    "__init__": 0, "physics": 0, "_openmdao_compat": 0, "variables": 0, "block_lu": 0,
    "cfd": 1, "solver": 1,
    "surrogate": 2,
    "components": 3,
    "groups": 4,
    "problems": 5,
    "campaign": 6, "explore": 6,
    "api": 7, "cli": 7, "cli_arguments": 7, "cli_bands": 7, "cli_mission": 7, "cli_optimise": 7, "cli_size": 7,
    "n2": 7, "__main__": 7,
}

#: (importing module, imported module): why it is allowed for now.  Each entry must still occur (a
#: fixed one fails the test until it is removed here).
KNOWN_EXCEPTIONS = {}

#: the most lines a module under src/marsflap may have (issue 21, item 4)
MAX_MODULE_LINES = 450

#: how a module could run git: the executable's name as a command or its first word, or a git library
GIT_MODULES = ("git", "pygit2", "dulwich")


def _modules():
    """(dotted name, path, package) of every module under src/marsflap."""
    for path in sorted(SRC.rglob("*.py")):
        parts = ("marsflap", *path.relative_to(SRC).with_suffix("").parts)
        package = parts[:-1] if parts[-1] != "__init__" else parts[:-1]
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        yield name, path, package


def _layer_key(name):
    parts = name.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _imports(path, package):
    """(line, absolute dotted target) of every import in the file, at any depth."""
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = list(package[:len(package) - (node.level - 1)])
                if node.module:
                    yield node.lineno, ".".join(base + [node.module])
                else:                                    # from . import x: x is a module or a name
                    for alias in node.names:
                        yield node.lineno, ".".join(base + [alias.name])
            else:
                yield node.lineno, node.module


def test_every_module_has_a_layer():
    missing = sorted({_layer_key(name) for name, _, _ in _modules()} - set(LAYERS))
    assert not missing, f"give these parts of marsflap a layer in LAYERS: {missing}"


def test_imports_run_only_downward():
    upward, seen = [], set()
    for name, path, package in _modules():
        own = LAYERS[_layer_key(name)]
        for line, target in _imports(path, package):
            if not (target == "marsflap" or target.startswith("marsflap.")):
                continue
            key = _layer_key(target)
            if key == "__version__":
                key = "__init__"
            if LAYERS[key] <= own:
                continue
            exc = next(((a, b) for a, b in KNOWN_EXCEPTIONS if a == name and target.startswith(b)), None)
            if exc is not None:
                seen.add(exc)
                continue
            upward.append(f"{path.relative_to(SRC.parent)}:{line}: {name} (layer {own}) imports {target} "
                          f"(layer {LAYERS[key]})")
    assert not upward, "imports that run up the layers:\n" + "\n".join(upward)
    stale = sorted(set(KNOWN_EXCEPTIONS) - seen)
    assert not stale, f"these exceptions no longer occur, remove them from KNOWN_EXCEPTIONS: {stale}"


def _import_graph(modules):
    """{module: {(line, imported module)}} over ``modules`` ((dotted name, path, package) triples):
    every import at any depth (function-level included) whose target is one of the modules, resolved
    to the longest module name it starts with; a package's own ``__init__`` is not an edge of its
    submodules' imports."""
    names = {name for name, _, _ in modules}
    graph = {}
    for name, path, package in modules:
        edges = graph.setdefault(name, set())
        for line, target in _imports(path, package):
            parts = target.split(".")
            hit = next((".".join(parts[:i]) for i in range(len(parts), 0, -1) if ".".join(parts[:i]) in names), None)
            if hit is not None and hit != name and not name.startswith(hit + "."):
                edges.add((line, hit))
    return graph


def _circles(graph):
    """Each import circle of ``graph`` (a strongly connected set of two or more modules), as a sorted
    list of module names; Tarjan's algorithm, iterative."""
    index, low, on_stack, stack, out, counter = {}, {}, set(), [], [], [0]
    succ = {n: sorted({t for _, t in edges if t in graph}) for n, edges in graph.items()}
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(succ[root]))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, it = work[-1]
            nxt = next(it, None)
            if nxt is not None:
                if nxt not in index:
                    index[nxt] = low[nxt] = counter[0]
                    counter[0] += 1
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, iter(succ[nxt])))
                elif nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                scc = []
                while True:
                    m = stack.pop()
                    on_stack.discard(m)
                    scc.append(m)
                    if m == node:
                        break
                if len(scc) > 1:
                    out.append(sorted(scc))
    return out


def test_no_import_circle_inside_a_layer():
    """Issue 21, item 5: imports inside one layer (a package's modules among themselves) form no
    circle, function-level imports included (a lazy import hides a circle from Python, not from the
    design: ``hover_vehicle -> problem -> mission_sizing -> mission_scan -> problem`` was one)."""
    modules = list(_modules())
    graph = _import_graph(modules)
    same_layer = {name: {(line, t) for line, t in edges if LAYERS[_layer_key(t)] == LAYERS[_layer_key(name)]}
                  for name, edges in graph.items()}
    circles = _circles(same_layer)
    text = []
    for scc in circles:
        members = set(scc)
        text.append(" -> ".join(scc) + ": " + "; ".join(
            f"{a} imports {b} (line {line})" for a in scc for line, b in sorted(same_layer[a]) if b in members))
    assert not circles, "import circles inside a layer:\n" + "\n".join(text)


def test_the_circle_check_sees_a_function_level_circle(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from . import b\n")
    (pkg / "b.py").write_text("def f():\n    from .c import g\n    return g\n")
    (pkg / "c.py").write_text("import os\n\ndef g():\n    from .a import b\n")
    (pkg / "d.py").write_text("from .a import b\n")
    modules = [(f"pkg.{p.stem}" if p.stem != "__init__" else "pkg", p, ("pkg",)) for p in sorted(pkg.glob("*.py"))]
    graph = _import_graph(modules)
    assert (2, "pkg.c") in graph["pkg.b"]
    assert _circles(graph) == [["pkg.a", "pkg.b", "pkg.c"]]
    (pkg / "c.py").write_text("import os\n")
    assert _circles(_import_graph(modules)) == []


def _too_long(paths, limit=MAX_MODULE_LINES):
    """(path, lines) of each file in ``paths`` with more than ``limit`` lines."""
    out = []
    for path in paths:
        n = len(path.read_text().splitlines())
        if n > limit:
            out.append((path, n))
    return out


def test_no_module_is_over_the_line_limit():
    long = [f"{path.relative_to(SRC.parent)}: {n} lines" for path, n in
            _too_long(path for _, path, _ in _modules())]
    assert not long, (f"modules over {MAX_MODULE_LINES} lines (split each by job, with names that say "
                      f"the job):\n" + "\n".join(long))


def test_the_line_limit_names_each_long_module(tmp_path):
    short, at_limit, long = tmp_path / "short.py", tmp_path / "at_limit.py", tmp_path / "long.py"
    short.write_text("x = 1\n")
    at_limit.write_text("x = 1\n" * MAX_MODULE_LINES)
    long.write_text("x = 1\n" * (MAX_MODULE_LINES + 1))
    assert _too_long([short, at_limit, long]) == [(long, MAX_MODULE_LINES + 1)]


#: issue 21 item 1: the run scripts are thin (arguments, plots through the library, commits)
MAX_RUNS_LINES = 2500


def test_the_run_scripts_are_thin():
    """runs/ stays under MAX_RUNS_LINES lines in all, and no script draws a figure itself: the
    figures are library functions (``*_plots`` modules, ``campaign.run_outputs.pyplot``)."""
    scripts = sorted((SRC.parents[1] / "runs").glob("*.py"))
    total = sum(len(p.read_text().splitlines()) for p in scripts)
    assert total < MAX_RUNS_LINES, f"runs/ holds {total} lines (goal: under {MAX_RUNS_LINES})"
    drawing = [p.name for p in scripts if "matplotlib" in p.read_text()]
    assert not drawing, f"run scripts that import matplotlib (move the figure into the library): {drawing}"


def _git_invocations(path):
    """(line, what) of every way the file could run git: a string constant that is the command
    ``git`` or starts with ``git `` (an argv list, a shell line, shutil.which) or a git library import."""
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            text = node.value.strip()
            if text == "git" or text.startswith("git ") or text.endswith("/git"):
                yield node.lineno, repr(node.value)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] in GIT_MODULES:
                    yield node.lineno, f"import {alias.name}"
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module \
                and node.module.split(".")[0] in GIT_MODULES:
            yield node.lineno, f"from {node.module} import ..."


def test_the_library_never_runs_git():
    found = [f"{path.relative_to(SRC.parent)}:{line}: {what}"
             for _, path, _ in _modules() for line, what in _git_invocations(path)]
    assert not found, ("the installed library must not run git (run scripts may: runs/_common.py):\n"
                       + "\n".join(found))


@pytest.mark.parametrize("source, hits", [
    ('subprocess.run(["git", "add", "--", *paths])', 1),
    ('subprocess.check_output("git rev-parse HEAD", shell=True)', 1),
    ('shutil.which("git")', 1),
    ('import git', 1),
    ('from pygit2 import Repository', 1),
    ('x = "digit"; y = "a git repository"', 0),
])
def test_the_git_scan_sees_each_way_of_running_git(tmp_path, source, hits):
    path = tmp_path / "m.py"
    path.write_text(source + "\n")
    assert len(list(_git_invocations(path))) == hits


# ------------------------------------------------------------------------------------------------
# comments say what the code is, not its history, and cite files the repository has
# ------------------------------------------------------------------------------------------------
def _source_lines():
    for path in sorted(SRC.rglob("*.py")):
        for number, line in enumerate(path.read_text().splitlines(), 1):
            yield path, number, line


def test_no_history_notes_in_the_code():
    """'moved here from X in issue 12', 'renamed in issue 12': history belongs in git."""
    import re
    notes = [f"{path.relative_to(SRC)}:{n}: {line.strip()}" for path, n, line in _source_lines()
             if re.search(r"\b(moved|renamed|moved out)\b[^.]*\bin issue \d+", line, re.I)]
    assert not notes, notes


def test_no_citations_of_notes_outside_the_repository():
    cited = [f"{path.relative_to(SRC)}:{n}: {line.strip()}" for path, n, line in _source_lines()
             if "../shared/" in line or re.search(r"(?<![\w/])notes/\w+\.md", line)]
    assert not cited, cited


def test_api_is_re_exports_only_with_a_complete_all():
    """api.py is the contract: it defines nothing (no function, class or constant of its own), every
    public name it holds is in __all__, every name of __all__ exists, and the classes a design card
    names (the NS component, the IPOPT driver, the mission groups) are there (issue 21)."""
    import ast

    import marsflap.api as api
    tree = ast.parse((SRC / "api.py").read_text())
    own = [type(n).__name__ for n in tree.body
           if not isinstance(n, (ast.Import, ast.ImportFrom, ast.Expr)) and not (
               isinstance(n, ast.Assign) and [t.id for t in n.targets if isinstance(t, ast.Name)] == ["__all__"])]
    assert not own, f"api.py defines {own}: move the logic to the module that does the job"
    public = {n for n in vars(api) if not n.startswith("_")}
    assert public - set(api.__all__) == set(), public - set(api.__all__)
    assert set(api.__all__) - public == set()
    assert len(api.__all__) == len(set(api.__all__))
    for name in ("NavierStokesVerification", "CasadiIpoptDriver", "MissionSizing", "MissionBudget",
                 "size_design", "HoverVehicle"):
        assert name in api.__all__, name
    assert "np" not in public and "math" not in public


def test_api_exports_every_entry_point_class():
    """Every class pyproject.toml registers as an OpenMDAO plugin (component, group, driver, surrogate
    model) is in marsflap.api.__all__, as the same object."""
    import importlib
    import tomllib

    import marsflap.api as api
    project = tomllib.loads((SRC.parents[1] / "pyproject.toml").read_text())["project"]["entry-points"]
    targets = [t for group, entries in project.items() if group.startswith("openmdao_") for t in entries.values()]
    assert len(targets) > 20
    for target in targets:
        module, name = target.split(":")
        assert name in api.__all__, f"{target} is an entry point but not in marsflap.api.__all__"
        assert getattr(api, name) is getattr(importlib.import_module(module), name), target
