"""Results as data: a saved result folder back as an :class:`~problems.solve.Outcome`, and a
sweep as one dataset.

:func:`load` reads a result folder (what ``ocp solve`` or ``Outcome.save`` wrote) into an
Outcome whose :class:`~ocp.solution.Solution` has the model's state and control names, so
``out.solution.state("x")`` and ``out.solution.control("Omega")`` work as on a fresh solve.
:func:`sweep_dataset` turns a sweep's table and its points' tables into one
``xarray.Dataset`` (written by ``ocp sweep`` as sweep.nc), :func:`load_sweep` reads it back.
xarray is the optional extra ``[data]``; without it only the dataset is missing.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from fluid_ocp.models.curves import from_dict as curve_from_dict
from fluid_ocp.models.reduced import layout_names
from fluid_ocp.ocp.mesh import Mesh
from fluid_ocp.ocp.solution import Solution

from .build import build
from .spec import ProblemError, validate
from .store import SavedFileError, load_result, read_csv
from .tables import (CONTROL_COLUMNS, COSTATE_COLUMNS, TRAJECTORY_COLUMNS, TRAJECTORY_SAMPLES,
                     result_tables)

#: Points of the common normalised time grid tau = t / T of a sweep's dataset
SWEEP_SAMPLES = 201
#: The trajectories a sweep's dataset holds on that grid (states, then controls)
SWEEP_TRAJECTORIES = ("x", "y", "alpha", "s", "sdot", "Omega")
DATASET = "sweep.nc"
EXTRA = "python -m pip install \"fluid-ocp[data]\" (or -e \".[data]\" in a checkout)"


def load(folder) -> "Outcome":  # noqa: F821  (problems.solve.Outcome)
    """A saved result folder as an :class:`~problems.solve.Outcome`.

    Parameters
    ----------
    folder : str or Path
        A result folder: what ``ocp solve`` writes (``results/NAME``), ``Outcome.save`` writes,
        or one point of a sweep (``results/NAME-sweep/000_gamma+0.000000``).

    Returns
    -------
    Outcome
        ``record`` is solution.json as saved; ``trajectory``, ``controls``, ``costates`` the
        tables; ``solution`` a :class:`~ocp.solution.Solution` with ``t``, ``x``, ``u``,
        ``objective``, ``status`` (the engine's), ``tf``, the costates and H at their points,
        and ``state_names`` / ``control_names``. Its states and controls at the nodes are the
        saved ones exactly; between the nodes ``solution.state(t)`` interpolates the saved
        samples (8 per interval) linearly and ``solution.control(t)`` holds each interval's
        control (polynomial controls of collocation come back held). A failed solve loads too,
        with its status (its numbers may be NaN).

    Raises
    ------
    SavedFileError
        A missing, truncated or unreadable file, or a sweep folder (load one of its points, or
        the whole sweep with :func:`load_sweep`); the message names the file.
    """
    from .solve import Outcome

    folder = Path(folder)
    if (folder / "sweep.csv").is_file() and not (folder / "solution.json").is_file():
        raise SavedFileError(f"{folder}: a sweep folder, not a result folder; load one of its "
                             "points (a folder NNN_...) or the whole sweep with load_sweep")
    if not folder.is_dir():
        raise SavedFileError(f"{folder}: no such result folder")
    record, traj, ctrl = load_result(folder, finite=False)      # a failed solve may hold NaN
    path = folder / "costates.csv"
    costates = read_csv(path, COSTATE_COLUMNS) if path.is_file() else None
    try:
        spec = validate(record["problem"], str(folder / "solution.json"))
    except (KeyError, TypeError) as exc:
        raise SavedFileError(f"{folder / 'solution.json'}: no problem to rebuild "
                             f"({type(exc).__name__}: {exc})") from None
    except ProblemError as exc:
        raise SavedFileError(f"{folder / 'solution.json'}: its problem no longer validates: "
                             f"{exc.key}: {exc.reason}") from None
    solution = saved_solution(record, traj, ctrl, costates)
    tables = result_tables(_rows(traj, TRAJECTORY_COLUMNS), _rows(ctrl, CONTROL_COLUMNS),
                           None if costates is None else _rows(costates, COSTATE_COLUMNS))
    return Outcome(build(spec), solution, record, tables)


def _rows(columns: dict, names) -> np.ndarray:
    return np.column_stack([columns[n] for n in names])


def _number(value) -> float:
    return float("nan") if value is None else float(value)


def saved_solution(record: dict, traj: dict, ctrl: dict, costates: dict | None = None) -> Solution:
    """The :class:`~ocp.solution.Solution` of a saved record and its tables (see :func:`load`),
    in the model's layout on the record's curve (a fixed mass: three states, one control)."""
    try:
        state_names, control_names = layout_names(curve_from_dict(record["curve"]))
    except (KeyError, TypeError, ValueError) as exc:
        raise SavedFileError(f"solution.json: curve unreadable ({type(exc).__name__}: {exc})") from None
    t = np.append(ctrl["t_start"], ctrl["t_end"][-1])
    samples = traj["t"]
    Z = np.column_stack([traj[k] for k in state_names])
    x = Z[::TRAJECTORY_SAMPLES]
    u = np.column_stack([ctrl[k] for k in control_names])
    tf = _number(record["final_time"])

    def dense(times):
        times = np.atleast_1d(np.asarray(times, float))
        return np.column_stack([np.interp(times, samples, column) for column in Z.T])

    nx = len(state_names)
    if costates is not None:
        points_t = costates["t"]
        points = np.column_stack([costates[f"lambda_{k}"] for k in state_names])
        H = costates["H"]
        H_u = np.column_stack([costates[f"dH_d{k}"] for k in control_names])
    else:
        points_t, points, H, H_u = np.zeros(0), np.zeros((0, nx)), np.zeros(0), None
    shooting = record.get("method") == "multiple-shooting"   # its costate points are the nodes'
    status = record.get("engine_status", record.get("status"))
    timings = record.get("timings") or {}
    steps = np.diff(t)
    return Solution(
        status=status, success=bool(record.get("converged", status in ("solved", "acceptable"))),
        return_status=record.get("return_status") or "", objective=_number(record.get("objective")),
        tf=tf, t=t, x=x, u=u, method=record.get("method"), options=dict(record.get("options") or {}),
        mesh=Mesh(tuple(steps)) if steps.size and np.all(steps > 0) else None,
        stats={"iterations": record.get("iterations"), **timings,
               "box_refinement": record.get("box_refinement")},
        costate_t=points_t if shooting else np.zeros(0),
        costate=points if shooting else np.zeros((0, nx)),
        costate_points_t=points_t, costate_points=points, hamiltonian=H, hamiltonian_u=H_u,
        hamiltonian_spread=_number(record.get("hamiltonian_spread")),
        hamiltonian_arc_spread=_number(record.get("hamiltonian_arc_spread")),
        verification=dict(record.get("verification") or {}),
        history=list(record.get("refinement") or []), multistart=record.get("multistart"),
        message=record.get("message") or "", attempts=list(record.get("attempts") or []),
        dense=dense, state_names=tuple(state_names), control_names=tuple(control_names))


# -- a sweep as one dataset -----------------------------------------------------------------
def _xarray():
    """xarray, or one line saying how to get it (the extra [data])."""
    try:
        import xarray
    except ImportError:
        raise ImportError(f"a sweep's dataset needs xarray, the extra [data]: {EXTRA}") from None
    return xarray


def resample(traj: dict, ctrl: dict, samples: int = SWEEP_SAMPLES) -> dict[str, np.ndarray]:
    """A result's trajectories on the normalised time grid tau = t / T (``samples`` points of
    [0, 1]): ``t`` and the states (linear between the saved samples) and the controls (held
    per interval, the value of the interval a time falls in; the last of them at tau = 1)."""
    tau = np.linspace(0.0, 1.0, samples)
    T = float(ctrl["t_end"][-1])
    times = tau * T
    out = {"t": times}
    for key in SWEEP_TRAJECTORIES[:4]:
        out[key] = np.interp(times, traj["t"], traj[key])
    k = np.clip(np.searchsorted(ctrl["t_start"], times, side="right") - 1, 0, len(ctrl["t_start"]) - 1)
    for key in SWEEP_TRAJECTORIES[4:]:
        out[key] = np.asarray(ctrl[key], float)[k]
    return out


#: The per-point variables of a sweep's dataset: column of sweep.csv -> kind
_FLOATS = ("objective", "final_time", "solve_seconds", "max_defect", "spread")
_INTEGERS = ("iterations", "round", "tries")
_TEXTS = ("status", "source")
_FLAGS = ("success", "disagree")


def sweep_dataset(rows: list[dict], axes: list[tuple[str, str, list[float]]], tables: list,
                  attrs: dict | None = None, samples: int = SWEEP_SAMPLES):
    """One ``xarray.Dataset`` of a sweep: the table and the trajectories of every point.

    Parameters
    ----------
    rows : list of dict
        The rows of sweep.csv, in grid order (:func:`problems.sweep.run_sweep`).
    axes : list of (name, key, values)
        Per swept key (the product grid): its column in sweep.csv (``gamma``, ``target.x``),
        the problem key (``parameters.Gamma``) and its values.
    tables : list
        Per row, ``(point folder name, trajectory columns, control columns)`` of its best solve,
        or None for a point that could not be built.
    attrs : dict, optional
        More attributes (the problem's name, kind, ...).
    samples : int
        Points of the normalised time grid.

    Returns
    -------
    xarray.Dataset
        Dimensions: one per swept key, named by its column of sweep.csv, with the values as
        coordinates (the key in their attribute ``key``), and ``tau`` (t / T on [0, 1]). Per point:
        objective, final_time, solve_seconds, max_defect, spread, ``objective_SOURCE`` for every
        source (NaN: none); iterations, round, tries (-1: none); status, source, folder (the
        point's result folder, "" when there is none) and, if a point could not be built,
        error; success, disagree. Per point and tau: t
        and the trajectories x, y, alpha, s, sdot, Omega (NaN for a point without a solve).

    Raises
    ------
    ImportError
        Without xarray (one line naming the extra [data]).
    """
    xr = _xarray()
    dims = [name for name, _, _ in axes]
    shape = tuple(len(v) for _, _, v in axes)
    if len(rows) != int(np.prod(shape)):
        raise ValueError(f"sweep_dataset: {len(rows)} rows for a grid of {int(np.prod(shape))} points")
    sources = sorted({k for r in rows for k in r if k.startswith("objective_")})

    def grid(values, dtype):
        return np.asarray(values, dtype=dtype).reshape(shape)

    data = {}
    for key in (*_FLOATS, *sources):
        data[key] = (dims, grid([_number(r.get(key)) for r in rows], float))
    for key in _INTEGERS:
        data[key] = (dims, grid([-1 if r.get(key) is None else int(r[key]) for r in rows], np.int32))
    for key in _TEXTS:
        data[key] = (dims, grid([str(r.get(key) or "") for r in rows], object))
    for key in _FLAGS:
        data[key] = (dims, grid([bool(r.get(key)) for r in rows], bool))
    data["folder"] = (dims, grid([t[0] if t else "" for t in tables], object))
    if any(r.get("error") for r in rows):         # why a point could not be built
        data["error"] = (dims, grid([str(r.get("error") or "") for r in rows], object))
    empty = {key: np.full(samples, np.nan) for key in ("t", *SWEEP_TRAJECTORIES)}
    curves = [resample(t[1], t[2], samples) if t else empty for t in tables]
    for key in ("t", *SWEEP_TRAJECTORIES):
        data[key] = ([*dims, "tau"], np.stack([c[key] for c in curves]).reshape(*shape, samples))
    coords = {name: np.asarray(v, float) for name, _, v in axes}
    coords["tau"] = np.linspace(0.0, 1.0, samples)
    ds = xr.Dataset(data, coords=coords)
    for name, key, _ in axes:
        ds[name].attrs["key"] = key
    ds["tau"].attrs["description"] = "normalised time t / T"
    for key in _INTEGERS:
        ds[key].attrs["missing"] = -1
    ds["folder"].attrs["description"] = "the point's result folder in the sweep folder"
    # netCDF 3 attributes are numbers or text: the lists as comma-separated text
    ds.attrs.update({"title": "fluid-ocp sweep", "keys": ",".join(key for _, key, _ in axes),
                     "sources": ",".join(s.removeprefix("objective_") for s in sources),
                     **(attrs or {})})
    return ds


def dataset_bytes(ds) -> bytes:
    """A dataset as netCDF 3 bytes (SciPy's writer: no C library needed)."""
    return ds.to_netcdf(None, engine="scipy")


def load_sweep(folder):
    """A sweep's dataset (sweep.nc, see :func:`sweep_dataset`) as an ``xarray.Dataset``.

    Parameters
    ----------
    folder : str or Path
        The sweep folder ``ocp sweep`` wrote (or its sweep.nc).

    Raises
    ------
    ImportError
        Without xarray: one line naming the extra ``[data]``.
    SavedFileError
        No sweep.nc (a sweep written without xarray installed, or before it existed), or one
        that cannot be read; the message names the file.
    """
    xr = _xarray()
    path = Path(folder)
    path = path if path.suffix == ".nc" else path / DATASET
    if not path.is_file():
        raise SavedFileError(f"{path}: no sweep dataset (ocp sweep writes it when xarray, the "
                             f"extra [data], is installed: {EXTRA}; then ocp sweep --resume)")
    try:
        with xr.open_dataset(path, engine="scipy") as ds:
            return ds.load()
    except (OSError, ValueError, TypeError) as exc:     # xarray's reasons run over lines
        reason = (str(exc).strip().splitlines() or [""])[0]
        raise SavedFileError(f"{path}: unreadable ({type(exc).__name__}: {reason})") from None
