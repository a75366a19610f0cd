"""The flexlv command: formats, exit codes and errors."""

import json
import subprocess
import sys

import pytest

from flexlv.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_modes_json_is_the_documented_shape(capsys):
    code, out, _ = run(capsys, "modes", "-n", "5", "--format", "json")
    assert code == 0
    data = json.loads(out)
    assert data["method"] == "fem" and data["dofs"] == 256
    assert len(data["frequencies_hz"]) == 5 and data["frequencies_hz"][3] == pytest.approx(6.2575, abs=1e-3)


def test_modes_all_methods_json_list(capsys):
    code, out, _ = run(capsys, "modes", "--method", "all", "-n", "30", "--format", "json")
    data = json.loads(out)
    assert [d["method"] for d in data] == ["fem", "free-interface", "fixed-interface", "double-compatible"]
    assert [d["dofs"] for d in data] == [256, 68, 80, 76]


def test_modes_table_and_csv(capsys):
    code, out, _ = run(capsys, "modes", "--method", "fem,double-compatible", "-n", "6")
    assert code == 0 and "double-compatible ratio" in out and "6.2575111" in out
    code, out, _ = run(capsys, "modes", "-n", "4", "--format", "csv")
    lines = out.strip().splitlines()
    assert lines[0] == "mode,fem (Hz)" and len(lines) == 5


def test_modes_keep_option(capsys):
    code, out, _ = run(capsys, "modes", "--method", "double-compatible", "--keep", "core=30,booster1=8,booster3=8",
                       "-n", "4", "--format", "json")
    assert json.loads(out)["dofs"] == 46


@pytest.mark.parametrize("argv,msg", [
    (("modes", "-n", "300"), "only 256 DoFs"),
    (("modes", "--method", "guyan"), "unknown method 'guyan'"),
    (("modes", "--keep", "core=x"), "must be an integer"),
    (("modes", "--vehicle", "/nonexistent.toml"), "cannot read vehicle file /nonexistent.toml"),
    (("modes", "--method", "double-compatible", "--keep", "core=170"), "has only 168 DoFs"),
])
def test_bad_input_exits_2_with_one_line(capsys, argv, msg):
    code, out, err = run(capsys, *argv)
    assert code == 2 and msg in err and err.startswith("flexlv: error:") and "Traceback" not in err


def test_unknown_format_is_an_argparse_error(capsys):
    with pytest.raises(SystemExit) as info:
        main(["modes", "--format", "xml"])
    assert info.value.code == 2
    assert "invalid choice: 'xml'" in capsys.readouterr().err


def test_console_script_help_and_version():
    r = subprocess.run([sys.executable, "-m", "flexlv", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "modes" in r.stdout
    r = subprocess.run([sys.executable, "-m", "flexlv", "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.startswith("flexlv ")


def test_plot_writes_png(tmp_path, capsys):
    out = tmp_path / "fig3.png"
    code, stdout, _ = run(capsys, "plot", "frequency-ratio", "--out", str(out))
    assert code == 0 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bode_writes_png_and_csv_and_prints_errors(tmp_path, capsys):
    out = tmp_path / "fig4.png"
    code, stdout, _ = run(capsys, "bode", "--n-freq", "300", "--no-hinf", "--output", "w_cg", "--out", str(out))
    assert code == 0 and out.exists()
    csv_lines = out.with_suffix(".csv").read_text().splitlines()
    assert csv_lines[0].startswith("frequency_hz,fem_magnitude,fem_phase_deg,free-interface_magnitude")
    assert len(csv_lines) == 301
    assert "double-compatible" in stdout and "peak-normalised error" in stdout


def test_bode_json(tmp_path, capsys):
    code, stdout, _ = run(capsys, "bode", "--methods", "fem,double-compatible", "--n-freq", "100",
                          "--out", str(tmp_path / "b.png"), "--format", "json")
    data = json.loads(stdout)
    assert data["errors"][0]["method"] == "double-compatible" and data["errors"][0]["hinf_rel"] < 1e-3


@pytest.mark.parametrize("argv,msg", [
    (("bode", "--fmin", "10", "--fmax", "5"), "fmin (10 Hz) must be below fmax (5 Hz)"),
    (("bode", "--damping", "-0.1"), "--damping must be >= 0"),
    (("bode", "--input", "F9_lat"), "unknown input 'F9_lat'; valid inputs:"),
    (("bode", "--output", "w_z80"), "z = 80 m is outside"),
    (("poles", "--damping", "-1"), "--damping must be >= 0"),
    (("poles", "--outputs", "q_nose"), "unknown output 'q_nose'"),
])
def test_bode_and_poles_bad_input(capsys, tmp_path, argv, msg):
    code, _, err = run(capsys, *argv, "--out", str(tmp_path / "x.png")) if argv[0] == "bode" else run(capsys, *argv)
    assert code == 2 and msg in err


def test_poles_json(capsys):
    code, out, _ = run(capsys, "poles", "--method", "double-compatible", "--damping", "0.01", "--flexible",
                       "--inputs", "delta", "--outputs", "w_nose", "-n", "3", "--format", "json")
    data = json.loads(out)
    m = data["modes"][0]
    assert m["natural_freq_hz"] == pytest.approx(6.2575, abs=1e-3) and m["damping_ratio"] == pytest.approx(0.01)
    wn = 2 * 3.141592653589793 * m["natural_freq_hz"]
    assert m["pole"][0] == pytest.approx(-0.01 * wn) and data["dc_gain"]["outputs"] == ["w_nose"]
