"""CI installs as the README says, into a fresh virtual environment, and runs the README's test
command there: CI passed only in the system interpreter while the suite failed in a venv."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def first_block(section: str) -> list[str]:
    """The lines of the first code block under the README heading `section`."""
    body = README.split(f"\n## {section}\n", 1)[1]
    return re.search(r"```\n(.*?)```", body, re.S).group(1).strip().splitlines()


def ci_commands() -> list[str]:
    lines = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    return [line.strip() for line in lines if line.strip() and not line.lstrip().startswith("#")]


def test_ci_runs_the_readme_install_and_test_commands_inside_a_fresh_venv():
    install = [line for line in first_block("Install and run") if "pip install" in line]
    test = first_block("Tests")[0]
    commands = ci_commands()
    venv = next(i for i, c in enumerate(commands) if re.match(r'python -m venv "\$venv"$', c))
    activate = commands.index('. "$venv/bin/activate"')
    assert install == ['python -m pip install -e ".[dev]"'] and test == "python -m pytest -q"
    assert venv < activate < commands.index(install[0]) < commands.index(test)
    assert any(c.startswith('venv="$(mktemp -d') for c in commands[:venv])      # a fresh one


def test_the_readme_installs_into_a_venv_too():
    assert first_block("Install and run")[0] == "python -m venv .venv && . .venv/bin/activate"


def test_ci_builds_the_docs_with_warnings_as_errors_from_the_docs_extra_after_the_tests():
    commands = ci_commands()
    test = commands.index("python -m pytest -q")
    docs = commands.index('python -m pip install -e ".[docs]"')
    build = next(i for i, c in enumerate(commands) if re.search(r"\bmkdocs build --strict\b", c))
    assert test < docs < build
