"""mkdocs hooks: the pages that are read from the code, written at build time.

- ``guide/problem-keys.md``: every key of a problem file, from ``problems.spec.SCHEMA`` (type,
  range, required, default), the curve types from ``models.curves.CURVES`` and the parameter
  names and sets from ``models.parameters``; only the one-line meaning of each key is written
  here (:data:`MEANINGS`), and a key without one, or a meaning of a key the schema no longer
  has, stops the build.
- ``guide/cli-reference.md``: every command and option of ``ocp``, from its argparse parser.
- ``reference/*.md``: one API page per entry of :data:`API`, rendered by mkdocstrings from the
  docstrings of the installed package.
- ``benchmarks.md``: ``benchmarks/README.md`` itself (its links to scripts become file names).
- ``examples.md``: the docstring of every script of ``examples/`` and the notebook's first cell.

The functions are importable without mkdocs (``tests/docs/test_docs_site.py`` checks them).
"""
from __future__ import annotations

import argparse
import dataclasses
import inspect
import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# -- the problem-file keys ------------------------------------------------------------------
#: The one-line meaning of every key of problems.spec.SCHEMA ("table.key"; top level: "key").
MEANINGS = {
    "name": "the problem's name; results go to `results/NAME`",
    "description": "one line, shown by `ocp list`",
    "kind": "what is solved: a time-optimal transfer, a hold of given horizon with least effort, "
            "or the longest hold within the bounds",
    "parameters.set": "a named parameter set as the base (the keys below replace its values)",
    "shell.a": "semi-axis of the elliptic shell along ξ",
    "shell.b": "semi-axis of the elliptic shell along η",
    "shell.radius": "radius of a circular shell (instead of `a` and `b`)",
    "bounds.sdot_max": "|ṡ| ≤ sdot_max, the mass's speed along its curve (refused for a fixed mass)",
    "bounds.Omega_max": "|Ω| ≤ Omega_max, the rotor's angular velocity",
    "start.x": "initial x of the body (transfers)",
    "start.y": "initial y of the body (transfers)",
    "start.alpha": "initial orientation α (radians), or \"free\"",
    "start.s": "initial mass position s on its curve, or \"free\" (refused for a fixed mass)",
    "start.level_set": "the momentum level set (p_x, p_y, K): \"rest\" (a body started at rest at "
                       "the origin) or the three numbers",
    "target.x": "target x of a transfer",
    "target.y": "target y of a transfer",
    "target.tolerance": "distance from the target accepted at the end (0: exact)",
    "hold.point": "the point [x, y] where the body is held",
    "hold.horizon": "holding time of a `hold` problem",
    "hold.horizon_max": "longest horizon searched by a `hold-longest` problem",
    "hold.weight": "w in the effort ∫ ṡ² + w Ω² dt",
    "hold.tolerance": "the holding box |x − x*|, |y − y*| ≤ tolerance on the whole trajectory",
    "hold.check_points": "points inside each interval where the box is also enforced (default: "
                         "every RK sub-step for shooting, where check_points + 1 must divide "
                         "`substeps`, and `degree` for collocation; 0: at the nodes only)",
    "solver.method": "the transcription",
    "solver.intervals": "number of intervals N",
    "solver.degree": "collocation points per interval",
    "solver.scheme": "collocation points: Gauss–Legendre or Radau",
    "solver.substeps": "RK4 steps per interval (multiple shooting)",
    "solver.starts": "starts of the multistart (a transfer screens at least this many)",
    "solver.tf_min": "lower bound of the free final time",
    "solver.tf_max": "upper bound of the free final time",
    "solver.refine": "refine the mesh where the re-simulation defect is above tolerance",
    "solver.refine_switches": "also halve the intervals around every control jump above this "
                              "fraction of the bound range (implies `refine`)",
    "solver.max_iter": "the NLP solver's iteration limit",
    "solver.nlp": "the NLP solver",
    "solver.seed": "seed of the random starts",
    "solver.jobs": "processes of a transfer's search (default: the number of cores)",
    "solver.budget": "seconds of screening starts (default: no clock; at least `starts` always run)",
}

