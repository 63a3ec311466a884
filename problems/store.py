"""The results store: result folders (solution.json, trajectory.csv, controls.csv, costates.csv;
the layout is in results/README.md), written atomically and read back checked.

A result folder is assembled under a temporary name beside its destination and renamed into
place at the end, so an interrupted run leaves either a complete folder or none. A sweep's
solves (its tries) are one file each (:func:`write_try`, the record and the tables in one JSON
file, written atomically too); each point's best is published from its try as a result folder.

Every folder the project writes carries a marker file, :data:`MARKER`, whose text is the kind
of folder ("result", "sweep", "compare", ...). An existing destination is replaced only when
it is empty or carries the marker of the same kind; anything else (a folder with other files,
a regular file, a symbolic link) is refused with :class:`OutputError` before anything is
written, so a file the project did not write is never deleted or hidden. Files are created
0666 and folders 0777 less the umask (0644 / 0755 under the usual umask 022).
"""
from __future__ import annotations

import contextlib
import errno
import json
import os
import re
import shutil
import stat
import tempfile
import warnings
from pathlib import Path

import casadi as ca
import numpy as np

from fluid_ocp.ocp.solution import jsonable

from .recheck import RecordError, recheck
from .tables import CONTROL_COLUMNS, COSTATE_COLUMNS, TRAJECTORY_COLUMNS, TRAJECTORY_SAMPLES  # noqa: F401


def versions() -> dict:
    from fluid_ocp.ocp._version import package_version

    return {"fluid-ocp": package_version(), "casadi": ca.__version__, "ipopt": _ipopt_version(),
            "numpy": np.__version__}


def _ipopt_version() -> str:
    """CasADi does not expose IPOPT's version; its build info names the bundled plugin."""
    return f"bundled with casadi {ca.__version__}"


def write_text_atomic(path: Path, text: str):
    """Write a file under a temporary name in the same folder (``.NAME.PID.XXXXXXXX.tmp``), then
    rename it into place; an OSError (a full disk) is a :class:`WriteError` and leaves the file
    as it was."""
    write_bytes_atomic(path, text.encode("utf-8"))


def write_bytes_atomic(path: Path, data: bytes):
    """:func:`write_text_atomic` for bytes (e.g. a sweep's netCDF dataset)."""
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.{os.getpid()}.", suffix=".tmp")
    except OSError as exc:
        raise WriteError(path, exc, "the file was left as it was") from None
    try:
        os.fchmod(fd, 0o666 & ~umask())      # mkstemp makes 0600
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise WriteError(path, exc, "the file was left as it was") from None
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
LOCK = ".fluid-ocp-lock"       # in a sweep folder: held by the one process that writes it


class OutputError(Exception):
    """An output path the project may not write (it holds files the project did not write)."""


def umask() -> int:
    """The process's umask (os.umask can only be read by setting it: set back at once)."""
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


class WriteError(Exception):
    """A result that could not be written (a full disk, a folder that turned read-only); str() is
    one line naming the path and the system's reason. Whatever stood at that path before is
    intact."""

    def __init__(self, path: Path, exc: OSError | str, kept: str = "nothing there was replaced"):
        self.path, self.reason = Path(path), exc if isinstance(exc, str) else (exc.strerror or str(exc))
        self.kept = kept
        super().__init__(f"{self.path}: could not be written ({self.reason}); {kept}")

    def __reduce__(self):                 # from a worker process to the parent intact
        return type(self), (self.path, self.reason, self.kept)


def check_destination(dest: Path, kind: str = "result", writable: bool = True) -> None:
    """Raise :class:`OutputError` unless ``dest`` is free, empty, or a folder of this kind, and
    (``writable``) a folder can be written where it goes.

    Called before any work starts, so a refused ``--out`` creates nothing.
    """
    dest = Path(dest)
    try:
        mode = os.lstat(dest).st_mode          # one look: another writer may move it meanwhile
    except FileNotFoundError:
        mode = None
    if mode is not None and stat.S_ISLNK(mode):
        raise OutputError(f"{dest}: is a symbolic link; give a new folder or a {kind} folder "
                          "written by fluid-ocp")
    if mode is not None and not stat.S_ISDIR(mode):
        raise OutputError(f"{dest}: exists and is not a folder; give a new folder or a {kind} "
                          "folder written by fluid-ocp")
    found = _foreign(dest, kind)
    if found is not False:
        what = f"a {found} folder" if found else "not empty and not written by fluid-ocp"
        raise OutputError(f"{dest}: {what} (no {MARKER} of kind {kind}); refusing to replace "
                          "it: give a new or empty folder")
    if writable:
        _check_writable(dest)


