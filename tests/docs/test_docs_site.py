"""The docs site: its generated pages say what the code does (they are read from it), its nav
names pages that exist, and the README stays short and points at files that exist."""
import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def hooks():
    spec = importlib.util.spec_from_file_location("docs_hooks", ROOT / "docs" / "hooks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_key_reference_lists_every_key_of_the_schema_with_its_range(hooks):
    from fluid_ocp.models.curves import CURVES
    from fluid_ocp.models.parameters import NAMES
    from fluid_ocp.problems import spec

    page = hooks.problem_keys()
    sections = dict(re.findall(r"^## (.+?)\n(.*?)(?=^## |\Z)", page, re.S | re.M))
    for table, keys in spec.SCHEMA.items():
        body = sections["Top level" if table == "" else f"[{table}]"]
        for key in keys:
            assert f"| `{key}` |" in body, (table, key)
    assert all(f"| `{n}` |" in sections["[parameters]"] for n in NAMES)
    assert all(f'| `"{kind}"` |' in sections["[curve]"] for kind in CURVES)
    assert f"integer in [2, 5000]" in page and "one of `\"ipopt\"`, `\"fatrop\"`" in page


def test_a_schema_key_without_a_meaning_stops_the_build(hooks, monkeypatch):
    meanings = dict(hooks.MEANINGS)
    del meanings["solver.nlp"]
    monkeypatch.setattr(hooks, "MEANINGS", meanings)
    with pytest.raises(ValueError, match="solver.nlp"):
        hooks.problem_keys()


def test_a_checker_the_page_cannot_describe_stops_the_build(hooks):
    with pytest.raises(ValueError, match="no description"):
        hooks._checker_text(lambda value: None)


def test_the_command_reference_lists_every_command_and_option(hooks):
    import argparse

    from fluid_ocp.cli.main import _parser

    page = hooks.cli_reference()
    sub = next(a for a in _parser()._actions if isinstance(a, argparse._SubParsersAction))
    for name, parser in sub.choices.items():
        section = page.split(f"\n## ocp {name}\n", 1)[1].split("\n## ocp ", 1)[0]
        for action in parser._actions:
            for option in action.option_strings:
                assert f"`{option}`" in section, (name, option)


def test_every_nav_page_exists_or_is_generated(hooks):
    nav = re.findall(r":\s+\"?([\w./-]+\.md)\"?\s*$", (ROOT / "mkdocs.yml").read_text(), re.M)
    generated = set(hooks.generated_pages())
    assert len(nav) > 20 and "guide/results.md" in nav
    missing = [p for p in nav if p not in generated and not (ROOT / "docs" / p).is_file()]
    assert missing == []
    assert not [p for p in generated if (ROOT / "docs" / p).exists()]     # never both


def test_the_api_pages_name_modules_that_exist(hooks):
    for _, modules in hooks.API.values():
        for module in modules:
            assert importlib.util.find_spec(module) is not None, module


def test_the_readme_is_short_and_its_links_exist():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 250
    links = re.findall(r"\]\(([^)#]+)\)", text)
    assert len(links) > 10
    assert [link for link in links if not link.startswith("http") and not (ROOT / link).exists()] == []


def test_the_source_tree_for_mkdocstrings_leaves_the_checkout_as_it_was(hooks, tmp_path):
    import shutil

    root = tmp_path / "checkout"
    root.mkdir()
    shutil.copy(ROOT / "pyproject.toml", root / "pyproject.toml")
    for folder in ("ocp", "models", "problems", "cli", "fluid_ocp"):
        (root / folder).mkdir()
        (root / folder / "__init__.py").write_text("")
    base = hooks.source_tree(root)
    # the top package's files are linked one by one, the subpackages under it
    assert sorted(p.name for p in (base / "fluid_ocp").iterdir()) == ["__init__.py", "cli", "models", "ocp", "problems"]
    assert not (base / "fluid_ocp").is_symlink()
    assert [p.name for p in (root / "fluid_ocp").iterdir()] == ["__init__.py"]     # nothing added
    assert hooks.source_tree(root) == base                                          # idempotent
