"""The package as installed: the type stubs (python/tava/_tava.pyi, __init__.pyi) name every public class,
function and attribute of the extension and no other, with the docstrings; py.typed is shipped; another Python
than the one the extension was built for gets an ImportError naming both."""

import ast
import inspect
import os
import shutil
import subprocess
import sys

import tava
from tava import _tava


def stub(name):
    path = os.path.join(os.path.dirname(tava.__file__), name)
    with open(path, encoding="utf-8") as f:
        return ast.parse(f.read())


def public(names):
    return {n for n in names if not n.startswith("__")}


def test_py_typed_is_shipped():
    assert os.path.isfile(os.path.join(os.path.dirname(tava.__file__), "py.typed"))


def test_extension_stub_names_every_class_function_and_attribute():
    tree = stub("_tava.pyi")
    classes = {node.name: node for node in tree.body if isinstance(node, ast.ClassDef)}
    functions = {node.name for node in tree.body if isinstance(node, ast.FunctionDef)}
    runtime = {n for n in dir(_tava) if not n.startswith("__")}
    runtime_classes = {n for n in runtime if inspect.isclass(getattr(_tava, n))}
    assert set(classes) == runtime_classes
    assert functions == runtime - runtime_classes
    for name, node in classes.items():
        members = set()
        for item in node.body:
            if isinstance(item, ast.FunctionDef):
                members.add(item.name)
            elif isinstance(item, ast.AnnAssign):
                members.add(item.target.id)
        cls = getattr(_tava, name)
        own = {n for n in vars(cls) if not n.startswith("_")}
        if issubclass(cls, BaseException):
            own = set()
        assert public(members) == own, name


def test_stub_docstrings_are_the_module_docstrings():
    tree = stub("_tava.pyi")
    for node in tree.body:
        if isinstance(node, ast.ClassDef) and not issubclass(getattr(_tava, node.name), BaseException):
            doc = ast.get_docstring(node, clean=False)
            assert doc is not None and doc == getattr(_tava, node.name).__doc__, node.name


def test_package_stub_names_the_package_api():
    tree = stub("__init__.pyi")
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names.add(node.name)
        elif isinstance(node, ast.ImportFrom):
            names.update(alias.asname for alias in node.names)
    assert set(tava.__all__) <= names
    for name in ("simulate", "read_study", "irl", "StudyData"):
        node = next(n for n in tree.body if getattr(n, "name", None) == name)
        assert ast.get_docstring(node, clean=False) == getattr(tava, name).__doc__, name


def test_another_python_gets_an_import_error_naming_the_built_for_version(tmp_path):
    copy = tmp_path / "tava"
    shutil.copytree(os.path.dirname(tava.__file__), copy)
    (copy / "_build.py").write_text('PYTHON_VERSION = (3, 4)\nPYTHON_EXECUTABLE = "/usr/bin/python3.4"\n')
    done = subprocess.run([sys.executable, "-c", "import tava"], cwd=tmp_path, capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": str(tmp_path)})
    assert done.returncode == 1
    here = "%d.%d" % sys.version_info[:2]
    assert "ImportError: tava: this module was built for Python 3.4 (/usr/bin/python3.4), and this is Python " + \
        here in done.stderr, done.stderr
    assert "circular import" not in done.stderr
