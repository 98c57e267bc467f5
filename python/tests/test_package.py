"""What the installed package ships: the type stubs of the native module, matching it."""

from __future__ import annotations

import ast
import importlib.resources

import uavplan
from uavplan import _native


def stub_tree() -> ast.Module:
    return ast.parse((importlib.resources.files("uavplan") / "_native.pyi").read_text(encoding="utf-8"))


def test_the_package_is_typed():
    files = importlib.resources.files("uavplan")
    assert (files / "py.typed").is_file()
    assert (files / "_native.pyi").is_file()


def test_the_stubs_name_every_native_function_class_and_constant():
    tree = stub_tree()
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    stubbed |= {n.target.id for n in tree.body if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)}
    native = {n for n in dir(_native) if not n.startswith("_")}
    assert stubbed == native


def test_the_stubs_of_the_classes_name_their_methods():
    for cls in (n for n in stub_tree().body if isinstance(n, ast.ClassDef)):
        stubbed = {n.name for n in cls.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("__")}
        native = {n for n in dir(getattr(_native, cls.name)) if not n.startswith("_")}
        assert stubbed == native, cls.name


def test_the_stubs_give_the_functions_parameters():
    for fn in (n for n in stub_tree().body if isinstance(n, ast.FunctionDef)):
        stubbed = [a.arg for a in fn.args.args]
        sig = getattr(_native, fn.name).__text_signature__
        native = [p.strip().split("=")[0] for p in sig.strip("()").split(",") if p.strip()]
        assert stubbed == native, fn.name


def test_the_public_api():
    for name in uavplan.__all__:
        assert hasattr(uavplan, name), name
    sc = uavplan.Scenario.preset("static-2")
    for method in uavplan.METHODS:
        assert uavplan.plan(sc, method=method).method == method
    assert "static-1" in uavplan.Scenario.presets()
    assert uavplan.__version__ == _native.VERSION
