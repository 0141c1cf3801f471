"""What a notebook shows as help: every public name has a docstring, and the type stubs
(__init__.pyi) declare exactly the public names, with every member the classes have."""

import ast
import inspect
from pathlib import Path

import slamlab


def stub_tree():
    return ast.parse((Path(slamlab.__file__).parent / "__init__.pyi").read_text())


def public_members(cls):
    return {n for n in dir(cls) if not n.startswith("_")}


def test_every_public_name_has_a_docstring():
    for name in slamlab.__all__:
        obj = getattr(slamlab, name)
        assert inspect.getdoc(obj), name
        if inspect.isclass(obj) and not issubclass(obj, Exception):
            for member in public_members(obj):
                assert inspect.getdoc(getattr(obj, member)), f"{name}.{member}"


def test_stubs_declare_the_public_api():
    tree = stub_tree()
    declared = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            declared[node.name] = node
    assert set(declared) | {"mrclam"} == set(slamlab.__all__)
    for name, node in declared.items():
        if not isinstance(node, ast.ClassDef) or issubclass(getattr(slamlab, name), Exception):
            continue
        members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        members |= {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
        assert public_members(getattr(slamlab, name)) == members - {"__init__"}, name
    mrclam_stub = ast.parse((Path(slamlab.__file__).parent / "mrclam.pyi").read_text())
    assert [n.name for n in mrclam_stub.body if isinstance(n, ast.FunctionDef)] == ["load"]
