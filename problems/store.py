"""The results store: result folders (solution.json, trajectory.csv, controls.csv, costates.csv;
the layout is in results/README.md), written atomically and read back checked.

A result folder is assembled under a temporary name beside its destination and renamed into
place at the end, so an interrupted run leaves either a complete folder or none.

Every folder the project writes carries a marker file, :data:`MARKER`, whose text is the kind
of folder ("result", "sweep", "compare", ...). An existing destination is replaced only when
it is empty or carries the marker of the same kind; anything else (a folder with other files,
a regular file, a symbolic link) is refused with :class:`OutputError` before anything is
written, so a file the project did not write is never deleted or hidden. Files are created
0666 and folders 0777 less the umask (0644 / 0755 under the usual umask 022).
"""
from __future__ import annotations

import contextlib
import json
import os
import re
import shutil
import tempfile
import warnings
from pathlib import Path

import casadi as ca
import numpy as np

from fluid_ocp.ocp.solution import jsonable

from .recheck import RecordError, recheck
from .tables import CONTROL_COLUMNS, COSTATE_COLUMNS, TRAJECTORY_COLUMNS  # noqa: F401


def versions() -> dict:
    from fluid_ocp.ocp._version import package_version

    return {"fluid-ocp": package_version(), "casadi": ca.__version__, "ipopt": _ipopt_version(),
            "numpy": np.__version__}


def _ipopt_version() -> str:
    """CasADi does not expose IPOPT's version; its build info names the bundled plugin."""
    return f"bundled with casadi {ca.__version__}"


def write_text_atomic(path: Path, text: str):
    """Write a file under a temporary name in the same folder, then rename it into place."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_umask())      # mkstemp makes 0600
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_json_atomic(path: Path, data) -> None:
    """``data`` as indented JSON (non-finite floats as null), written atomically."""
    write_text_atomic(path, json.dumps(jsonable(data), indent=1) + "\n")


def csv_text(columns, rows) -> str:
    lines = [",".join(columns)]
    lines += [",".join(repr(float(v)) for v in row) for row in np.atleast_2d(rows)]
    return "\n".join(lines) + "\n"


class SavedFileError(Exception):
    """A saved result file that is missing, unreadable or inconsistent; str() names the file."""


def read_csv(path: Path, columns=(), finite: bool = False) -> dict[str, np.ndarray]:
    """The columns of a saved CSV file; ``columns`` must be present, ``finite``: no NaN/inf.

    Raises :class:`SavedFileError` naming the file and what is wrong.
    """
    path = Path(path)
    try:
        with open(path, encoding="utf-8") as fh:
            header = fh.readline().strip().split(",")
        missing = [c for c in columns if c not in header]
        if missing:
            raise SavedFileError(f"{path}: missing column {missing[0]!r}")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")          # "empty input file" is reported below
            data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise SavedFileError(f"{path}: unreadable ({type(exc).__name__}: {exc})") from None
    if data.shape[0] == 0 or data.shape[1] != len(header):
        raise SavedFileError(f"{path}: expected rows of {len(header)} numbers, got shape {data.shape}")
    if finite and not np.all(np.isfinite(data)):
        row, col = np.argwhere(~np.isfinite(data))[0]
        raise SavedFileError(f"{path}: row {row + 1}, column {header[col]!r}: not a finite number "
                             f"({data[row, col]})")
    return {name: data[:, i] for i, name in enumerate(header)}


def read_json(path: Path) -> dict:
    """A saved JSON object; :class:`SavedFileError` naming the file if it is not one."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise SavedFileError(f"{path}: unreadable ({type(exc).__name__}: {exc})") from None
    if not isinstance(data, dict):
        raise SavedFileError(f"{path}: expected a JSON object, got {type(data).__name__}")
    return data


MARKER = ".fluid-ocp-result"   # in every folder the project writes; its text is the kind


class OutputError(Exception):
    """An output path the project may not write (it holds files the project did not write)."""


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def marker_kind(folder: Path) -> str | None:
    """The kind written in ``folder``'s marker, or None when it has none."""
    try:
        return (Path(folder) / MARKER).read_text(encoding="utf-8").strip()
    except (OSError, UnicodeDecodeError):
        return None


def mark(folder: Path, kind: str) -> None:
    """Put the project's marker of ``kind`` into ``folder``."""
    write_text_atomic(Path(folder) / MARKER, kind + "\n")


