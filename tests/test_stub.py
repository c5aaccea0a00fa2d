"""The _core.pyi stub is true to the compiled module: same names, same members, same signatures."""

import ast
import inspect
from pathlib import Path

import deltaph
from deltaph import _core

STUB = Path(deltaph.__file__).with_name("_core.pyi")


def stub_tree():
    tree = ast.parse(STUB.read_text())
    names, classes = set(), {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            classes[node.name] = {n.name: n for n in node.body if isinstance(n, ast.FunctionDef)}
            names.add(node.name)
        elif isinstance(node, ast.FunctionDef):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            names.add(node.target.id)
    return names, classes


def test_module_names_match():
    names, _ = stub_tree()
    public = {n for n in dir(_core) if not n.startswith("_")} | {"__version__"}
    assert names - {"F64", "PointLike"} == public


def test_class_members_match():
    _, classes = stub_tree()
    for cls_name, members in classes.items():
        cls = getattr(_core, cls_name)
        if issubclass(cls, BaseException):
            continue
        real = {n for n in dir(cls) if not n.startswith("_")} | {n for n in ("__init__", "__iter__", "__next__", "__len__") if n in cls.__dict__ or (n == "__init__" and "__new__" in cls.__dict__)}
        stub = set(members)
        assert {m for m in stub if not m.startswith("_")} == {m for m in real if not m.startswith("_")}, cls_name
        for dunder in ("__iter__", "__next__", "__len__"):
            assert (dunder in stub) == (dunder in cls.__dict__), (cls_name, dunder)


def test_method_parameters_match():
    _, classes = stub_tree()
    for cls_name, members in classes.items():
        cls = getattr(_core, cls_name)
        for name, fn in members.items():
            if name.startswith("__") or isinstance(inspect.getattr_static(cls, name), property) or not hasattr(cls, name):
                continue
            obj = getattr(cls, name)
            sig = getattr(obj, "__text_signature__", None)
            if sig is None:
                continue
            real = [p.strip().split("=")[0].lstrip("*") for p in sig.strip("()").split(",") if p.strip() and p.strip() not in ("$self", "/", "*", "$cls")]
            stub = [a.arg for a in fn.args.args + fn.args.kwonlyargs if a.arg not in ("self",)]
            assert real == stub, (cls_name, name, real, stub)
    assert [a.strip().split("=")[0] for a in _core.plan.__text_signature__.strip("()").split(",")] == ["task", "p1", "p2", "robot"]


def test_py_typed_ships():
    assert STUB.with_name("py.typed").exists()
