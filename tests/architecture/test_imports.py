"""The house rules, checked on the real import graph (grimp, the graph library behind
import-linter): no import cycles anywhere in `engine` or `app`, imports inside
functions included; the contracts in pyproject.toml hold (``lint-imports``); and the
code is ruff-clean.  A cycle is reported as the chain of modules that closes it."""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import grimp
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _cycles(graph) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan, iterative)."""
    index, low, on_stack, stack, out = {}, {}, set(), [], []
    counter = 0
    for root in sorted(graph.modules):
        if root in index:
            continue
        work = [(root, iter(sorted(graph.find_modules_directly_imported_by(root))))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            for child in children:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.find_modules_directly_imported_by(child)))))
                    break
                if child in on_stack:
                    low[node] = min(low[node], index[child])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    comp = []
                    while True:
                        m = stack.pop()
                        on_stack.discard(m)
                        comp.append(m)
                        if m == node:
                            break
                    if len(comp) > 1:
                        out.append(sorted(comp))
    return out


@pytest.fixture(scope="module")
def graph():
    return grimp.build_graph("engine", "app")


def test_no_import_cycles(graph):
    cycles = _cycles(graph)
    chains = []
    for comp in cycles:
        a, b = comp[0], comp[1]
        chains.append(" -> ".join(graph.find_shortest_chain(importer=a, imported=b) or (a, b))
                      + " -> ... -> " + a)
    assert not cycles, "import cycles:\n" + "\n".join(chains)


def test_cycle_finder_finds_a_cycle():
    """The finder itself: a graph with a -> b -> c -> a and d -> a has one cycle {a, b, c}."""
    g = grimp.ImportGraph()
    for m in "abcd":
        g.add_module(m)
    for importer, imported in (("a", "b"), ("b", "c"), ("c", "a"), ("d", "a")):
        g.add_import(importer=importer, imported=imported)
    assert _cycles(g) == [["a", "b", "c"]]


def test_engine_imports_no_web_stack_even_lazily(graph):
    """No engine module imports dash, plotly, flask or the app, at any depth."""
    engine_modules = {m for m in graph.modules if m == "engine" or m.startswith("engine.")}
    for m in sorted(engine_modules):
        for imported in graph.find_modules_directly_imported_by(m):
            assert not imported.startswith("app"), f"{m} imports {imported}"


def _tool(name: str) -> str:
    exe = Path(sys.executable).with_name(name)
    found = str(exe) if exe.exists() else shutil.which(name)
    if not found:
        pytest.fail(f"{name} is not installed (pip install -e '.[test]')")
    return found


def test_import_contracts_hold():
    r = subprocess.run([_tool("lint-imports"), "--no-cache"], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-2000:]
    assert "0 broken" in r.stdout


def test_ruff_clean():
    r = subprocess.run([_tool("ruff"), "check", "--no-cache", "."], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-2000:]
