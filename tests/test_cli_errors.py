"""User-facing CLI errors, run the way a user runs them (``python -m marsflap.cli`` in a subprocess):
exit status 2, exactly one line on stderr that names the file / variable / extra, no traceback;
``--debug`` / ``MARSFLAP_DEBUG=1`` bring the traceback back.  Plus ``size --json`` carrying mu
into ``ns write``.  The messages are those of the README's "Bad input" table."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
QS_MODEL = SRC / "marsflap" / "surrogate" / "data" / "quasi_steady"


def _env(**extra):
    env = dict(os.environ, OPENMDAO_REPORTS="0",
               PYTHONPATH=os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]))
    env.pop("MARSFLAP_DEBUG", None)
    env.update(extra)
    return env


def marsflap(*args, env=None, python_prefix=None):
    """Run ``python -m marsflap.cli ARGS`` (or, with ``python_prefix``, a ``python -c`` that first
    runs that code and then the CLI's main) and return the CompletedProcess."""
    if python_prefix is None:
        cmd = [sys.executable, "-m", "marsflap.cli", *args]
    else:
        code = f"{python_prefix}\nimport sys\nfrom marsflap.cli import main\nsys.exit(main({list(args)!r}))"
        cmd = [sys.executable, "-c", code]
    return subprocess.run(cmd, capture_output=True, text=True, env=env or _env(), timeout=300)


def assert_one_line_error(proc, *fragments, status=2):
    err = proc.stderr
    assert proc.returncode == status, (proc.returncode, err)
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
    return lines[0]


def test_tiny_mass_is_a_range_error_not_a_singular_jacobian():
    line = assert_one_line_error(marsflap("size", "--mass=1e-320kg"))
    assert line.startswith("marsflap size: error: mass = ")
    assert line.endswith("kg (node 0) is outside the allowed range [1e-06, 1000] kg")
    line = assert_one_line_error(marsflap("size", "--mass=2000kg"))
    assert line == "marsflap size: error: mass = 2000 kg (node 0) is outside the allowed range [1e-06, 1000] kg"


def test_missing_dataset_names_the_file():
    line = assert_one_line_error(marsflap("train", "--dataset", "missing.csv", "--out", "m"))
    assert line == ("marsflap train: error: data set file missing.csv is missing "
                    "(a data set is a CSV plus a JSON manifest)")


def test_altitude_with_a_preset_that_ignores_it_is_an_error():
    line = assert_one_line_error(marsflap("size", "--altitude", "1000"))
    assert line == ("marsflap size: error: altitude = 1000 m is given but atmosphere 'mars-paper' does not "
                    "depend on altitude; altitude is allowed only with mars-glenn, earth-isa")


def test_altitude_with_a_preset_that_uses_it_is_recorded():
    proc = marsflap("size", "--atmosphere", "earth-isa", "--altitude", "1000", "--domain-check", "ignore",
                    "--json")
    assert proc.returncode == 0, proc.stderr
    rec = json.loads(proc.stdout)
    assert rec["altitude_m"] == 1000.0
    # ISA at 1000 m: rho = 1.1117 kg/m^3 (ISO 2533)
    assert rec["rho_kg_m3"] == pytest.approx(1.1117, abs=1e-4)


def test_corrupt_model_file_is_one_line(tmp_path):
    model = tmp_path / "model"
    shutil.copytree(QS_MODEL, model)
    data = (model / "CL.npz").read_bytes()
    (model / "CL.npz").write_bytes(data[:100])          # truncated
    line = assert_one_line_error(marsflap("size", "--surrogate", str(model)))
    assert line.startswith("marsflap size: error: ")


def test_missing_foamlib_says_which_extra_to_install(tmp_path):
    # sys.modules[name] = None makes ``import foamlib`` raise ImportError, as on an installation without it
    proc = marsflap("ns", "write", str(tmp_path / "case"), "--c", "0.0588", "--R", "0.235", "--f", "26.5",
                    "--Phi", "35.8", "--rho", "0.0174", "--mu", "1.49e-5", "--U-ref", "12.25",
                    python_prefix="import sys; sys.modules['foamlib'] = None")
    line = assert_one_line_error(proc)
    assert line == "marsflap ns: error: writing OpenFOAM cases needs foamlib: pip install 'marsflap[foam]'"


def test_usage_errors_are_one_line():
    line = assert_one_line_error(marsflap("size", "--mass", "10lb"))
    assert line == ("marsflap size: error: argument --mass: mass unit 'lb' is unknown; allowed: mg, g, kg "
                    "(see marsflap size --help)")


def test_debug_flag_and_variable_show_the_traceback():
    for proc in (marsflap("--debug", "size", "--aspect-ratio", "0"),
                 marsflap("size", "--aspect-ratio", "0", env=_env(MARSFLAP_DEBUG="1"))):
        assert proc.returncode != 0
        assert "Traceback" in proc.stderr
        assert "aspect_ratio = 0 (node 0) is outside the allowed range (0, 20]" in proc.stderr
    assert_one_line_error(marsflap("size", "--aspect-ratio", "0"),
                          "marsflap size: error: aspect_ratio = 0 (node 0) is outside the allowed range (0, 20]")


def test_unexpected_error_is_one_line_naming_its_type(monkeypatch, capsys):
    import marsflap.cli as cli

    def broken(args):
        raise RuntimeError("something\nbroke")
    monkeypatch.setattr(cli, "_size", broken)
    monkeypatch.delenv("MARSFLAP_DEBUG", raising=False)
    assert cli.main(["size"]) == 1
    err = capsys.readouterr().err
    assert err == ("marsflap size: internal error: RuntimeError: something broke "
                   "(rerun with --debug or MARSFLAP_DEBUG=1 for the traceback)\n")


def test_size_json_has_mu_and_feeds_ns_write(tmp_path):
    proc = marsflap("size", "--json")
    assert proc.returncode == 0, proc.stderr
    rec = json.loads(proc.stdout)
    # mars-paper: mu = 0.83 mu_E (Pohly et al. 2021, section 1), mu_E = 1.7894e-5 Pa s (ISA)
    assert rec["mu_Pa_s"] == pytest.approx(0.83 * 1.7894e-5, rel=1e-12)
    case = tmp_path / "case"
    args = ["ns", "write", str(case), "--c", rec["c_m"], "--R", rec["R_m"], "--f", rec["f_Hz"],
            "--Phi", rec["Phi_deg"], "--rho", rec["rho_kg_m3"], "--mu", rec["mu_Pa_s"],
            "--U-ref", rec["U_ref_m_s"], "--mass", rec["mass_kg"], "--g", rec["g_m_s2"]]
    proc = marsflap(*map(str, args))
    assert proc.returncode == 0, proc.stderr
    design = json.loads((case / "marsflap_case.json").read_text())["design"]
    # the written case is the sized design: its Re = rho U_ref c / mu is the one sizing found
    assert design["derived"]["Re"] == pytest.approx(rec["Re"], rel=1e-9)
    assert design["derived"]["aspect_ratio"] == pytest.approx(rec["aspect_ratio"], rel=1e-9)


def test_component_errors_lose_openmdao_s_prefix():
    line = assert_one_line_error(marsflap("size", "--atmosphere", "earth-isa", "--altitude", "20000"))
    assert line == ("marsflap size: error: altitude (earth-isa) = 20000 m (node 0) is outside the allowed "
                    "range [0, 11000] m")


def _readme_cli_rows():
    import re
    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    section = text.split("\n## Bad input\n", 1)[1].split("\n## ", 1)[0]
    rows = []
    for line in section.splitlines():
        m = re.match(r"\| `(marsflap [^`]*)`[^|]*\| `(marsflap [^`]*)` \|$", line)
        if m and "…" not in m.group(1):
            rows.append(m.groups())
    return rows


def test_readme_bad_input_table_has_the_cli_rows():
    assert len(_readme_cli_rows()) >= 12


@pytest.mark.parametrize("command, message", _readme_cli_rows())
def test_readme_bad_input_table_is_what_the_cli_prints(command, message, capsys, monkeypatch):
    """Each runnable ``marsflap`` row of the README's table, through the CLI's main (in process, for
    speed; the tests above run the console entry point itself)."""
    import shlex
    from marsflap.cli import main
    monkeypatch.delenv("MARSFLAP_DEBUG", raising=False)
    with pytest.raises(SystemExit) as exit_info:
        sys.exit(main(shlex.split(command)[1:]))
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err == message + "\n"


def test_closed_stdout_is_not_a_traceback():
    """``marsflap size | head -1``: the reader has gone; exit 141 (as for SIGPIPE) and nothing on stderr."""
    read_end, write_end = os.pipe()
    os.close(read_end)                       # closed before the CLI writes: its first write fails
    try:
        proc = subprocess.run([sys.executable, "-m", "marsflap.cli", "size"], stdout=write_end,
                              stderr=subprocess.PIPE, text=True, env=_env(), timeout=300)
    finally:
        os.close(write_end)
    assert proc.returncode == 141, proc.stderr
    assert proc.stderr == ""


def test_ctrl_c_is_one_line_and_status_130(monkeypatch, capsys):
    import marsflap.cli as cli

    def interrupted(args):
        raise KeyboardInterrupt
    monkeypatch.setattr(cli, "_size", interrupted)
    monkeypatch.delenv("MARSFLAP_DEBUG", raising=False)
    assert cli.main(["size"]) == 130
    assert capsys.readouterr().err == "marsflap size: interrupted\n"


# ------------------------------------------------------------------------------------------------
# The whole "Bad input" table of the README, row by row: the rows above with a complete `marsflap`
# command run through main; every other row has its runner here, which makes the situation it
# describes (a damaged model file, a held lock, a stale status ...) and runs the terminal program.
# ------------------------------------------------------------------------------------------------
README = Path(__file__).resolve().parents[1] / "README.md"
NS_DESIGN = ["--c", "0.06", "--R", "0.24", "--f", "26", "--Phi", "35.8", "--rho", "0.0174",
             "--mu", "1.485e-5", "--U-ref", "12.25", "--level", "tiny", "--n-periods", "2"]


def _readme_table():
    """[(first cell, [backtick spans of the second cell], second cell)] of the Bad input table."""
    import re
    section = README.read_text().split("\n## Bad input\n", 1)[1].split("\n## ", 1)[0]
    rows = []
    for line in section.splitlines():
        if not line.startswith("| ") or line.startswith("| bad input"):
            continue
        first, second = line[2:-2].split(" | ")
        rows.append((first, re.findall(r"`([^`]+)`", second), second))
    return rows


def _pattern(documented, **paths):
    """A regex of a documented message: '…' stands for any text, DIR / CASE for the paths made,
    N for a number."""
    import re
    pattern = re.escape(documented).replace("…", ".*?")
    for name, path in paths.items():
        pattern = pattern.replace(name, re.escape(str(path)))
    return re.sub(r"(?<![A-Za-z_])N(?![A-Za-z_])", r"\\d+", pattern)


def _assert_documented(documented, produced, **paths):
    import re
    pattern = _pattern(documented, **paths)
    # a message documented from 'error:' on is printed after its command's 'marsflap ns: '
    ok = (re.search(pattern + "$", produced) if documented.startswith(("error:", "interrupted:", "results of"))
          else re.fullmatch(pattern, produced))
    assert ok, (documented, produced)


def _stderr_line(proc, status=2):
    return assert_one_line_error(proc, status=status)


def _model_dir(tmp_path, damage):
    model = tmp_path / "model"
    shutil.copytree(QS_MODEL, model)
    damage(model)
    return model


def _edit_weights(model):
    import numpy as np
    with np.load(model / "CL.npz") as z:
        arrays = dict(z)
    key = sorted(arrays)[0]
    arrays[key] = arrays[key] * 1.001
    np.savez(model / "CL.npz", **arrays)


def _drop_manifest_key(key):
    def damage(model):
        manifest = json.loads((model / "CL.json").read_text())
        manifest.pop(key, None)
        if key == "k_convention":                   # nor does its data set's source say
            manifest["trained_on"]["source"].get("kinematics", {}).pop("k_convention", None)
        (model / "CL.json").write_text(json.dumps(manifest))
    return damage


def _problem_script_error(**values):
    import openmdao.api as om
    from marsflap.api import HoverVehicle
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("vehicle", HoverVehicle(), promotes=["*"])
    prob.setup()
    for name, value in values.items():
        prob.set_val(name, value)
    with pytest.raises(om.AnalysisError) as info:
        prob.run_model()
    return ["om.AnalysisError", str(info.value)]


def _size_design_error(*args, **kwargs):
    from marsflap.api import size_design
    with pytest.raises(ValueError) as info:
        size_design(*args, **kwargs)
    return [f"ValueError: {info.value}"]


def _written_case(tmp_path):
    case = tmp_path / "case"
    proc = marsflap("ns", "write", str(case), *NS_DESIGN)
    assert proc.returncode == 0, proc.stderr
    return case


def _row_foamlib(tmp_path):
    proc = marsflap("ns", "write", str(tmp_path / "case"), *NS_DESIGN,
                    python_prefix="import sys; sys.modules['foamlib'] = None")
    return [_stderr_line(proc)], {}


def _row_cl_only(tmp_path):
    proc = marsflap("size", "--surrogate", "navier-stokes-first-two-periods")
    assert proc.returncode == 0, proc.stderr
    row = next(line for line in proc.stdout.splitlines() if line.startswith("power and flight time"))
    return [" ".join(row.split())], {}


def _row_model_file(damage):
    def run(tmp_path):
        model = _model_dir(tmp_path, damage)
        return [_stderr_line(marsflap("size", "--surrogate", str(model)))], {"DIR": model}
    return run


def _row_manifests(tmp_path):
    lines = []
    for key in ("weights_hash", "k_convention"):
        model = _model_dir(tmp_path / key, _drop_manifest_key(key))
        lines.append((_stderr_line(marsflap("size", "--surrogate", str(model))), model))
    (first, dir1), (second, dir2) = lines
    return [first.replace(str(dir1), "DIR"), second.replace(str(dir2), "DIR")], {"DIR": "DIR"}


def _row_foreign_directory(tmp_path):
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("years of work")
    line = _stderr_line(marsflap("ns", "write", str(foreign), *NS_DESIGN))
    assert (foreign / "thesis.tex").read_text() == "years of work"        # nothing is deleted
    return [line], {"DIR": foreign}


def _row_busy(tmp_path):
    case = _written_case(tmp_path)
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom marsflap.cfd.case import case_lock\n"
         "with case_lock(sys.argv[1]):\n    print('locked', flush=True)\n    time.sleep(120)\n", str(case)],
        stdout=subprocess.PIPE, text=True, env=_env())
    try:
        assert holder.stdout.readline().strip() == "locked"
        line = _stderr_line(marsflap("ns", "run", str(case)), status=1)
    finally:
        holder.kill()
        holder.wait()
    assert f"(PID {holder.pid}," in line
    return [line], {"CASE": case}


