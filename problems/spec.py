"""Problem files: the TOML schema, its validation, and ``--set key=value`` overrides.

A problem file is checked completely before anything is solved; every error is one
:class:`ProblemError` whose message names the file, the key and the reason. The schema is
the table ``SCHEMA`` below (the docs site's "Problem-file keys" page, guide/problem-keys.md, is generated
from it).
Angles are in radians.
"""
from __future__ import annotations

import copy
import math
import os
import re
import stat
import tomllib
from dataclasses import dataclass
from pathlib import Path

from fluid_ocp.models.curves import CurveError, Shell, from_dict as curve_from_dict
from fluid_ocp.models.parameters import NAMED, NAMES, ParameterError, Parameters, named
from fluid_ocp.models.suggest import closest, did_you_mean
# solver.method, solver.scheme, solver.nlp: the engine's registries (the methods and solvers
# read at every check, so that a registered one is a valid choice at once)
from fluid_ocp.ocp.solvers.registry import SOLVERS
from fluid_ocp.ocp.transcriptions.collocation import SCHEMES
from fluid_ocp.ocp.transcriptions.registry import TRANSCRIPTIONS

KINDS = ("transfer", "hold", "hold-longest")
#: ``--method`` of the command line: a transcription, or "both" (every start by each of them)
METHOD_CHOICES = (*TRANSCRIPTIONS, "both")


class ProblemError(ValueError):
    """A problem file or override that cannot be used; str() is one line: file: key: reason."""

    def __init__(self, source: str, key: str, reason: str):
        self.source, self.key, self.reason = source, key, reason
        super().__init__(f"{source}: {key}: {reason}")


# -- bounds on every input (each run ends and nothing overflows) ----------------------------
MAGNITUDE = 1e6          # |number| above this is refused
SMALLEST = 1e-6          # a positive size or bound below this is refused
TIME_MAX = 1e3           # solver.tf_max, hold.horizon, hold.horizon_max (time units)
MAX_POINTS = 20000       # solver.intervals x max(degree, substeps): the size of the NLP
MAX_DEPTH = 4            # nesting of tables and arrays in a problem file
MAX_BYTES = 1_000_000    # size of a problem file


def short(v, width: int = 40) -> str:
    """A repr for messages: cut to ``width`` characters, safe on deeply nested values."""
    try:
        text = repr(v)
    except RecursionError:
        text = f"<deeply nested {type(v).__name__}>"
    return text if len(text) <= width else text[:width - 3] + "..."


