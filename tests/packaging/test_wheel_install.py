"""The built wheel, installed (not editable) into a fresh environment, works beside a user's own
modules named like ours: one import namespace, fluid_ocp, and nothing generic in site-packages."""
import os
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README_BLOCKS = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(encoding="utf-8"), re.S)
# a user's folder: modules with the generic names a wheel must not shadow (or be shadowed by)
USER_MODULES = {name: f"raise ImportError('the user\\'s own {name}.py was imported')\n"
                for name in ("models", "problems", "cli", "ocp")}

pytestmark = pytest.mark.slow


def _run(args, **kw):
    return subprocess.run(args, capture_output=True, text=True, timeout=600, **kw)


def dependency_folders() -> list[str]:
    """The site-packages folders this interpreter imports its packages from: a venv's own when the
    suite runs in one, the system's otherwise (``--system-site-packages`` would give the base
    interpreter's in both cases, where a venv user's casadi is not)."""
    return [p for p in sys.path if Path(p).name in ("site-packages", "dist-packages") and Path(p).is_dir()]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """A venv seeing this interpreter's dependencies (casadi/numpy/scipy...) with the wheel
    installed, and a user folder."""
    work = tmp_path_factory.mktemp("wheel")
    built = _run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                  "-w", str(work / "dist"), str(ROOT)])
    assert built.returncode == 0, built.stderr[-2000:]
    wheel = next((work / "dist").glob("fluid_ocp-*.whl"))
    venv = work / "venv"
    assert _run([sys.executable, "-m", "venv", str(venv)]).returncode == 0
    python = venv / "bin" / "python"
    site = _run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]).stdout.strip()
    # plain paths: the .pth files in those folders are not run, so an editable install of a
    # checkout there (this one, or the system interpreter's) cannot shadow the wheel
    (Path(site) / "_test_dependencies.pth").write_text("\n".join(dependency_folders()) + "\n")
    got = _run([str(python), "-m", "pip", "install", "--no-deps", "--no-index", str(wheel)])
    assert got.returncode == 0, got.stderr[-2000:]
    user = work / "user"
    user.mkdir()
    for name, text in USER_MODULES.items():
        (user / f"{name}.py").write_text(text)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",)}
    return wheel, python, venv, user, env


def test_wheel_holds_one_namespace(installed):
    wheel = installed[0]
    tops = {n.split("/")[0] for n in zipfile.ZipFile(wheel).namelist() if not n.endswith(".dist-info/") }
    tops = {t for t in tops if not t.endswith(".dist-info")}
    assert tops == {"fluid_ocp"}
    # the top package is a regular one: its __init__.py, beside the layers' folders
    assert {"fluid_ocp/__init__.py", "fluid_ocp/py.typed", "fluid_ocp/ocp/__init__.py",
            "fluid_ocp/problems/results.py"} <= set(zipfile.ZipFile(wheel).namelist())


def test_installed_top_package_saves_and_loads_a_result_beside_user_modules(installed):
    _, python, venv, user, env = installed
    script = ("import fluid_ocp, sys\n"
              "spec = fluid_ocp.load_problem('transfer-circle').with_overrides("
              "{'solver.intervals': 12, 'solver.starts': 1})\n"
              "out = fluid_ocp.solve(spec)\n"
              "out.save('saved')\n"
              "back = fluid_ocp.load('saved')\n"
              "assert back.solution.objective == out.solution.objective\n"
              "assert (back.solution.state('x') == out.solution.x[:, 0]).all()\n"
              "print(fluid_ocp.__file__)\n")
    run = _run([str(python), "-c", script], cwd=user, env=env)
    assert run.returncode == 0, run.stderr[-2000:]
    assert Path(run.stdout.strip()).resolve().is_relative_to(venv.resolve())


def test_the_venv_uses_the_dependencies_of_the_interpreter_running_the_suite(installed):
    import casadi

    _, python, _, user, env = installed
    out = _run([str(python), "-c", "import casadi; print(casadi.__file__)"], cwd=user, env=env)
    assert out.returncode == 0, out.stderr
    assert Path(out.stdout.strip()) == Path(casadi.__file__)


def test_installed_package_is_the_wheel_not_the_checkout(installed):
    _, python, venv, user, env = installed
    out = _run([str(python), "-c", "import fluid_ocp.ocp as o; print(o.__file__)"], cwd=user, env=env)
    assert out.returncode == 0, out.stderr
    assert Path(out.stdout.strip()).resolve().is_relative_to(venv.resolve())


def test_installed_cli_solves_beside_user_modules(installed):
    _, python, venv, user, env = installed
    out = _run([str(venv / "bin" / "ocp"), "solve", "transfer-circle", "--starts", "1",
                "--intervals", "20", "--out", str(user / "res")], cwd=user, env=env)
    assert out.returncode in (0, 1), out.stderr[-2000:]       # 1: solved but judged unverified
    assert (user / "res" / "solution.json").is_file()


@pytest.mark.parametrize("index", range(len(README_BLOCKS)))
def test_readme_python_examples_run_from_the_wheel(installed, index):
    _, python, venv, user, env = installed
    out = _run([str(python), "-c", README_BLOCKS[index]], cwd=user, env=env)
    assert out.returncode == 0, out.stderr[-2000:]