def _row_stale_pid(tmp_path):
    from marsflap.cfd.json_files import write_json_atomic
    from marsflap.cfd.status import STATUS_FILE
    case = _written_case(tmp_path)
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    write_json_atomic(case / STATUS_FILE, {"state": "solving", "pid": dead.pid})
    line = _stderr_line(marsflap("ns", "show", str(case)), status=1)
    assert line.endswith(f"its run (PID {dead.pid}) is gone (stale PID))")
    return [line[:-1]], {"CASE": case}              # the state inside '(...)' of 'holds no finished results'


def _row_wall_time(tmp_path):
    case = _written_case(tmp_path)
    return [_stderr_line(marsflap("ns", "run", str(case), "--wall-time-limit", "nan"))], {}


#: first cell of a row -> its runner: (tmp_path) -> (the texts its second cell's spans document, paths)
ROW_RUNNERS = {
    "`marsflap ns write …` without foamlib": _row_foamlib,
    'problem script: `prob.set_val("aspect_ratio", 0.0)` on `HoverVehicle`':
        lambda tmp_path: (_problem_script_error(aspect_ratio=0.0), {}),
    'problem script: `prob.set_val("mass", 1e-320)`': lambda tmp_path: (_problem_script_error(mass=1e-320), {}),
    "`size_design(0.01, aspect_ratio=0.0)`": lambda tmp_path: (_size_design_error(0.01, aspect_ratio=0.0), {}),
    "`size_design(0.01, altitude=1000.0)` (mars-paper)":
        lambda tmp_path: (_size_design_error(0.01, altitude=1000.0), {}),
    "a mission with no fixed point (`marsflap mission --payload 5g --flight-time 600min`)":
        lambda tmp_path: ([_stderr_line(marsflap("mission", "--payload", "5g", "--flight-time", "600min"))], {}),
    "a model directory whose `CL.npz` was edited (`--surrogate DIR`)": _row_model_file(_edit_weights),
    "a truncated or non-zip `CL.npz`": _row_model_file(
        lambda m: (m / "CL.npz").write_bytes((m / "CL.npz").read_bytes()[:100])),
    "a cut `CL.json`": _row_model_file(lambda m: (m / "CL.json").write_text((m / "CL.json").read_text()[:50])),
    "a manifest without `weights_hash` / `k_convention`": _row_manifests,
    "a ⟨CL⟩-only model (`marsflap size --surrogate navier-stokes-first-two-periods`)": _row_cl_only,
    "`ns write DIR` into a non-empty directory that is not a marsflap case": _row_foreign_directory,
    "a second `ns run` on a case being run": _row_busy,
    "a case whose runner died (`ns show`)": _row_stale_pid,
    "`ns run --wall-time-limit nan`": _row_wall_time,
}

