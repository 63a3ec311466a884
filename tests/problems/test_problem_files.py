"""Problem files: every shipped problem loads; every malformed one gets a one-line error."""
import pytest

from fluid_ocp import problems
from fluid_ocp.problems import ProblemError, load, load_problem
from shared import GOOD_TRANSFER

REQUIRED = {"transfer-circle", "transfer-slider", "transfer-gamma0", "transfer-rotor", "hold-circle", "hold-slider",
            "hold-outside", "fig3"}

GOOD = GOOD_TRANSFER


def test_the_required_problems_are_shipped():
    assert REQUIRED <= set(problems.names())


@pytest.mark.parametrize("name", sorted(REQUIRED))
def test_each_shipped_problem_validates(name):
    spec = load_problem(name)
    assert spec.name == name and spec.description


def _write(tmp_path, text, name="p.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_good_file_loads(tmp_path):
    spec = load(_write(tmp_path, GOOD))
    assert spec.kind == "transfer" and spec.curve.radius == 0.3


@pytest.mark.parametrize("edit, key, reason", [
    (lambda t: t.replace("radius = 0.3", "radius = \"big\""), "curve", "expected a finite number"),
    (lambda t: t.replace("sdot_max = 3.0", "sdot_max = \"2\""), "bounds.sdot_max", "expected a number, got str"),
    (lambda t: t.replace("sdot_max = 3.0", "sdot_max = -2.0"), "bounds.sdot_max", "must be in [1e-06, 1e+06]"),
    (lambda t: t.replace("sdot_max = 3.0", "sdot_max = nan"), "bounds.sdot_max", "must be finite"),
    (lambda t: t.replace("sdot_max = 3.0", "sdot_max = 3.0\nspeed = 1"), "bounds.speed", "unknown key"),
    (lambda t: t.replace("kind = \"transfer\"", "kind = \"transfer\"\ncolour = 1"), "colour", "unknown key"),
    (lambda t: t.replace("Omega_max = 3.0", ""), "bounds.Omega_max", "missing"),
    (lambda t: t.replace("[target]\nx = 0.1\ny = 0.05", ""), "target", "missing table"),
    (lambda t: t.replace("kind = \"transfer\"", "kind = \"teleport\""), "kind", "expected one of"),
    (lambda t: t.replace("set = \"fig3\"", "set = \"fig3\"\nM = -1"), "parameters.M", "must be > 0"),
    (lambda t: t.replace("set = \"fig3\"", "set = \"fig3\"\nlambda7 = 1"), "parameters.lambda7", "unknown key"),
    (lambda t: t.replace("set = \"fig3\"", "set = \"nope\""), "parameters.set", "unknown"),
    (lambda t: t + "[solver]\ntf_min = 50.0\ntf_max = 10.0\n", "solver.tf_min", "must be below solver.tf_max"),
    (lambda t: t + "[solver]\nintervals = 1\n", "solver.intervals", "must be in [2, 5000]"),
    (lambda t: t + "[solver]\ndegree = 3.5\n", "solver.degree", "expected an integer"),
    (lambda t: t + "[solver]\nrefine_switches = 0.0\n", "solver.refine_switches", "must be in (0, 1]"),
    (lambda t: t + "[solver]\nrefine_switches = 1.5\n", "solver.refine_switches", "must be in (0, 1]"),
    (lambda t: t + "[shell]\nradius = 0.2\n", "curve", "leaves the shell"),
    (lambda t: t + "[start]\nalpha = \"spin\"\n", "start.alpha", "expected a number"),
    (lambda t: t.replace("type = \"circle\"\nradius = 0.3", "type = \"slider\"\nangle = 0.0\ns_max = 0.3")
     + "[start]\ns = 0.5\n", "start.s", "outside the mass limits"),
    (lambda t: t + "[hold]\npoint = [0.1, 0.0]\n", "hold", "a transfer problem has a [target]"),
    (lambda t: t.replace("[bounds]\nsdot_max = 3.0\nOmega_max = 3.0", "").replace("kind = \"transfer\"", "kind = \"transfer\"\nbounds = 3"), "bounds", "expected a table"),
    # misspelt: the closest allowed name is suggested
    (lambda t: t.replace("set = \"fig3\"", "set = \"fig3\"\nGama = 0.5"), "parameters.Gama", "did you mean 'Gamma'?"),
    (lambda t: t.replace("set = \"fig3\"", "set = \"fig3\"\ngamma = 0.5"), "parameters.gamma", "did you mean 'Gamma'?"),
    (lambda t: t.replace("Omega_max = 3.0", "Omega_mx = 3.0"), "bounds.Omega_mx", "did you mean 'Omega_max'?"),
    (lambda t: t.replace("kind = \"transfer\"", "kind = \"transfer\"\nGamma = 0.5"), "Gamma",
     "did you mean 'parameters.Gamma'?"),
    (lambda t: t.replace("kind = \"transfer\"", "kind = \"transfr\""), "kind", "did you mean 'transfer'?"),
    (lambda t: t.replace("set = \"fig3\"", "set = \"fig33\""), "parameters.set", "did you mean 'fig3'?"),
    (lambda t: t.replace("radius = 0.3", "radus = 0.3"), "curve", "did you mean 'radius'?"),
    (lambda t: t.replace("type = \"circle\"", "type = \"circel\""), "curve", "did you mean 'circle'?"),
    (lambda t: t + "[solvr]\nintervals = 10\n", "solvr", "did you mean 'solver'?"),
])
def test_malformed_file_names_file_key_and_reason(tmp_path, edit, key, reason):
    path = _write(tmp_path, edit(GOOD))
    with pytest.raises(ProblemError) as err:
        load(path)
    message = str(err.value)
    assert message.startswith(f"{path}: {key}: "), message
    assert reason in message
    assert "\n" not in message


def test_syntax_error_is_reported_as_such(tmp_path):
    with pytest.raises(ProblemError, match=r": syntax: "):
        load(_write(tmp_path, GOOD.replace("x = 0.1", "x = = 0.1")))


def test_missing_file_is_reported(tmp_path):
    with pytest.raises(ProblemError, match=r"nowhere.toml: file: not found"):
        load(tmp_path / "nowhere.toml")


def test_unknown_problem_name_lists_the_known_ones():
    with pytest.raises(ProblemError, match=r"no-such-problem: name: no such problem and no such file \(known: fig3"):
        load_problem("no-such-problem")


def test_misspelt_problem_name_gets_a_did_you_mean():
    with pytest.raises(ProblemError, match=r"transfer-circel: name: no such problem and no such file; "
                                           r"did you mean 'transfer-circle'\? \(known: "):
        load_problem("transfer-circel")


def test_a_word_like_no_key_gets_no_suggestion(tmp_path):
    with pytest.raises(ProblemError) as err:
        load(_write(tmp_path, GOOD.replace("[target]", "[target]\nzzz = 1.0")))
    assert "did you mean" not in str(err.value) and "target.zzz: unknown key (allowed: x, y, tolerance)" in str(err.value)


@pytest.mark.parametrize("overrides, key", [({"bounds.Omega_mx": 1.0}, "bounds.Omega_mx"),
                                            ({"bounds.sdot_max": -1.0}, "bounds.sdot_max"),
                                            ({"curve.radius": 5.0}, "curve"),
                                            ({"solver.tf_min": 200.0}, "solver.tf_min"),
                                            ({"bogus.x": 1}, "bogus.x")])
def test_an_override_error_is_blamed_on_its_source_not_on_the_file(overrides, key):
    spec = load_problem("transfer-circle")
    with pytest.raises(ProblemError) as err:
        spec.with_overrides(overrides, source="--set")
    assert str(err.value).startswith(f"--set: {key}: ") and "transfer-circle.toml" not in str(err.value)


def test_an_error_an_override_causes_elsewhere_is_blamed_on_the_override():
    """nu = 1 moves and widens the rest circle over hold-outside's point (r = 0.933 <= sigma =
    1.02): the file was valid, so the error on hold.point is --set's."""
    with pytest.raises(ProblemError, match=r"^--set: hold.point: r = 0.933 <= sigma = 1.02"):
        load_problem("hold-outside").with_overrides({"parameters.nu": 1.0}, source="--set")


def test_without_a_source_override_errors_keep_the_files_name():
    spec = load_problem("transfer-circle")
    with pytest.raises(ProblemError, match=r"transfer-circle.toml: bounds.Omega_mx: unknown key"):
        spec.with_overrides({"bounds.Omega_mx": 1.0})


def test_hold_longest_inside_the_disc_is_rejected():
    spec = load_problem("hold-outside")
    with pytest.raises(ProblemError, match=r"hold.point: r = .* <= sigma"):
        spec.with_overrides({"hold.point": [0.1, 0.0]})


@pytest.mark.parametrize("text, value", [("3", 3), ("0.5", 0.5), ("true", True), ("[1, 2]", [1, 2]),
                                         ("free", "free"), ('"free"', "free")])
def test_set_values_are_parsed_as_toml(text, value):
    assert problems.parse_value(text) == value


def test_overrides_are_validated_like_the_file():
    spec = load_problem("transfer-circle")
    assert spec.with_overrides({"bounds.sdot_max": 1.5}).bounds["sdot_max"] == 1.5
    with pytest.raises(ProblemError, match=r"bounds.sdot_max: must be in \[1e-06, 1e\+06\]"):
        spec.with_overrides({"bounds.sdot_max": 0})
    with pytest.raises(ProblemError, match=r"bound.sdot_max: unknown table 'bound'"):
        spec.with_overrides({"bound.sdot_max": 1.0})


def test_gamma_override_moves_the_rest_level_set():
    spec = load_problem("transfer-circle").with_overrides({"parameters.Gamma": 0.5})
    assert spec.level_set() == pytest.approx((-0.05, -0.1, 0.0))


def test_transfers_default_to_several_starts_and_holds_to_one():
    data = load_problem("transfer-circle").data
    data = {**data, "solver": {}}
    assert problems.spec.validate(data, "x").solver["starts"] == problems.spec.TRANSFER_STARTS > 1
    hold = {**load_problem("hold-circle").data, "solver": {}}
    assert problems.spec.validate(hold, "x").solver["starts"] == 1


def test_a_file_with_a_byte_order_mark_loads_as_without(tmp_path):
    """As some Windows editors save it; it was "syntax: Invalid statement (at line 1, column 1)"."""
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + GOOD.encode())
    assert load(path).data == load(_write(tmp_path, GOOD)).data