#: The meaning of each physical parameter (models.parameters.NAMES), in the paper's notation.
PARAMETER_MEANINGS = {
    "M": "mass of the shell", "I": "central moment of inertia of the shell",
    "m": "the moving internal mass", "m_r": "mass of the rotor",
    "I_r": "central moment of inertia of the rotor",
    "lambda1": "added mass along ξ", "lambda2": "added mass along η",
    "lambda6": "added moment of inertia", "xi_b": "ξ of the shell's centre of mass",
    "eta_b": "η of the shell's centre of mass", "xi_r": "ξ of the rotor's centre of mass",
    "eta_r": "η of the rotor's centre of mass", "rho": "fluid density",
    "Gamma": "circulation Γ around the body", "mu": "hydrodynamic asymmetry μ (ζ = ρΓμ)",
    "nu": "hydrodynamic asymmetry ν (χ = ρΓν)",
}


def _checker_text(check) -> str:
    """What a problems.spec field checker accepts, read from the checker itself."""
    from fluid_ocp.problems import spec

    named = {
        spec.positive: f"number in [{spec.SMALLEST:g}, {spec.MAGNITUDE:g}]",
        spec.duration: f"number in [{spec.SMALLEST:g}, {spec.TIME_MAX:g}]",
        spec.non_negative: f"number in [0, {spec.MAGNITUDE:g}]",
        spec.number: f"number in [{-spec.MAGNITUDE:g}, {spec.MAGNITUDE:g}]",
        spec.fraction: "number in (0, 1]",
        spec.text: "string",
        spec.safe_name: "string: 1–100 letters, digits, `-`, `_` or `.` (not only dots)",
        spec.boolean: "`true` or `false`",
        spec.number_or_free: f"number in [{-spec.MAGNITUDE:g}, {spec.MAGNITUDE:g}] or `\"free\"`",
        spec.pair: "`[x, y]`, two numbers",
        spec.level_set: "`\"rest\"` or `[px, py, K]`",
    }
    if check in named:
        return named[check]
    closure = dict(zip(check.__code__.co_freevars, (c.cell_contents for c in check.__closure__ or ())))
    if set(closure) == {"lo", "hi"}:
        return f"integer in [{closure['lo']}, {closure['hi']}]"
    if set(closure) == {"options"}:
        return "one of " + ", ".join(f"`\"{o}\"`" for o in closure["options"])
    raise ValueError(f"docs/hooks.py: no description of the checker {check.__qualname__}; add one")


def _default(table: str, key: str):
    """The default a missing key takes (None: none, or not one value)."""
    from fluid_ocp.problems import spec

    if table == "solver":
        if key == "starts":
            return f"{spec.TRANSFER_STARTS} for a transfer, 1 otherwise"
        value = spec.SOLVER_DEFAULTS.get(key)
        return None if value is None else value
    if table == "hold":
        return spec.HOLD_DEFAULTS.get(key)
    return None


def _esc(text: str) -> str:
    """Text for a Markdown table cell: a bare ``|`` would end the cell."""
    return str(text).replace("|", "\\|")


def _cell(value) -> str:
    if isinstance(value, bool):
        return f"`{str(value).lower()}`"
    if isinstance(value, str) and not value[0].isdigit():
        return f"`\"{value}\"`"
    return f"`{value}`" if not isinstance(value, str) else value