#: rows that need a running or finished OpenFOAM solve: the test that makes the situation and checks
#: the documented message (it needs OpenFOAM: skipped on a machine without it, run under CI)
ROW_TESTS = {
    "SIGTERM / Ctrl-C to `ns run`": ("cfd/test_robustness.py", "test_signal_stops_pimplefoam_and_marks_interrupted"),
    "an edited results file or deleted force history": ("cfd/test_robustness.py", "test_edited_results_file_is_stale"),
}


def test_every_row_of_the_readme_bad_input_table_is_run():
    generic = {command for command, _ in _readme_cli_rows()}
    for first, spans, _ in _readme_table():
        command = first[1:].split("`", 1)[0] if first.startswith("`marsflap ") else None
        covered = (command in generic) + (first in ROW_RUNNERS) + (first in ROW_TESTS)
        assert covered == 1, (first, covered)
    assert set(ROW_RUNNERS) | set(ROW_TESTS) <= {first for first, _, _ in _readme_table()}


@pytest.mark.parametrize("first", list(ROW_RUNNERS))
def test_readme_bad_input_row(first, tmp_path, monkeypatch):
    monkeypatch.setenv("OPENMDAO_REPORTS", "0")
    monkeypatch.chdir(tmp_path)
    spans = next(s for f, s, _ in _readme_table() if f == first)
    produced, paths = ROW_RUNNERS[first](tmp_path)
    if first.startswith("a ⟨CL⟩-only"):
        spans = [" ".join(spans[0].split())]
    if first.startswith("a case whose runner died"):     # `ns run` (reruns it): needs OpenFOAM,
        spans = spans[:1]                                # test_stale_pid_is_detected_and_its_orphan_stopped
    if first.startswith("a manifest without"):
        spans = [spans[0], spans[1].replace("…", "… DIR/CL.json:", 1)]
    assert len(produced) == len(spans), (spans, produced)
    for documented, text in zip(spans, produced):
        _assert_documented(documented, text, **paths)