@pytest.mark.skipif(not hasattr(__import__("os"), "mkfifo"), reason="no FIFOs here")
def test_a_fifo_is_refused_at_once_not_waited_on(tmp_path):
    """Opening a FIFO waits for a writer: `ocp solve` hung. Run in a child, so a hang fails."""
    import os
    import subprocess
    import sys

    fifo = tmp_path / "p.toml"
    os.mkfifo(fifo)
    run = subprocess.run([sys.executable, "-m", "fluid_ocp.cli.main", "solve", str(fifo)],
                         capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert run.returncode == 2
    assert run.stderr.strip().splitlines() == [
        f"ocp solve: error: {fifo}: file: not a regular file (a FIFO, a device or a folder is not a "
        "problem file)"]


@pytest.mark.parametrize("path", ["/dev/zero", "."])
def test_a_device_or_a_folder_is_not_a_problem_file(path):
    with pytest.raises(ProblemError, match="file: not a regular file"):
        load(path)


def test_numpy_numbers_and_arrays_are_taken_as_the_python_ones():
    """from_dict refused np.int64 for an integer key and raised a raw ValueError for an array."""
    import numpy as np

    data = load_problem("hold-circle").data
    spec = problems.from_dict({**data, "solver": {**data.get("solver", {}), "intervals": np.int64(20)},
                               "hold": {**data["hold"], "point": np.array(data["hold"]["point"])}})
    assert spec.solver["intervals"] == 20 and type(spec.solver["intervals"]) is int
    assert spec.hold["point"] == list(data["hold"]["point"])


def test_a_numpy_array_where_a_number_goes_is_a_problem_error():
    import numpy as np

    with pytest.raises(ProblemError, match=r"start.alpha: expected a number, got list"):
        problems.from_dict({**load_problem("transfer-circle").data, "start": {"alpha": np.array([1.0, 2.0])}})


def test_a_folder_named_like_a_problem_does_not_hide_the_problem(tmp_path, monkeypatch):
    from fluid_ocp.problems import load_problem

    (tmp_path / "transfer-circle").mkdir()            # e.g. an `--out transfer-circle` here
    monkeypatch.chdir(tmp_path)
    spec = load_problem("transfer-circle")
    assert spec.name == "transfer-circle" and spec.curve.radius == pytest.approx(0.3)


@pytest.mark.parametrize("value", ["[]", "{}", "3"])
def test_a_choice_given_a_list_a_table_or_a_number_is_one_line_not_a_crash(tmp_path, value):
    path = tmp_path / "p.toml"
    path.write_text(GOOD_TRANSFER + f"[solver]\nmethod = {value}\n")
    with pytest.raises(ProblemError, match=r"solver\.method: expected one of multiple-shooting, collocation, got "):
        load(path)