# -- field checkers -------------------------------------------------------------------------
def _number(v, lo=-MAGNITUDE, hi=MAGNITUDE, *, lo_open=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return f"expected a number, got {type(v).__name__} {short(v)}"
    if isinstance(v, int) and abs(v) > 2 * MAGNITUDE:
        return f"must be in [{lo:g}, {hi:g}], got an integer of {len(str(abs(v)))} digits"
    if not math.isfinite(v):
        return f"must be finite, got {v}"
    if (v <= lo if lo_open else v < lo) or v > hi:
        left = "(" if lo_open else "["
        return f"must be in {left}{lo:g}, {hi:g}], got {v:g}"
    return None


def positive(v):
    return _number(v, SMALLEST)


def duration(v):
    return _number(v, SMALLEST, TIME_MAX)


def non_negative(v):
    return _number(v, 0.0)


def number(v):
    return _number(v)


def fraction(v):
    return _number(v, 0.0, 1.0, lo_open=True)


def integer(lo, hi):
    def check(v):
        if isinstance(v, bool) or not isinstance(v, int):
            return f"expected an integer, got {type(v).__name__} {short(v)}"
        if not lo <= v <= hi:
            return f"must be in [{lo}, {hi}], got {short(v)}"
        return None
    return check


def choice(options):
    def check(v):
        # the options are names, and a registry (a dict) cannot even be asked about a list
        if not isinstance(v, str) or v not in options:
            return f"expected one of {', '.join(options)}, got {short(v)}{did_you_mean(v, options)}"
        return None
    return check


def text(v):
    return None if isinstance(v, str) else f"expected a string, got {type(v).__name__}"


def safe_name(v):
    """A short name that is safe as a folder name: results/NAME never leaves results/."""
    if not isinstance(v, str):
        return f"expected a string, got {type(v).__name__}"
    if not re.fullmatch(r"[A-Za-z0-9._-]{1,100}", v) or set(v) == {"."}:
        return (f"expected 1-100 letters, digits, '-', '_' or '.' (not only dots), got {v[:40]!r}")
    return None


def boolean(v):
    return None if isinstance(v, bool) else f"expected true or false, got {short(v)}"


def number_or_free(v):
    return None if v == "free" else _number(v)


def pair(v):
    if not isinstance(v, list) or len(v) != 2:
        return f"expected [x, y], got {short(v)}"
    return next((e for e in map(number, v) if e), None)


def level_set(v):
    if v == "rest":
        return None
    if not isinstance(v, list) or len(v) != 3:
        return f'expected "rest" or [px, py, K], got {short(v)}'
    return next((e for e in map(number, v) if e), None)


# table -> key -> (checker, required). The curve table is checked by models.curves.
SCHEMA = {
    "": {"name": (safe_name, True), "description": (text, True), "kind": (choice(KINDS), True)},
    "parameters": {"set": (text, False), **{k: (number, False) for k in NAMES}},
    "shell": {"a": (positive, False), "b": (positive, False), "radius": (positive, False)},
    # sdot_max: required for a moving mass, refused for a fixed one (checked in validate)
    "bounds": {"sdot_max": (positive, False), "Omega_max": (positive, True)},
    "start": {"x": (number, False), "y": (number, False), "alpha": (number_or_free, False),
              "s": (number_or_free, False), "level_set": (level_set, False)},
    "target": {"x": (number, True), "y": (number, True), "tolerance": (non_negative, False)},
    "hold": {"point": (pair, True), "horizon": (duration, False), "horizon_max": (duration, False),
             "weight": (non_negative, False), "tolerance": (positive, False),
             "check_points": (integer(0, 100), False)},
    "solver": {"method": (choice(TRANSCRIPTIONS), False), "intervals": (integer(2, 5000), False),
               "degree": (integer(1, 9), False), "scheme": (choice(SCHEMES), False),
               "substeps": (integer(1, 100), False), "starts": (integer(1, 1000), False),
               "tf_min": (non_negative, False), "tf_max": (duration, False),
               "refine": (boolean, False), "refine_switches": (fraction, False),
               "max_iter": (integer(1, 100000), False), "nlp": (choice(SOLVERS), False),
               "seed": (integer(0, 2**31 - 1), False),
               "jobs": (integer(1, 256), False), "budget": (positive, False)},
}
TABLES = ("parameters", "shell", "curve", "bounds", "start", "target", "hold", "solver")
# key -> "table.key" for the keys of exactly one table: a key given at the top level (Gamma =
# 0.5, or --set Gamma=0.5) is pointed to its table
_PLACES = {}
for _table in (t for t in TABLES if t in SCHEMA):
    for _key in SCHEMA[_table]:
        _PLACES[_key] = None if _key in _PLACES else f"{_table}.{_key}"
_PLACES = {k: v for k, v in _PLACES.items() if v}
REQUIRED_TABLES = {"transfer": ("parameters", "curve", "bounds", "target"),
                   "hold": ("parameters", "curve", "bounds", "hold"),
                   "hold-longest": ("parameters", "curve", "bounds", "hold")}

# PROJECT'S CHOICE: the holding problems' defaults (effort weight w of int s'^2 + w Omega^2, and
# the holding box |x - x*|, |y - y*| <= tolerance); every user reads them through ProblemSpec.hold
HOLD_DEFAULTS = {"weight": 0.1, "tolerance": 1e-4}
TRANSFER_STARTS = 4
SOLVER_DEFAULTS = {"method": "multiple-shooting", "intervals": 40, "degree": 3,
                   "scheme": "legendre", "substeps": 4, "starts": 1, "tf_min": 0.0,
                   "tf_max": 100.0, "refine": False, "refine_switches": None, "max_iter": 3000,
                   "seed": 0, "nlp": "ipopt",
                   "jobs": None, "budget": None}   # jobs None: the number of cores; budget None: no clock


def _brief(value) -> str:
    """A value of a problem file, short: numbers as %g, lists in brackets."""
    if isinstance(value, bool) or not isinstance(value, (int, float, list)):
        return str(value)
    if isinstance(value, list):
        return "[" + ", ".join(_brief(v) for v in value) + "]"
    return f"{value:g}"


@dataclass(frozen=True, repr=False)
class ProblemSpec:
    """A validated problem: the raw tables plus the objects built from them.

    ``repr(spec)`` is a few lines (name, kind, body, Γ, target or hold, bounds, solver).
    """

    source: str
    data: dict
    params: Parameters
    curve: object
    shell: Shell | None

    @property
    def name(self) -> str:
        return self.data["name"]

    @property
    def kind(self) -> str:
        return self.data["kind"]

    @property
    def description(self) -> str:
        return self.data["description"]

    @property
    def bounds(self) -> dict:
        return self.data["bounds"]

    @property
    def solver(self) -> dict:
        """Solver settings with defaults; time-optimal transfers default to several starts
        (their local optima are many: see docs/model-notes.md), holding problems to one."""
        defaults = {**SOLVER_DEFAULTS, "starts": TRANSFER_STARTS if self.kind == "transfer" else 1}
        return {**defaults, **self.data.get("solver", {})}

    @property
    def start(self) -> dict:
        return self.data.get("start", {})

    @property
    def target(self) -> dict:
        return self.data.get("target", {})

    @property
    def hold(self) -> dict:
        """The [hold] table with :data:`HOLD_DEFAULTS` filled in (empty for a transfer)."""
        if "hold" not in self.data:
            return {}
        return {**HOLD_DEFAULTS, **self.data["hold"]}

    def __repr__(self) -> str:
        """A few lines: name, kind and source; the body (parameter set, curve, shell); Γ; the
        target or the hold; the bounds; the solver's key settings. ``spec.data`` has it all."""
        def table(name, skip=()):
            return ", ".join(f"{k} = {_brief(v)}" for k, v in self.data.get(name, {}).items()
                             if k not in skip)

        prm = self.data["parameters"]
        body = f"parameter set {prm['set']}" if "set" in prm else "parameters given"
        changed = table("parameters", skip=("set", "Gamma"))
        body += f" ({changed})" if changed else ""
        curve = self.data["curve"]
        lines = [f"ProblemSpec {self.name!r} ({self.kind}) from {self.source}",
                 f"  body: {body}; shell {table('shell') or 'default'}",
                 f"  curve: {curve.get('type', '?')}" + (f", {table('curve', skip=('type',))}"
                                                         if len(curve) > 1 else ""),
                 f"  Γ: {self.params.Gamma:g}"]
        if self.kind == "transfer":
            tol = self.target.get("tolerance")
            lines.append(f"  target: ({self.target['x']:g}, {self.target['y']:g})"
                         + (f" ± {tol:g}" if tol else ""))
        else:
            h = self.hold
            span = (f"horizon {h['horizon']:g}" if self.kind == "hold"
                    else f"horizon up to {h['horizon_max']:g}")
            lines.append(f"  hold: point ({h['point'][0]:g}, {h['point'][1]:g}), {span}, "
                         f"box ± {h['tolerance']:g}, weight {h['weight']:g}")
        lines.append("  bounds: " + table("bounds"))
        sv = self.solver
        method = sv["method"] + (f" (degree {sv['degree']})" if sv["method"] == "collocation" else "")
        lines.append(f"  solver: {method}, N = {sv['intervals']}, {sv['starts']} "
                     f"start{'s' if sv['starts'] != 1 else ''}, tf in [{sv['tf_min']:g}, "
                     f"{sv['tf_max']:g}], {sv['nlp']}")
        return "\n".join(lines)

    def level_set(self, params: Parameters | None = None) -> tuple[float, float, float]:
        params = self.params if params is None else params
        ls = self.start.get("level_set", "rest")
        return params.rest_level_set if ls == "rest" else tuple(map(float, ls))

    def with_overrides(self, overrides: dict, source: str | None = None) -> "ProblemSpec":
        """A new validated spec with dotted keys replaced, e.g. {"parameters.Gamma": 0.5}.

        ``source``: where the overrides come from (``"--set"``). The spec itself is valid, so
        any error is the overrides' and is then reported under ``source``, not the problem
        file (the key in the message says which key broke, e.g. hold.point after a parameter).
        """
        blame = self.source if source is None else source
        data = copy.deepcopy(self.data)
        for dotted, value in overrides.items():
            table, _, key = dotted.rpartition(".")
            if table and table not in TABLES:
                raise ProblemError(blame, dotted, f"unknown table {table!r}{did_you_mean(table, TABLES)} "
                                   f"(tables: {', '.join(TABLES)})")
            target = data.setdefault(table, {}) if table else data
            target[key] = value
        try:
            return validate(data, self.source)
        except ProblemError as exc:
            if source is None:
                raise
            raise ProblemError(source, exc.key, exc.reason) from None


def parse_value(text_value: str):
    """A ``--set`` value in TOML syntax (3, 0.5, true, [1, 2], "free"); bare words are strings."""
    try:
        return tomllib.loads(f"v = {text_value}")["v"]
    except (tomllib.TOMLDecodeError, RecursionError):
        return text_value


def load(path: str | Path) -> ProblemSpec:
    """Read and validate a problem file (a regular file of UTF-8 text; a leading byte-order mark,
    as some editors write, is allowed)."""
    path = Path(path)
    source = str(path)
    try:
        # opened without blocking: a FIFO would wait for a writer forever before the check below
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise ProblemError(source, "file", "not found") from None
    except OSError as exc:
        raise ProblemError(source, "file", exc.strerror or str(exc)) from None
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise ProblemError(source, "file", "not a regular file (a FIFO, a device or a folder "
                           "is not a problem file)")
    with os.fdopen(fd, "rb") as fh:
        try:
            raw = fh.read(MAX_BYTES + 1)       # bounded: a huge file is refused
        except OSError as exc:
            raise ProblemError(source, "file", exc.strerror or str(exc)) from None
    if len(raw) > MAX_BYTES:
        raise ProblemError(source, "file", f"larger than {MAX_BYTES} bytes; not a problem file")
    try:
        data = tomllib.loads(raw.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise ProblemError(source, "file", "not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise ProblemError(source, "syntax", str(exc)) from None
    except RecursionError:
        raise ProblemError(source, "syntax", "tables or arrays nested too deeply") from None
    return validate(data, source)


def validate(data: dict, source: str) -> ProblemSpec:
    """Check every key of a parsed problem file; build parameters, shell and curve."""
    if not isinstance(data, dict):
        raise ProblemError(source, "file", "expected a TOML table")
    _check_depth(data, source)
    data = _plain(data)           # NumPy values from the Python API, as the TOML types
    _check_depth(data, source)    # an array may have brought its own nesting
    for key in data:
        if key in TABLES:
            if not isinstance(data[key], dict):
                raise ProblemError(source, key, f"expected a table [{key}], got {type(data[key]).__name__}")
        elif key not in SCHEMA[""]:
            allowed = [*SCHEMA[""], *TABLES]
            place = _PLACES.get(closest(key, _PLACES) or "")
            hint = did_you_mean(key, allowed) or (f"; did you mean {place!r}?" if place else "")
            raise ProblemError(source, key, f"unknown key{hint} (allowed: {', '.join(allowed)})")
    _check_table(data, "", source)
    kind = data["kind"]
    for table in REQUIRED_TABLES[kind]:
        if table not in data:
            raise ProblemError(source, table, f"missing table [{table}] for a {kind} problem")
    for table in TABLES:
        if table in data and table != "curve":
            _check_table(data[table], table, source)
    if kind == "transfer" and "hold" in data:
        raise ProblemError(source, "hold", "a transfer problem has a [target], not a [hold] table")
    if kind != "transfer" and "target" in data:
        raise ProblemError(source, "target", f"a {kind} problem has a [hold] table, not a [target]")
    if kind == "hold" and "horizon" not in data["hold"]:
        raise ProblemError(source, "hold.horizon", "missing (the holding horizon)")
    if kind == "hold-longest" and "horizon_max" not in data["hold"]:
        raise ProblemError(source, "hold.horizon_max", "missing (the longest horizon searched)")
    solver = {**SOLVER_DEFAULTS, **data.get("solver", {})}
    checks = data.get("hold", {}).get("check_points")
    if checks is not None and solver["method"] == "multiple-shooting" and solver["substeps"] % (checks + 1):
        raise ProblemError(source, "hold.check_points", f"check_points + 1 must divide solver.substeps "
                           f"({solver['substeps']}) for multiple shooting (the checks are RK sub-step states)")
    if solver["tf_min"] >= solver["tf_max"]:
        raise ProblemError(source, "solver.tf_min",
                           f"must be below solver.tf_max ({solver['tf_min']:g} >= {solver['tf_max']:g})")
    _check_sizes(solver, source)
    params = _parameters(data["parameters"], source)
    shell = _shell(data.get("shell"), source)
    _check_curve_numbers(data["curve"], source)
    try:
        curve = curve_from_dict(data["curve"], shell)
    except CurveError as exc:
        raise ProblemError(source, "curve", str(exc)) from None
    except (TypeError, ValueError) as exc:        # e.g. offset = 0 where [x, y] is meant
        raise ProblemError(source, "curve", f"malformed ({exc})") from None
    _check_fixed_mass(data, curve, source)
    for key in ("alpha", "s"):
        value = data.get("start", {}).get(key)
        if key == "s" and isinstance(value, (int, float)) and not curve.s_min <= value <= curve.s_max:
            raise ProblemError(source, "start.s", f"{value:g} is outside the mass limits "
                               f"[{curve.s_min:g}, {curve.s_max:g}]")
    if kind != "transfer" and params.Gamma != 0:
        _check_hold_point(data, params, source)
    return ProblemSpec(source, data, params, curve, shell)


def _plain(value):
    """``value`` with NumPy scalars and arrays (and tuples) turned into the Python numbers and
    lists a TOML file gives (np.int64(3) is an integer, np.array([0.1, 0]) a list); called after
    :func:`_check_depth`, so the recursion is bounded."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    tolist = getattr(value, "tolist", None)       # numpy.ndarray and numpy scalars
    if tolist is not None and type(value).__module__ == "numpy":
        return _plain(tolist())
    return value


def _check_depth(data: dict, source: str):
    """Refuse nesting deeper than MAX_DEPTH (iteratively: no recursion on hostile input)."""
    stack = [(data, "", 0)]
    while stack:
        value, key, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise ProblemError(source, key or "file", f"nested deeper than {MAX_DEPTH} levels")
        if isinstance(value, dict):
            stack += [(v, f"{key}.{k}" if key else str(k), depth + 1) for k, v in value.items()]
        elif isinstance(value, list):
            stack += [(v, key, depth + 1) for v in value]


def _check_sizes(solver: dict, source: str):
    """The NLP's size: intervals times the points per interval (degree or substeps)."""
    n = solver["intervals"] * max(solver["degree"], solver["substeps"])
    if n > MAX_POINTS:
        raise ProblemError(source, "solver.intervals", f"intervals x max(degree, substeps) = {n} "
                           f"is above {MAX_POINTS}")


def _check_curve_numbers(table: dict, source: str):
    """Every number of the curve table finite and within MAGNITUDE (its meaning: models.curves)."""
    for key, value in table.items():
        for v in value if isinstance(value, list) else [value]:
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                error = _number(v)
                if error:
                    raise ProblemError(source, f"curve.{key}", error)


def _check_fixed_mass(data: dict, curve, source: str):
    """A moving mass needs bounds.sdot_max; a fixed one (curve type "fixed") has no s, no s'."""
    if curve.moving:
        if "sdot_max" not in data["bounds"]:
            raise ProblemError(source, "bounds.sdot_max", "missing")
        return
    if "sdot_max" in data["bounds"]:
        raise ProblemError(source, "bounds.sdot_max", "the mass is fixed (curve type \"fixed\"): "
                           "no mass speed to bound; remove the key")
    if "s" in data.get("start", {}):
        raise ProblemError(source, "start.s", "the mass is fixed (curve type \"fixed\"): no s")


def _check_table(table: dict, name: str, source: str):
    schema = SCHEMA[name]
    prefix = f"{name}." if name else ""
    for key, value in table.items():
        if name == "" and key in TABLES:
            continue
        if key not in schema:
            raise ProblemError(source, f"{prefix}{key}",
                               f"unknown key{did_you_mean(key, schema)} (allowed: {', '.join(schema)})")
        error = schema[key][0](value)
        if error:
            raise ProblemError(source, f"{prefix}{key}", error)
    for key, (_, required) in schema.items():
        if required and key not in table:
            raise ProblemError(source, f"{prefix}{key}", "missing")


def _parameters(table: dict, source: str) -> Parameters:
    values = {k: v for k, v in table.items() if k != "set"}
    if "set" in table and table["set"] not in NAMED:
        raise ProblemError(source, "parameters.set", f"unknown set {short(table['set'])}"
                           f"{did_you_mean(table['set'], NAMED)} (known: {', '.join(NAMED)})")
    try:
        if "set" in table:
            return named(table["set"]).replace(**values, name=table["set"])
        return Parameters.from_dict(values)
    except ParameterError as exc:
        head, _, reason = str(exc).partition(": ")       # "parameter KEY: reason"
        raise ProblemError(source, f"parameters.{head.removeprefix('parameter ')}", reason) from None


def _shell(table, source: str) -> Shell | None:
    if not table:
        return None
    if "radius" in table:
        if {"a", "b"} & set(table):
            raise ProblemError(source, "shell.radius", "give either radius or a and b, not both")
        return Shell.circle(table["radius"])
    if {"a", "b"} - set(table):
        raise ProblemError(source, "shell.a", "an elliptic shell needs both a and b")
    return Shell(table["a"], table["b"])


def _check_hold_point(data: dict, params: Parameters, source: str):
    """A hold-longest problem asks for a point outside r = sigma, a hold problem inside or on it."""
    from fluid_ocp.models.rest import polar_radius

    x, y = data["hold"]["point"]
    level = data.get("start", {}).get("level_set", "rest")
    r = polar_radius(params, x, y, None if level == "rest" else level)
    if data["kind"] == "hold-longest" and r <= params.sigma:
        raise ProblemError(source, "hold.point", f"r = {r:.4g} <= sigma = {params.sigma:.4g}: "
                           "indefinite holding is possible there; use kind = \"hold\"")