def problem_keys() -> str:
    """The problem-file reference page, from the schema."""
    from fluid_ocp.models import curves, parameters
    from fluid_ocp.problems import spec

    keys = {f"{t}.{k}" if t else k for t, table in spec.SCHEMA.items() for k in table}
    keys -= {f"parameters.{n}" for n in parameters.NAMES}
    missing, stale = sorted(keys - set(MEANINGS)), sorted(set(MEANINGS) - keys)
    if missing or stale:
        raise ValueError(f"docs/hooks.py MEANINGS: keys without a meaning {missing}, "
                         f"meanings of keys the schema does not have {stale}")
    if set(PARAMETER_MEANINGS) != set(parameters.NAMES):
        raise ValueError("docs/hooks.py PARAMETER_MEANINGS must name exactly models.parameters.NAMES")
    out = ["# Problem-file keys", "",
           "*This page is generated from `problems/spec.py` (`SCHEMA`, `SOLVER_DEFAULTS`, "
           "`HOLD_DEFAULTS`), `models/curves.py` (`CURVES`) and `models/parameters.py` when the "
           "docs are built: what it says is what the loader checks.*", "",
           "A problem file is a TOML file of the tables below; an unknown key, a wrong type, a value "
           "out of range or a missing required key is one error line naming the file and the key "
           "(see [Problem files](problems.md)).", "",
           "Tables a kind requires: " + "; ".join(
               f"`{kind}`: " + ", ".join(f"`[{t}]`" for t in tables)
               for kind, tables in spec.REQUIRED_TABLES.items()) + ".", ""]
    for table in ("", *spec.TABLES):
        title = "Top level" if table == "" else f"[{table}]"
        out += [f"## {title}", ""]
        if table == "curve":
            out += _curve_section(curves)
            continue
        out += ["| key | accepts | required | default | meaning |", "|---|---|---|---|---|"]
        for key, (check, required) in spec.SCHEMA[table].items():
            dotted = f"{table}.{key}" if table else key
            if table == "parameters" and key in parameters.NAMES:
                continue
            default = _default(table, key)
            out.append(f"| `{key}` | {_checker_text(check)} | {'yes' if required else 'no'} | "
                       f"{'' if default is None else _cell(default)} | {_esc(MEANINGS[dotted])} |")
        if table == "parameters":
            out += _parameter_rows(spec, parameters)
        out.append("")
    out += ["## Limits on the whole file", "",
            f"- `solver.intervals × max(solver.degree, solver.substeps)` ≤ {spec.MAX_POINTS} "
            "(the size of the NLP);",
            f"- a file of at most {spec.MAX_BYTES:,} bytes, tables and arrays nested at most "
            f"{spec.MAX_DEPTH} levels;",
            "- `solver.tf_min` < `solver.tf_max`; a `hold-longest` point outside the disc r < σ, a "
            "`hold` point inside or on it; a start `s` inside the mass limits; a mass curve "
            "inside the shell.", ""]
    return "\n".join(out)


def _parameter_rows(spec, parameters) -> list[str]:
    check = _checker_text(spec.SCHEMA["parameters"][parameters.NAMES[0]][0])
    sets = {name: make() for name, make in parameters.NAMED.items()}
    # models.parameters.Parameters checks these signs when the set is built
    sign = {**{n: ", > 0" for n in parameters._POSITIVE}, **{n: ", ≥ 0" for n in parameters._NON_NEGATIVE}}
    rows = []
    for i, name in enumerate(parameters.NAMES):
        needed = "yes, without a `set`" if i < 8 else "no"
        values = ", ".join(f"{s}: {getattr(p, name):.6g}" for s, p in sets.items())
        default = f"{parameters.Parameters.__dataclass_fields__[name].default:g}" if i >= 8 else ""
        rows.append(f"| `{name}` | {check}{sign.get(name, '')} | {needed} | {default} | {PARAMETER_MEANINGS[name]} "
                    f"({values}) |")
    return rows + ["", "The named sets: " + "; ".join(
        f"`\"{n}\"`: {(inspect.getdoc(f) or '').splitlines()[0].rstrip('.')}"
        for n, f in parameters.NAMED.items()) + ".",
        "The body frame is centred on the centre of mass of body and rotor, so "
        "M ξ_b + m_r ξ_r = 0 and M η_b + m_r η_r = 0 are enforced."]


def _curve_section(curves) -> list[str]:
    out = ["`type` picks the curve the internal mass moves along; the other keys are the "
           "curve's fields. A curve that leaves the shell is refused.", "",
           "| `type` | keys (default) | the curve |", "|---|---|---|"]
    for kind, cls in curves.CURVES.items():
        fields = [f for f in dataclasses.fields(cls) if f.name != "shell"]
        keys = ", ".join(f"`{f.name}`" + ("" if f.default is dataclasses.MISSING else
                                          f" ({_plain(f.default)})") for f in fields)
        doc = " ".join((inspect.getdoc(cls) or "").split("\n\n")[0].split())
        out.append(f"| `\"{kind}\"` | {keys} | {_esc(doc)} |")
    return out + [""]


def _plain(value):
    return list(value) if isinstance(value, tuple) else value


# -- the command line ---------------------------------------------------------------------------
def cli_reference() -> str:
    """Every command of ``ocp`` and its options, from the parser itself."""
    from fluid_ocp.cli.main import _parser

    top = _parser()
    sub = next(a for a in top._actions if isinstance(a, argparse._SubParsersAction))
    helps = {a.dest: a.help for a in sub._choices_actions}
    out = ["# Command reference", "",
           "*Generated from the parser of `cli/main.py` when the docs are built; `ocp COMMAND "
           "--help` prints the same.*", "", top.description or "", "",
           _options_table(top), ""]
    for name, parser in sub.choices.items():
        out += [f"## ocp {name}", "", f"*{helps.get(name, '')}*", ""]
        if parser.description:
            out += [" ".join(parser.description.split()), ""]
        out += ["```text", _usage(parser), "```", "", _options_table(parser), ""]
    return "\n".join(out)