def _foreign(dest: Path, kind: str, looks: int = 5):
    """False if ``dest`` is absent, empty or a folder of ``kind``; else the kind it has (None:
    no marker). Looked at again when it changes meanwhile (another writer replacing it)."""
    for _ in range(looks):
        try:
            names = [p.name for p in dest.iterdir()] if dest.is_dir() else []
        except FileNotFoundError:              # another writer just moved it aside
            continue
        if all(name in (MARKER, LOCK) for name in names):
            return False
        found = marker_kind(dest)
        if found == kind:
            return False
        if found is not None or dest.is_dir() and MARKER not in names:
            return found                       # a stable answer: not this kind
    return None


def _check_writable(dest: Path) -> None:
    """A folder can be made where ``dest``'s temporary goes (its nearest existing ancestor):
    tried with a probe folder, removed at once. (Inside ``dest`` nothing is written in place,
    but in a sweep folder, whose lock :func:`held_folder` takes before any work.)"""
    here = dest.parent
    while not here.exists() and here != here.parent:
        here = here.parent
    if not here.is_dir():
        raise OutputError(f"{dest}: {here} is not a folder")
    try:
        os.rmdir(tempfile.mkdtemp(dir=here, prefix=".fluid-ocp-probe."))
    except OSError as exc:
        raise OutputError(f"{dest}: cannot write into {here} ({exc.strerror or exc})") from None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:          # e.g. another user's process
        return True
    return True


#: The temporaries a run leaves beside a folder NAME: .NAME.PID.XXXX.partial (being written)
#: and .NAME.old-PID-XXXX (the folder it replaces, being removed); beside a file NAME,
#: .NAME.PID.XXXX.tmp (:func:`write_text_atomic`)
TEMPORARY = re.compile(r"\.(?P<name>.+)\.(?:(?P<pid>\d+)\.[^.]+\.partial|old-(?P<old>\d+)(?:-[0-9a-f]+)?"
                       r"|(?P<file>\d+)\.[^.]+\.tmp)")


def remove_stale(dest: Path) -> None:
    """Remove the temporaries of ``dest`` left by a run that was killed (its process is gone)."""
    dest = Path(dest)
    remove_dead_temporaries(dest.parent, dest.name)


def remove_dead_temporaries(folder: Path, name: str | None = None, files: bool = False) -> None:
    """Remove the temporaries in ``folder`` (of the folder ``name`` only, if given) whose process
    is gone; those of a live process, and any folder without the project's marker, are kept.

    ``files``: also the temporary files of :func:`write_text_atomic` (only in a folder the
    project holds, e.g. a sweep's ``tries/POINT/``: a file carries no marker).
    """
    folder = Path(folder)
    if not folder.is_dir():
        return
    for path in folder.iterdir():
        match = TEMPORARY.fullmatch(path.name)
        if not match or (name is not None and match["name"] != name):
            continue
        pid = int(match["pid"] or match["old"] or match["file"])
        if pid == os.getpid() or _alive(pid) or path.is_symlink():
            continue
        if match["file"]:
            if files and path.is_file():
                with contextlib.suppress(FileNotFoundError):
                    path.unlink()
        elif path.is_dir() and marker_kind(path) is not None:
            shutil.rmtree(path, ignore_errors=True)


