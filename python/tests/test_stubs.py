"""The hand-kept stubs (mimu/_mimu.pyi) name every function and class of the compiled module,
with the same parameters in the same order as the functions take them."""
import ast
import inspect
import os

import mimu
from mimu import _mimu

STUBS = os.path.join(os.path.dirname(mimu.__file__), "_mimu.pyi")


def stub_tree():
    with open(STUBS) as f:
        return ast.parse(f.read())


def test_every_public_name_has_a_stub():
    tree = stub_tree()
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    stubbed |= {t.id for n in tree.body if isinstance(n, ast.AnnAssign) for t in [n.target]}
    missing = [name for name in mimu.__all__ if name not in stubbed]
    assert not missing, missing


def test_function_parameters_match_the_stubs():
    for node in stub_tree().body:
        if not isinstance(node, ast.FunctionDef):
            continue
        f = getattr(_mimu, node.name)
        real = [(p.name, p.kind) for p in inspect.signature(f).parameters.values()
                if p.kind != p.VAR_KEYWORD]
        a = node.args
        stub = [(x.arg, inspect.Parameter.POSITIONAL_OR_KEYWORD) for x in a.posonlyargs + a.args]
        stub += [(x.arg, inspect.Parameter.KEYWORD_ONLY) for x in a.kwonlyargs]
        # **read_options are spelled out in the stubs: the leading parameters must agree
        assert stub[:len(real)] == real, (node.name, stub, real)
        extra = {n for n, _ in stub[len(real):]}
        assert extra <= {"time_unit", "topics", "max_gap_s", "sync_tolerance_s"}, node.name