def _usage(parser: argparse.ArgumentParser) -> str:
    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "96"           # argparse wraps the usage to the terminal's width
    try:
        return parser.format_usage().strip()
    finally:
        if old is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = old


def _options_table(parser: argparse.ArgumentParser) -> str:
    rows = ["| argument | meaning | default |", "|---|---|---|"]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            continue
        name = ", ".join(f"`{o}`" for o in action.option_strings) or f"`{_esc(action.metavar or action.dest)}`"
        if action.option_strings and action.nargs != 0:
            name += f" *{action.metavar or action.dest.upper()}*"
        help_text = _esc(action.help or "")
        if action.choices and not isinstance(action.choices, dict):
            help_text += " (" + ", ".join(map(str, action.choices)) + ")"
        default = action.default
        shown = "" if default in (None, False, argparse.SUPPRESS) or action.nargs == 0 else f"`{default}`"
        rows.append(f"| {name} | {help_text} | {shown} |")
    return "\n".join(rows)


# -- the API reference --------------------------------------------------------------------------
#: page -> (title, modules documented on it)
API = {
    "ocp": ("The engine", ["fluid_ocp.ocp.problem", "fluid_ocp.ocp.driver", "fluid_ocp.ocp.mesh",
                           "fluid_ocp.ocp.verify"]),
    "ocp.options": ("Options", ["fluid_ocp.ocp.options", "fluid_ocp.ocp.transcriptions.registry",
                                "fluid_ocp.ocp.solvers.registry", "fluid_ocp.ocp.search.retry"]),
    "ocp.solution": ("Solutions", ["fluid_ocp.ocp.solution"]),
    "ocp.guess": ("Initial guesses", ["fluid_ocp.ocp.guess"]),
    "ocp.transcriptions": ("Transcriptions", ["fluid_ocp.ocp.transcriptions.base",
                                              "fluid_ocp.ocp.transcriptions.shooting",
                                              "fluid_ocp.ocp.transcriptions.collocation"]),
    "ocp.solvers": ("NLP solvers", ["fluid_ocp.ocp.solvers.base", "fluid_ocp.ocp.solvers.ipopt",
                                    "fluid_ocp.ocp.solvers.fatrop"]),
    "ocp.search": ("The search", ["fluid_ocp.ocp.search.strategy", "fluid_ocp.ocp.search.stopping",
                                  "fluid_ocp.ocp.search.multistart", "fluid_ocp.ocp.search.refine",
                                  "fluid_ocp.ocp.search.continuation"]),
    "problems": ("Problems", ["fluid_ocp.problems", "fluid_ocp.problems.spec"]),
    "problems.solve": ("Solving a problem", ["fluid_ocp.problems.solve", "fluid_ocp.problems.tables"]),
    "problems.sweep": ("Sweeps", ["fluid_ocp.problems.sweep"]),
    "problems.compare": ("Optimal against analytic", ["fluid_ocp.problems.compare"]),
    "models": ("The model", ["fluid_ocp.models.parameters", "fluid_ocp.models.curves",
                             "fluid_ocp.models.reduced", "fluid_ocp.models.full",
                             "fluid_ocp.models.rest", "fluid_ocp.models.lie"]),
    "models.analytic": ("The paper's analytic controls", ["fluid_ocp.models.analytic.scheme",
                                                          "fluid_ocp.models.analytic.members"]),
    "cli.plots": ("Plots", ["fluid_ocp.cli.plots"]),
}


def api_page(page: str) -> str:
    title, modules = API[page]
    out = [f"# {title}", "", "*Generated from the docstrings by mkdocstrings.*", ""]
    for module in modules:
        out += [f"::: {module}", ""]
    return "\n".join(out)


def api_index() -> str:
    out = ["# API reference", "",
           "Everything installs under one import namespace, `fluid_ocp`: `fluid_ocp.ocp` (the "
           "engine, folder `ocp/`), `fluid_ocp.models` (`models/`), `fluid_ocp.problems` "
           "(`problems/`) and `fluid_ocp.cli` (`cli/`). These pages are generated from the "
           "docstrings (numpy style).", "", "| page | modules |", "|---|---|"]
    for page, (title, modules) in API.items():
        out.append(f"| [{title}]({page}.md) | " + ", ".join(f"`{m}`" for m in modules) + " |")
    return "\n".join(out) + "\n"


