"""`ocp verify` fails closed: whatever it cannot check, or checks and finds wrong, is exit 1
with a line naming the file (or the folder) and what is wrong."""
import json
import shutil

import pytest

from fluid_ocp.cli.main import main


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    out = tmp_path_factory.mktemp("solved") / "r"
    assert main(["solve", "transfer-circle", "--starts", "1", "--intervals", "16", "--out", str(out)]) == 0
    return out


def _edit_csv(path, edit):
    lines = path.read_text().splitlines()
    path.write_text("\n".join(edit(lines)) + "\n")


def _set_cell(row, column, value):
    def edit(lines):
        header = lines[0].split(",")
        cells = lines[row].split(",")
        cells[header.index(column)] = value
        lines[row] = ",".join(cells)
        return lines
    return edit


def _drop_column(column):
    def edit(lines):
        i = lines[0].split(",").index(column)
        return [",".join(c for j, c in enumerate(line.split(",")) if j != i) for line in lines]
    return edit


def _set_record(**changes):
    def edit(folder):
        path = folder / "solution.json"
        record = json.loads(path.read_text())
        for dotted, value in changes.items():
            *tables, key = dotted.split("__")
            target = record
            for table in tables:
                target = target[table]
            target[key] = value
        path.write_text(json.dumps(record))
    return edit


def _miss_target(folder):
    path = folder / "solution.json"
    record = json.loads(path.read_text())
    record["target"] = [record["target"][0] + 0.05, record["target"][1]]
    path.write_text(json.dumps(record))


TAMPER = {
    "nan-in-trajectory": ("trajectory.csv", lambda f: _edit_csv(f / "trajectory.csv", _set_cell(5, "x", "nan"))),
    "nan-in-controls": ("controls.csv", lambda f: _edit_csv(f / "controls.csv", _set_cell(3, "Omega", "nan"))),
    "missing-column": ("controls.csv", lambda f: _edit_csv(f / "controls.csv", _drop_column("Omega"))),
    "extra-rows": ("trajectory.csv", lambda f: _edit_csv(f / "controls.csv", lambda ls: ls + ls[-2:])),
    "truncated-json": ("solution.json", lambda f: (f / "solution.json").write_text(
        (f / "solution.json").read_text()[:200])),
    "target-miss": ("distance to target", _miss_target),
    # solution.json claims a shorter time than its trajectory takes (T = 5.43 in the issue)
    "objective-claim": ("objective 4.0 in solution.json", _set_record(objective=4.0)),
    "no-objective": ("claims success but no objective", _set_record(objective=None)),
}


@pytest.fixture(scope="module")
def held(tmp_path_factory):
    out = tmp_path_factory.mktemp("held") / "h"
    assert main(["solve", "hold-circle", "--starts", "1", "--no-plots", "--quiet", "--out", str(out)]) == 0
    return out


HOLD_TAMPER = {
    # the record claims a box 100 times tighter than the one its trajectory keeps (ocp solve
    # reports such a hold "unverified"; verify passed it)
    "box-claim": ("leaves the hold box", _set_record(hold__tolerance=1e-6)),
    "effort-claim": ("is not the hold's objective", _set_record(objective=0.01)),
}


CASES = {**{what: ("solved", *case) for what, case in TAMPER.items()},
         **{what: ("held", *case) for what, case in HOLD_TAMPER.items()}}


@pytest.mark.parametrize("which", ["solved", "held"])
def test_the_untouched_result_verifies(request, capsys, which):
    assert main(["verify", str(request.getfixturevalue(which)), "--tol", "1e-5"]) == 0
    assert "FAILED" not in capsys.readouterr().out


@pytest.mark.parametrize("what", CASES)
def test_verify_exits_1_naming_the_file_and_what_is_wrong(request, tmp_path, capsys, what):
    which, named, tamper = CASES[what]
    folder = tmp_path / "r"
    shutil.copytree(request.getfixturevalue(which), folder)
    tamper(folder)
    assert main(["verify", str(folder), "--tol", "1e-5"]) == 1
    failed = [line for line in capsys.readouterr().out.splitlines() if "FAILED" in line]
    assert len(failed) == 1 and named in failed[0]


def test_a_nan_deviation_fails_even_with_the_loosest_tolerance(solved, tmp_path, capsys):
    """max(0.0, nan) is 0.0: a NaN must never pass as 'within tolerance'."""
    folder = tmp_path / "r"
    shutil.copytree(solved, folder)
    _edit_csv(folder / "trajectory.csv", _set_cell(9, "y", "nan"))
    assert main(["verify", str(folder), "--tol", "1e300"]) == 1
