"""The hand-written type stubs (tubesynth/_native.pyi) name exactly what the native module has:
every class, function and exception, and every public attribute and method of the classes."""

import ast
import pathlib

import tubesynth
from tubesynth import _native

STUB = pathlib.Path(tubesynth.__file__).with_name("_native.pyi")


def stub_names():
    tree = ast.parse(STUB.read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            top.add(node.name)
            names = {
                n.target.id if isinstance(n, ast.AnnAssign) else n.name
                for n in node.body
                if isinstance(n, (ast.AnnAssign, ast.FunctionDef))
            }
            # __init__, __len__ and the like are typing only; dir() shows every class's
            members[node.name] = {n for n in names if not n.startswith("_")}
        elif isinstance(node, ast.FunctionDef):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            top.add(node.target.id)
    return top, members


def test_the_stubs_match_the_module():
    top, members = stub_names()
    aliases = {"Vector", "PathLike", "Obstacle"}
    module = {n for n in dir(_native) if not n.startswith("_")} | {"__version__"}
    assert top - aliases - {"__version__"} == module - {"__version__"}
    for cls, names in members.items():
        if issubclass(getattr(_native, cls), Exception):
            continue
        public = {n for n in dir(getattr(_native, cls)) if not n.startswith("_")}
        assert names == public, cls
