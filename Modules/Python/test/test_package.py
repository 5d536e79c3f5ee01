"""The package as shipped: importable, documented, with type hints that match the functions."""
import ast
import inspect
import os
import subprocess
import sys

import smsm

PACKAGE_DIR = os.path.dirname(smsm.__file__)


def test_import_from_the_build_tree_in_a_fresh_interpreter():
    result = subprocess.run([sys.executable, "-c", "import smsm; print(smsm.__version__, smsm._core.__file__)"],
                            capture_output=True, text=True, env=dict(os.environ), cwd="/")
    assert result.returncode == 0, result.stderr
    assert result.stdout.split()[0] == smsm.__version__


def test_every_public_function_class_and_method_has_a_docstring():
    assert inspect.getdoc(smsm) and len(inspect.getdoc(smsm)) > 500
    for name in smsm.__all__:
        item = getattr(smsm, name)
        assert inspect.getdoc(item), name
        if inspect.isclass(item):
            for member_name, member in vars(item).items():
                if not member_name.startswith("_") and callable(getattr(member, "__get__", member)):
                    assert inspect.getdoc(getattr(item, member_name)), f"{name}.{member_name}"
    for function in (smsm.generate, smsm.segment, smsm.phantom, smsm.evaluate, smsm.read_image):
        documented = inspect.getdoc(function)
        for parameter in inspect.signature(function).parameters:
            if parameter not in ("params",):
                assert parameter in documented, f"{function.__name__}: {parameter} is not documented"


def stub_functions():
    tree = ast.parse(open(os.path.join(PACKAGE_DIR, "__init__.pyi")).read())
    return {node.name: node for node in tree.body if isinstance(node, ast.FunctionDef)}, \
        {node.name for node in tree.body if isinstance(node, ast.ClassDef)}


def test_type_hints_are_shipped_and_match_the_functions():
    assert os.path.exists(os.path.join(PACKAGE_DIR, "py.typed"))
    assert os.path.exists(os.path.join(PACKAGE_DIR, "_core.pyi"))
    functions, classes = stub_functions()
    for name in smsm.__all__:
        assert name in functions or name in classes, f"{name} is not in __init__.pyi"
    for name, stub in functions.items():
        actual = inspect.signature(getattr(smsm, name))
        stub_names = [a.arg for a in stub.args.args + stub.args.kwonlyargs]
        explicit = [p for p, v in actual.parameters.items() if v.kind != inspect.Parameter.VAR_KEYWORD]
        assert stub_names[:len(explicit)] == explicit, name
    # The keyword parameters of the stubs are exactly the documented **params of generate and segment.
    for name, table in (("generate", smsm._GENERATE_PARAMETERS), ("segment", smsm._SEGMENT_PARAMETERS)):
        stub_names = {a.arg for a in functions[name].args.args + functions[name].args.kwonlyargs}
        assert set(table) <= stub_names, (name, set(table) - stub_names)