@contextlib.contextmanager
def staged_folder(dest: Path, kind: str = "result"):
    """Yield a temporary folder carrying the marker of ``kind``; on success it replaces ``dest``
    in one rename (only if :func:`check_destination` allows it). An OSError on the way (a full
    disk) is a :class:`WriteError`; the folder at ``dest`` is then untouched."""
    dest = Path(dest)
    check_destination(dest, kind)
    try:
        dest.parent.mkdir(parents=True, exist_ok=True)
        remove_stale(dest)
        tmp = Path(tempfile.mkdtemp(dir=dest.parent, prefix=f".{dest.name}.{os.getpid()}.",
                                    suffix=".partial"))
    except OSError as exc:
        raise WriteError(dest, exc) from None
    try:
        os.chmod(tmp, 0o777 & ~umask())      # mkdtemp makes 0700
        mark(tmp, kind)
        yield tmp
        check_destination(dest, kind, writable=False)       # nothing foreign appeared meanwhile
        _put_in_place(tmp, dest)
    except (OSError, WriteError) as exc:       # named by the folder, not by its temporary
        shutil.rmtree(tmp, ignore_errors=True)
        raise WriteError(dest, exc if isinstance(exc, OSError) else exc.reason) from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _put_in_place(tmp: Path, dest: Path, tries: int = 100) -> None:
    """Rename ``tmp`` to ``dest``, moving the folder there (if any) aside first and removing it.

    Two writers of one folder may interleave: a rename onto a folder that another writer has
    just put in place fails, and the move aside is tried again; the last writer's folder stays,
    complete, and every folder moved aside is removed.
    """
    for _ in range(tries):
        old = dest.with_name(f".{dest.name}.old-{os.getpid()}-{os.urandom(4).hex()}")
        try:
            os.replace(dest, old)
        except FileNotFoundError:
            old = None                          # nothing there (or another writer moved it)
        try:
            os.rename(tmp, dest)
            return
        except OSError as exc:
            if exc.errno not in (errno.ENOTEMPTY, errno.EEXIST):
                raise
        finally:
            if old is not None:
                _remove(old)
    raise OSError(errno.EBUSY, f"{dest} kept changing while it was replaced")


def _remove(folder: Path, tries: int = 3) -> None:
    """rmtree, again if something was added meanwhile (another writer's file in the folder it
    had just looked at, before that folder was moved aside)."""
    for _ in range(tries):
        shutil.rmtree(folder, ignore_errors=True)
        if not os.path.lexists(folder):
            return


def load_result(folder: Path, finite: bool = True) -> tuple[dict, dict, dict]:
    """(solution.json, trajectory columns, control columns) of a result folder, checked.

    The columns must all be there, the control intervals contiguous from t = 0 to the final
    time, the trajectory ``TRAJECTORY_SAMPLES`` rows per interval plus the last one, and (with
    ``finite``) every number finite. Raises :class:`SavedFileError` naming the file.
    """
    folder = Path(folder)
    solution = read_json(folder / "solution.json")
    traj = read_csv(folder / "trajectory.csv", TRAJECTORY_COLUMNS, finite)
    ctrl = read_csv(folder / "controls.csv", CONTROL_COLUMNS, finite)
    _check_result(solution, traj, ctrl, finite, folder / "solution.json",
                  folder / "trajectory.csv", folder / "controls.csv")
    return solution, traj, ctrl


def _check_result(solution: dict, traj: dict, ctrl: dict, finite: bool, *files: Path) -> None:
    """The checks of :func:`load_result` across a record and its tables; ``files``: the
    (record, trajectory, controls) file each error names."""
    record_file, traj_file, ctrl_file = files
    for key in ("final_time", "parameters", "curve", "level_set", "success"):
        if key not in solution:
            raise SavedFileError(f"{record_file}: missing key {key!r}")
    n = len(ctrl["t_start"])
    if len(traj["t"]) != TRAJECTORY_SAMPLES * n + 1:
        raise SavedFileError(f"{traj_file}: {len(traj['t'])} rows, expected "
                             f"{TRAJECTORY_SAMPLES * n + 1} for the {n} rows of controls.csv")
    if finite:
        tf = solution["final_time"]
        edges = np.append(ctrl["t_start"], ctrl["t_end"][-1])
        if not (isinstance(tf, (int, float)) and np.all(np.diff(edges) >= 0)
                and ctrl["t_start"][0] == 0 and np.array_equal(ctrl["t_start"][1:], ctrl["t_end"][:-1])
                and np.isclose(edges[-1], tf, rtol=1e-9, atol=1e-12)):
            raise SavedFileError(f"{ctrl_file}: the intervals do not run contiguously "
                                 f"from 0 to the final time {tf} of solution.json")