@pytest.mark.parametrize("first", list(ROW_TESTS))
def test_readme_bad_input_rows_that_need_openfoam_have_their_test(first):
    import re
    path, name = ROW_TESTS[first]
    source = (Path(__file__).parent / path).read_text()
    assert re.search(rf"^def {name}\(", source, re.M), (path, name)


# ------------------------------------------------------------------------------------------------
# rough edges a new user met (issue 21), each the way a user meets it: the terminal program
# ------------------------------------------------------------------------------------------------
def _python_m_marsflap(*args):
    return subprocess.run([sys.executable, "-m", "marsflap", *args], capture_output=True, text=True,
                          env=_env(), timeout=300)


def test_python_m_marsflap_runs_the_command_line():
    proc = _python_m_marsflap("size", "--mass", "0.1kg", "--json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["mass_kg"] == 0.1


def test_nan_input_names_nan_and_the_allowed_range():
    line = assert_one_line_error(marsflap("size", "--aspect-ratio", "nan"))
    assert line == ("marsflap size: error: aspect_ratio must be finite; got nan at node 0; "
                    "the allowed range is (0, 20]")


def test_ns_show_of_a_directory_that_is_not_a_case_says_so(tmp_path):
    line = assert_one_line_error(_python_m_marsflap("ns", "show", str(tmp_path)))
    assert line == (f"marsflap ns: error: {tmp_path} is not a marsflap case (no marsflap_case.json); "
                    "write it first (marsflap ns write or write_case)")


def test_help_names_the_models_and_the_domain_check_and_is_plain_text():
    from marsflap.surrogate.registry import DEFAULT_MODEL, MODELS
    size_help = " ".join(_python_m_marsflap("size", "--help").stdout.split())
    for name in MODELS:
        assert name in size_help
    assert f"default {DEFAULT_MODEL}" in size_help
    assert "--domain-check {raise,warn,ignore} a design whose converged (AR, k, Re) lies outside" in size_help
    ns_help = _python_m_marsflap("ns", "--help")
    assert ns_help.returncode == 0 and "Navier-Stokes verification with OpenFOAM" in ns_help.stdout
    assert "``" not in ns_help.stdout and ":mod:" not in ns_help.stdout


def test_domain_hint_names_the_flag():
    line = assert_one_line_error(marsflap("size", "--mass", "1kg", "--aspect-ratio", "9"))
    assert line.endswith("Use --domain-check warn to accept extrapolation.")
    assert "domain_check=" not in line


def test_truncated_power_coefficient_file_is_found_when_the_model_is_loaded(tmp_path):
    """The default power model (eq. 16-18) takes the moments from the phase networks and never reads
    CP_aero_flap.npz; a damaged one must still be reported, naming the file, not at some later use."""
    model = tmp_path / "model"
    shutil.copytree(QS_MODEL, model)
    (model / "CP_aero_flap.npz").write_bytes((model / "CP_aero_flap.npz").read_bytes()[:100])
    line = assert_one_line_error(marsflap("size", "--surrogate", str(model)))
    assert line == (f"marsflap size: error: {model}/CP_aero_flap.npz: model weights are corrupt or truncated "
                    "(not an npz/zip archive); restore or retrain the model")


def test_readme_says_how_to_reach_the_command_after_make_size():
    text = README.read_text()
    intro = text.split("## What it does", 1)[0]
    assert ".venv/bin/marsflap" in intro and "source .venv/bin/activate" in intro


def test_sizing_option_names_the_current_default_model():
    from marsflap.groups.hover_sizing import HoverSizing
    from marsflap.surrogate.registry import DEFAULT_MODEL
    desc = HoverSizing().options._dict["surrogate"]["desc"]
    assert f"{DEFAULT_MODEL!r} by default" in desc and "'navier-stokes', the default" not in desc