def check_destination(dest: Path, kind: str = "result") -> None:
    """Raise :class:`OutputError` unless ``dest`` is free, empty, or a folder of this kind.

    Called before any work starts, so a refused ``--out`` creates nothing.
    """
    dest = Path(dest)
    if dest.is_symlink():
        raise OutputError(f"{dest}: is a symbolic link; give a new folder or a {kind} folder "
                          "written by fluid-ocp")
    if dest.exists() and not dest.is_dir():
        raise OutputError(f"{dest}: exists and is not a folder; give a new folder or a {kind} "
                          "folder written by fluid-ocp")
    if dest.is_dir() and any(p.name != MARKER for p in dest.iterdir()):
        found = marker_kind(dest)
        if found != kind:
            what = f"a {found} folder" if found else "not empty and not written by fluid-ocp"
            raise OutputError(f"{dest}: {what} (no {MARKER} of kind {kind}); refusing to replace "
                              "it: give a new or empty folder")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:          # e.g. another user's process
        return True
    return True


def remove_stale(dest: Path) -> None:
    """Remove the temporaries of ``dest`` left by a run that was killed (its process is gone)."""
    dest = Path(dest)
    pattern = re.compile(rf"\.{re.escape(dest.name)}\.(?:(\d+)\.[^.]+\.partial|old-(\d+))")
    if not dest.parent.is_dir():
        return
    for path in dest.parent.iterdir():
        match = pattern.fullmatch(path.name)
        if match and path.is_dir() and not path.is_symlink():
            pid = int(match.group(1) or match.group(2))
            if pid != os.getpid() and not _alive(pid) and marker_kind(path) is not None:
                shutil.rmtree(path, ignore_errors=True)


@contextlib.contextmanager
def staged_folder(dest: Path, kind: str = "result"):
    """Yield a temporary folder carrying the marker of ``kind``; on success it replaces ``dest``
    in one rename (only if :func:`check_destination` allows it)."""
    dest = Path(dest)
    check_destination(dest, kind)
    dest.parent.mkdir(parents=True, exist_ok=True)
    remove_stale(dest)
    tmp = Path(tempfile.mkdtemp(dir=dest.parent, prefix=f".{dest.name}.{os.getpid()}.",
                                suffix=".partial"))
    try:
        os.chmod(tmp, 0o777 & ~_umask())      # mkdtemp makes 0700
        mark(tmp, kind)
        yield tmp
        check_destination(dest, kind)          # nothing foreign appeared meanwhile
        if dest.exists():
            old = dest.with_name(f".{dest.name}.old-{os.getpid()}")
            os.replace(dest, old)
            os.replace(tmp, dest)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, dest)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def load_result(folder: Path, finite: bool = True) -> tuple[dict, dict, dict]:
    """(solution.json, trajectory columns, control columns) of a result folder, checked.

    The columns must all be there, the control intervals contiguous from t = 0 to the final
    time, the trajectory ``TRAJECTORY_SAMPLES`` rows per interval plus the last one, and (with
    ``finite``) every number finite. Raises :class:`SavedFileError` naming the file.
    """
    from .solve import TRAJECTORY_SAMPLES

    folder = Path(folder)
    solution = read_json(folder / "solution.json")
    for key in ("final_time", "parameters", "curve", "level_set", "success"):
        if key not in solution:
            raise SavedFileError(f"{folder / 'solution.json'}: missing key {key!r}")
    traj = read_csv(folder / "trajectory.csv", TRAJECTORY_COLUMNS, finite)
    ctrl = read_csv(folder / "controls.csv", CONTROL_COLUMNS, finite)
    n = len(ctrl["t_start"])
    if len(traj["t"]) != TRAJECTORY_SAMPLES * n + 1:
        raise SavedFileError(f"{folder / 'trajectory.csv'}: {len(traj['t'])} rows, expected "
                             f"{TRAJECTORY_SAMPLES * n + 1} for the {n} rows of controls.csv")
    if finite:
        tf = solution["final_time"]
        edges = np.append(ctrl["t_start"], ctrl["t_end"][-1])
        if not (isinstance(tf, (int, float)) and np.all(np.diff(edges) >= 0)
                and ctrl["t_start"][0] == 0 and np.array_equal(ctrl["t_start"][1:], ctrl["t_end"][:-1])
                and np.isclose(edges[-1], tf, rtol=1e-9, atol=1e-12)):
            raise SavedFileError(f"{folder / 'controls.csv'}: the intervals do not run contiguously "
                                 f"from 0 to the final time {tf} of solution.json")
    return solution, traj, ctrl