def write_outcome(folder: Path, outcome, draw=None) -> dict:
    """The complete result folder of one solve (a :class:`problems.solve.Outcome`), renamed
    into place at the end; returns its record. ``Outcome.save`` and ``ocp solve`` both write
    through here.

    ``draw(folder, solution, trajectory, controls)``, when given, draws the plots into the
    folder before the rename (the command line's ``cli.plots.save_result_plots``).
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


TABLE_FILES = (("trajectory", TRAJECTORY_COLUMNS), ("controls", CONTROL_COLUMNS),
               ("costates", COSTATE_COLUMNS))


def _tables_of(outcome) -> dict:
    """{name: Table} of an outcome's tables (costates only when it has them)."""
    tables = {"trajectory": outcome.trajectory, "controls": outcome.controls,
              "costates": outcome.costates}
    return {name: table for name, table in tables.items() if table is not None}


def write_try(path: Path, outcome) -> dict:
    """One solve of a sweep as one file: ``{"record": what solution.json holds, "tables":
    {"trajectory": {"columns": [...], "rows": [[...], ...]}, "controls": ..., "costates": ...}}``
    (compact JSON, numbers exact, non-finite ones null), written atomically; returns the record.

    :func:`publish` makes a result folder of it, byte for byte what :func:`write_outcome` writes.
    """
    path = Path(path)
    record = {**outcome.record, "versions": versions()}
    tables = {name: {"columns": list(t.columns), "rows": t.rows}
              for name, t in _tables_of(outcome).items()}
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise WriteError(path, exc) from None
    write_text_atomic(path, json.dumps(jsonable({"record": record, "tables": tables}),
                                       separators=(",", ":")) + "\n")
    return record


def _read_try(path: Path) -> tuple[dict, dict[str, tuple[list, np.ndarray]]]:
    """(record, {table name: (columns, rows)}) of a try file, its shape checked."""
    data = read_json(path)
    record, tables = data.get("record"), data.get("tables")
    if not isinstance(record, dict) or not isinstance(tables, dict):
        raise SavedFileError(f"{path}: not a sweep's try (no record and tables)")
    out = {}
    for name, columns in TABLE_FILES:
        table = tables.get(name)
        if table is None and name == "costates":
            continue
        try:
            header, rows = list(table["columns"]), np.array(table["rows"], dtype=float, ndmin=2)
        except (TypeError, KeyError, ValueError) as exc:
            raise SavedFileError(f"{path}: table {name!r} unreadable ({type(exc).__name__}: {exc})") from None
        missing = [c for c in columns if c not in header]
        if missing:
            raise SavedFileError(f"{path}: table {name!r}: missing column {missing[0]!r}")
        if rows.shape[0] == 0 or rows.shape[1] != len(header):
            raise SavedFileError(f"{path}: table {name!r}: expected rows of {len(header)} numbers, "
                                 f"got shape {rows.shape}")
        out[name] = (header, rows)
    return record, out


def load_try(path: Path, finite: bool = True) -> tuple[dict, dict, dict]:
    """(record, trajectory columns, control columns) of a try file, checked as
    :func:`load_result` checks a result folder; :class:`SavedFileError` naming the file."""
    path = Path(path)
    record, tables = _read_try(path)
    traj, ctrl = ({c: rows[:, i] for i, c in enumerate(header)}
                  for header, rows in (tables["trajectory"], tables["controls"]))
    if finite:
        for name in ("trajectory", "controls"):
            header, rows = tables[name]
            if not np.all(np.isfinite(rows)):
                row, col = np.argwhere(~np.isfinite(rows))[0]
                raise SavedFileError(f"{path}: table {name!r}, row {row + 1}, column "
                                     f"{header[col]!r}: not a finite number ({rows[row, col]})")
    _check_result(record, traj, ctrl, finite, path, path, path)
    return record, traj, ctrl


