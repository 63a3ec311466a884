"""Licence, version and typing markers of the distribution."""
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_ocp_version_prints_the_installed_metadata_version():
    run = subprocess.run([sys.executable, "-m", "fluid_ocp.cli.main", "--version"], capture_output=True, text=True)
    assert run.returncode == 0
    assert run.stdout.strip() == f"ocp (fluid-ocp) {metadata.version('fluid-ocp')}"


@pytest.mark.parametrize("package", ["ocp", "models", "problems", "cli"])
def test_dunder_version_is_the_metadata_version(package):
    import importlib

    module = importlib.import_module(f"fluid_ocp.{package}")
    assert module.__version__ == metadata.version("fluid-ocp")


@pytest.mark.parametrize("package", ["ocp", "models", "problems", "cli"])
def test_py_typed_marker_is_shipped(package):
    import tomllib

    data = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    assert (ROOT / package / "py.typed").is_file()
    assert "py.typed" in data["tool"]["setuptools"]["package-data"][f"fluid_ocp.{package}"]


def test_licence_is_mit_and_declared():
    import tomllib

    data = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert data["license"] == "MIT"
    assert (ROOT / "LICENSE").read_text(encoding="utf-8").startswith("MIT License")


def test_citation_and_changelog_carry_the_version_and_the_paper():
    """CITATION.cff names this version and the paper; CHANGELOG.md has an entry for it."""
    version = metadata.version("fluid-ocp")
    citation = (ROOT / "CITATION.cff").read_text(encoding="utf-8").splitlines()
    assert f"version: {version}" in citation and "cff-version: 1.2.0" in citation
    assert any("arXiv:1605.03823" in line for line in citation)
    assert any("Journal of Dynamical and Control Systems" in line for line in citation)
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8").splitlines()
    assert "## [Unreleased]" in changelog and any(line.startswith(f"## [{version}] - ") for line in changelog)


def test_the_metadata_claims_only_the_platform_it_is_tested_on():
    """Not "OS Independent": the engine imports and compiles without fcntl and its pool works
    with spawn (tests/ocp), but the result folders rely on POSIX (os.kill(pid, 0) as a probe
    would end a process on Windows) and the suite runs on Linux only."""
    import tomllib

    classifiers = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]["classifiers"]
    assert [c for c in classifiers if c.startswith("Operating System")] == ["Operating System :: POSIX :: Linux"]