# -- the benchmarks page ------------------------------------------------------------------------
_LINK = re.compile(r"\[([^\]]+)\]\((?!https?://)([^)]+)\)")


def benchmarks_page() -> str:
    """benchmarks/README.md, with links into the repository turned into their file names (the
    site has no copy of the scripts)."""
    text = (ROOT / "benchmarks" / "README.md").read_text(encoding="utf-8")

    def plain(match):
        label, target = match.group(1), match.group(2)
        return label if label.startswith("`") else f"{label} (`{target}`)"
    return ("*This page is `benchmarks/README.md` of the repository; the scripts it names are in "
            "`benchmarks/`.*\n\n" + _LINK.sub(plain, text))


# -- the examples ---------------------------------------------------------------------------------
def examples_page(root: Path = ROOT) -> str:
    """One section per file of examples/: a script's docstring, a notebook's first cell."""
    import ast
    import json

    out = ["# Examples", "",
           "*Generated from the files of `examples/` (each script's docstring, the notebook's first "
           "cell). `tests/examples/test_examples.py` runs every one of them in CI and checks what it "
           "prints.*", ""]
    for path in sorted((root / "examples").iterdir()):
        if path.suffix == ".py":
            doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
        elif path.suffix == ".ipynb":
            cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
            doc = "".join(next(c["source"] for c in cells if c["cell_type"] == "markdown"))
            doc = "\n".join(doc.splitlines()[1:]).strip()        # its title is the heading here
        else:
            continue
        title, _, body = doc.partition("\n\n") if path.suffix == ".py" else (path.stem, "", doc)
        out += [f"## `examples/{path.name}`", "", title.strip(), "", body.strip(), ""]
    return "\n".join(out)


def generated_pages() -> dict[str, str]:
    """Every generated page: path under docs/ -> Markdown."""
    pages = {"guide/problem-keys.md": problem_keys(), "guide/cli-reference.md": cli_reference(),
             "benchmarks.md": benchmarks_page(), "reference/index.md": api_index(),
             "examples.md": examples_page()}
    pages.update({f"reference/{page}.md": api_page(page) for page in API})
    return pages


def source_tree(root: Path = ROOT) -> Path:
    """``build/docs-src/fluid_ocp/``: one symbolic link per package of pyproject.toml's
    package-dir (fluid_ocp.ocp -> ocp/, ...), so that mkdocstrings reads the sources under the
    import names (the folders are not a fluid_ocp/ tree, and griffe does not follow setuptools'
    editable finder for a mapped namespace)."""
    import tomllib

    with open(root / "pyproject.toml", "rb") as fh:
        mapping = tomllib.load(fh)["tool"]["setuptools"]["package-dir"]
    base = root / "build" / "docs-src"
    for name, folder in mapping.items():
        if "." not in name:
            # the top package (fluid_ocp = fluid_ocp/) is a real folder here, its files linked
            # one by one: a link to the folder would put the subpackages' links inside the
            # checkout's own fluid_ocp/
            top = base / name
            if top.is_symlink():
                top.unlink()
            top.mkdir(parents=True, exist_ok=True)
            for source in (root / folder).iterdir():
                if source.is_file() and not (top / source.name).is_symlink():
                    (top / source.name).symlink_to(source.resolve())
    for name, folder in mapping.items():
        if "." not in name:
            continue
        link = base.joinpath(*name.split("."))
        link.parent.mkdir(parents=True, exist_ok=True)
        if link.is_symlink() and link.resolve() == (root / folder).resolve():
            continue
        if link.is_symlink() or link.exists():
            link.unlink()
        link.symlink_to((root / folder).resolve(), target_is_directory=True)
    return base


def on_startup(command, dirty):
    """mkdocs hook: lay out the source tree mkdocstrings reads (mkdocs.yml's ``paths``) before
    any plugin reads its configuration (mkdocstrings drops a ``paths`` entry that does not
    exist yet)."""
    source_tree()


def on_files(files, config):
    """mkdocs hook: add the generated pages (in memory; nothing is written into docs/)."""
    from mkdocs.structure.files import File

    for path, content in generated_pages().items():
        if files.get_file_from_path(path) is not None:
            raise ValueError(f"docs/{path} is generated by docs/hooks.py; remove the file")
        files.append(File.generated(config, path, content=content))
    return files