def publish(source: Path, dest: Path) -> None:
    """Make ``dest`` the result folder of the try file ``source`` (as :func:`write_outcome` would
    have written it); untouched if it already is, complete."""
    record, tables = _read_try(source)
    text = json.dumps(record, indent=1) + "\n"        # the record is JSON already: as written
    try:
        if (dest / "solution.json").read_text(encoding="utf-8") == text:
            load_result(dest)                  # and its other files are intact too
            return
    except (OSError, UnicodeDecodeError, SavedFileError):
        pass
    with staged_folder(dest) as tmp:
        write_text_atomic(tmp / "solution.json", text)
        for name, (header, rows) in tables.items():
            write_text_atomic(tmp / f"{name}.csv", csv_text(header, rows))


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
    """A warm start rebuilt from a saved result folder, or from a sweep's try file
    (:func:`problems.recheck.saved_guess`)."""
    from .recheck import saved_guess as guess

    folder = Path(folder)
    tried = folder.is_file()
    try:
        return guess(*(load_try(folder) if tried else load_result(folder)))
    except RecordError as exc:
        raise SavedFileError(f"{folder if tried else faulty_file(folder, exc)}: {exc}") from None


def faulty_file(folder: Path, exc) -> Path:
    """The file a :class:`~problems.recheck.RecordError` is about."""
    return Path(folder) / ("controls.csv" if exc.part == "controls" else "solution.json")


@contextlib.contextmanager
def held_folder(dest: Path, kind: str):
    """A context: the folder ``dest`` of ``kind`` created (checked, marked), its file lock
    :data:`LOCK` held until the end, and the temporaries of dead runs in it (and one level
    below, e.g. a sweep's ``tries/POINT/``, files included) removed.

    A second process that asks for the same folder meanwhile gets :class:`OutputError` at once:
    two writers never share a folder (a sweep resumed while it still runs is refused).
    """
    from filelock import FileLock, Timeout

    check_destination(dest, kind)
    dest = Path(dest)
    try:
        dest.mkdir(parents=True, exist_ok=True)
        lock = FileLock(dest / LOCK, timeout=0)
        lock.acquire()
    except Timeout:
        raise OutputError(f"{dest}: another process is writing this {kind} folder; wait for it "
                          "to end, or give another folder") from None
    except OSError as exc:                     # before any work: bad input, not a failed write
        raise OutputError(f"{dest}: cannot write into it ({exc.strerror or exc})") from None
    try:
        mark(dest, kind)
        for folder in [dest, *(p for p in dest.glob("*/*") if p.is_dir() and not p.is_symlink())]:
            remove_dead_temporaries(folder, files=True)
        yield dest
    finally:
        lock.release()


class FolderStore:
    """The store a sweep (:mod:`problems.sweep`) reads and writes through, on a filesystem: each
    solve (a try) one file, each point's best a result folder published from its try. Stateless,
    so it pickles to worker processes."""

    def check(self, dest: Path, kind: str) -> None:
        """:func:`check_destination`: refuse a destination the project may not write."""
        check_destination(dest, kind)

    @contextlib.contextmanager
    def open(self, dest: Path, kind: str):
        """A context: the folder ``dest`` of ``kind`` created (checked, marked) and held by this
        process alone (:func:`held_folder`)."""
        with held_folder(dest, kind) as folder:
            yield folder

    def write(self, path: Path, outcome) -> dict:
        """:func:`write_try`: a solve as one file; the record written."""
        return write_try(path, outcome)

    def load(self, path: Path, finite: bool = True) -> tuple[dict, dict, dict]:
        """:func:`load_try`: a try's record and tables, checked complete (and finite)."""
        return load_try(path, finite)

    def guess(self, path: Path):
        """:func:`saved_guess`: the warm start a try gives."""
        return saved_guess(path)

    def publish(self, path: Path, folder: Path) -> None:
        """:func:`publish`: the result folder of a try."""
        publish(path, folder)

    def record(self, folder: Path) -> dict:
        """The solution.json of a result folder (it may be a failed solve's)."""
        return read_json(Path(folder) / "solution.json")

    def write_text(self, path: Path, text: str) -> None:
        """:func:`write_text_atomic`."""
        write_text_atomic(path, text)

    def write_bytes(self, path: Path, data: bytes) -> None:
        """:func:`write_bytes_atomic`."""
        write_bytes_atomic(path, data)

    def discard(self, path: Path) -> None:
        """Remove a file the project wrote, if it is there (a dataset that would be stale)."""
        with contextlib.suppress(FileNotFoundError):
            os.unlink(path)