def write_outcome(folder: Path, outcome, draw=None) -> dict:
    """The complete result folder of one solve (a :class:`problems.solve.Outcome`), renamed
    into place at the end; returns its record.

    ``draw(folder, solution, trajectory, controls)``, when given, draws the plots into the
    folder before the rename (the command line's ``cli.plots.plot_result``).
    """
    record = {**outcome.record, "versions": versions()}
    with staged_folder(folder) as tmp:
        write_json_atomic(tmp / "solution.json", record)
        for name, table in (("trajectory", outcome.trajectory), ("controls", outcome.controls),
                            ("costates", outcome.costates)):
            if table is not None:
                write_text_atomic(tmp / f"{name}.csv", csv_text(table.columns, table.rows))
        if draw is not None:
            draw(tmp, *load_result(tmp, finite=False))      # a failed solve may hold NaN
    return record


def verify_folder(folder: Path) -> dict:
    """Re-simulate a saved result in the full model (:func:`problems.recheck.recheck`).

    Raises :class:`SavedFileError` (naming the file) for a missing, truncated or non-finite
    file. ``goal_limit`` is the target's tolerance (None for holding).
    """
    solution, traj, ctrl = load_result(folder)
    try:
        return recheck(solution, traj, ctrl)
    except RecordError as exc:
        raise SavedFileError(f"{faulty_file(folder, exc)}: {exc}") from None


def saved_guess(folder: Path):
    """A warm start rebuilt from a saved result (:func:`problems.recheck.saved_guess`)."""
    from .recheck import saved_guess as guess

    try:
        return guess(*load_result(folder))
    except RecordError as exc:
        raise SavedFileError(f"{faulty_file(folder, exc)}: {exc}") from None


def faulty_file(folder: Path, exc) -> Path:
    """The file a :class:`~problems.recheck.RecordError` is about."""
    return Path(folder) / ("controls.csv" if exc.part == "controls" else "solution.json")


def copy_result(source: Path, dest: Path) -> None:
    """Make ``dest`` a copy of the result folder ``source`` (untouched if it already is one)."""
    try:
        if (dest / "solution.json").read_bytes() == (source / "solution.json").read_bytes():
            load_result(dest)                  # and its other files are intact too
            return
    except (OSError, SavedFileError):
        pass
    with staged_folder(dest) as tmp:
        for f in sorted(source.iterdir()):
            if f.is_file():
                shutil.copy2(f, tmp / f.name)


class FolderStore:
    """The store a sweep (:mod:`problems.sweep`) reads and writes through: result folders on a
    filesystem, one per solve. Stateless, so it pickles to worker processes."""

    def check(self, dest: Path, kind: str) -> None:
        """:func:`check_destination`: refuse a destination the project may not write."""
        check_destination(dest, kind)

    @contextlib.contextmanager
    def open(self, dest: Path, kind: str):
        """A context: the folder ``dest`` of ``kind`` created (checked, marked), without the
        temporaries that killed runs left in it."""
        check_destination(dest, kind)
        dest = Path(dest)
        dest.mkdir(parents=True, exist_ok=True)
        mark(dest, kind)
        for stale in [*dest.glob(".*.partial"), *dest.glob("tries/*/.*.partial")]:
            shutil.rmtree(stale, ignore_errors=True)     # left by a killed run: never used
        yield dest

    def record(self, folder: Path) -> dict:
        """The solution.json of a result folder (it may be a failed solve's)."""
        return read_json(Path(folder) / "solution.json")

    def load(self, folder: Path) -> tuple[dict, dict, dict]:
        """:func:`load_result`: record and tables, checked complete and finite."""
        return load_result(folder)

    def guess(self, folder: Path):
        """:func:`saved_guess`: the warm start a saved result gives."""
        return saved_guess(folder)

    def write(self, folder: Path, outcome) -> dict:
        """:func:`write_outcome` without plots; the record written."""
        return write_outcome(folder, outcome)

    def copy(self, source: Path, dest: Path) -> None:
        """:func:`copy_result`."""
        copy_result(source, dest)

    def write_text(self, path: Path, text: str) -> None:
        """:func:`write_text_atomic`."""
        write_text_atomic(path, text)
