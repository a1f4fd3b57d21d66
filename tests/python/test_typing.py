"""The package's types: fras/_fras.pyi names every public name of the compiled module fras._fras
and of its _RetractionEnv, py.typed marks the package typed (PEP 561), and mypy (Debian's
python3-mypy) checks the examples against the stub and refuses a wrong call."""

import ast
import os
import subprocess
import sys

import pytest

import fras
import fras._fras

PACKAGE = os.path.dirname(fras.__file__)
SOURCE = os.environ.get("FRAS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def stub():
    with open(os.path.join(PACKAGE, "_fras.pyi"), encoding="utf-8") as f:
        return ast.parse(f.read())


def names(body):
    """Names a stub's module or class body defines: functions, classes, annotated and plain assignments."""
    found = set()
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            found.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            found.add(node.target.id)
        elif isinstance(node, ast.Assign):
            found |= {t.id for t in node.targets if isinstance(t, ast.Name)}
    return found


def public(names_):
    return {n for n in names_ if not n.startswith("__")}


def test_package_is_marked_typed():
    assert os.path.isfile(os.path.join(PACKAGE, "py.typed"))


def test_stub_names_every_name_of_the_module():
    module = stub()
    declared = names(module.body)
    runtime = public(dir(fras._fras)) | {"__version__"}
    missing = runtime - declared
    assert not missing, f"_fras.pyi lacks {sorted(missing)}"
    # The stub's own type aliases (ConfigPath, Action, ...) are not in the module; everything else is.
    aliases = {n.targets[0].id for n in module.body if isinstance(n, ast.Assign)}
    extra = declared - runtime - aliases - {"os"}
    assert not extra, f"_fras.pyi declares what fras._fras does not have: {sorted(extra)}"


def test_stub_names_every_member_of_the_environment():
    env = next(n for n in stub().body if isinstance(n, ast.ClassDef) and n.name == "_RetractionEnv")
    declared = public(names(env.body))
    runtime = public(dir(fras._fras._RetractionEnv))
    assert declared == runtime, f"missing {sorted(runtime - declared)}, extra {sorted(declared - runtime)}"


def mypy(*paths):
    try:
        import mypy  # noqa: F401
    except ImportError:
        pytest.skip("mypy is not installed (Debian's python3-mypy: bash scripts/setup.sh)")
    env = dict(os.environ, MYPYPATH=os.path.dirname(PACKAGE))
    return subprocess.run(
        [sys.executable, "-m", "mypy", "--config-file", os.path.join(SOURCE, "tests", "python", "mypy.ini"),
         "--no-incremental", "--cache-dir", os.devnull, *paths],
        env=env, capture_output=True, text=True, timeout=300)


def test_examples_type_check_against_the_stub():
    examples = os.path.join(SOURCE, "examples", "python")
    files = sorted(os.path.join(examples, f) for f in os.listdir(examples) if f.endswith(".py"))
    assert files
    out = mypy(*files)
    assert out.returncode == 0, out.stdout + out.stderr


def test_mypy_refuses_a_call_the_stub_does_not_allow(tmp_path):
    wrong = tmp_path / "wrong.py"
    wrong.write_text("import fras\n"
                     "fras.run_episode(seed='one')\n"
                     "obs, reward, terminated, truncated, info = fras.RetractionEnv().step(1.5)\n"
                     "fras.RetractionEnv().plan().no_such_field\n")
    out = mypy(str(wrong))
    assert out.returncode == 1, out.stdout + out.stderr
    assert out.stdout.count("error:") == 3, out.stdout
