"""Every option of every command in the README's table with 0, -1, NaN, "" and a huge value (issue 11).

Each run must return 0, 1 or 2 without raising, never print a traceback, and a refusal (2) is exactly one line
starting ``flexlv: error:``.  The options are read from the parser itself, so a new option is swept too.
"""

import argparse

import pytest

from flexlv.cli import build_parser, main
from test_output_safety import TINY_TOML

COMMANDS = ["reproduce", "modes", "convergence", "plot", "bode", "poles", "trajectory", "response", "margins",
            "attitude", "flight", "maxq"]
VALUES = ["0", "-1", "nan", "", "1e9"]
HUGE_INT = str(10**6)
# --refine 1000000 is swept too: the refined vehicle is refused by its element cap before any assembly
# flight and maxq write their folders through the same output_folder code that every other command's --out sweep
# exercises; running their whole studies four more times each (about 6 s apiece) would test nothing new.  The ""
# value (refused before any work) is still swept for them.
SKIP: set = {(c, "--out", v) for c in ("flight", "maxq") for v in ("0", "-1", "nan", "1e9")}


def base_args(cmd, tiny):
    """Cheap defaults for the options not being swept (tiny vehicle, FEM where a method is chosen)."""
    if cmd in ("flight", "maxq"):  # the shipped flight vehicle: the tiny one has no propellant or aerodynamics
        return {"--step": "70", "--no-responses": None} if cmd == "flight" else {}
    a = {"--vehicle": tiny}
    if cmd == "reproduce":
        a["--no-hinf"] = None
    if cmd in ("bode",):
        a.update({"--methods": "fem,double-compatible", "--n-freq": "50", "--no-hinf": None, "--out": "b.png"})
    if cmd == "response":
        a.update({"--methods": "fem"})
    if cmd in ("margins", "attitude", "poles"):
        a["--method"] = "fem"
    if cmd in ("modes", "convergence", "plot"):
        a["-n"] = "5"
    return a


def options(cmd):
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)).choices[cmd]
    for act in sub._actions:
        if act.option_strings and act.nargs != 0 and "--help" not in act.option_strings:
            yield act.option_strings[-1], act.type is int


CASES = [(cmd, opt, (HUGE_INT if is_int and v == "1e9" else v))
         for cmd in COMMANDS for opt, is_int in options(cmd) for v in VALUES]
CASES = [c for c in CASES if ("*",) + c[1:] not in SKIP and c not in SKIP]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    p = tmp_path_factory.mktemp("tiny") / "tiny.toml"
    p.write_text(TINY_TOML)
    return str(p)


@pytest.mark.parametrize("cmd,opt,value", CASES, ids=[f"{c}{o}={v!r}" for c, o, v in CASES])
def test_option_value(cmd, opt, value, tiny, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # relative outputs ("0", "nan", ...) land in tmp
    if cmd == "attitude":  # one robustness case instead of 27 (the full box is test_cli's attitude test)
        import functools
        import flexlv.studies.attitude as amod
        monkeypatch.setattr(amod, "robustness_sweep", functools.partial(
            amod.robustness_sweep, freq_scales=(1.0,), dampings=(0.005,), effectiveness=(1.0,)))
        if opt == "--out":  # the folder logic is swept; the six figures are test_cli's
            monkeypatch.setattr(amod.AttitudeStudy, "figures", lambda self: {})
    if cmd == "maxq":  # a short gust sweep and turbulence record (the full study: test_cli_flight, the report)
        import functools
        import flexlv.studies.maxq as mmod
        monkeypatch.setattr(mmod, "maxq_study", functools.partial(
            mmod.maxq_study, gust_lengths_m=[300.0, 3000.0, 30000.0], dryden_duration_s=4.0, relief_ratios=(0.0,)))
    args = base_args(cmd, tiny)
    if cmd == "reproduce" and opt == "--out":  # the folder logic is swept; the build is test_report's
        import flexlv.report as rmod
        monkeypatch.setattr(rmod, "_build", lambda v, f, say, hinf, *flight: f.joinpath("report.md").write_text("x"))
    args.pop(opt, None)
    if opt == "--keep" and args.get("--method") == "fem":
        args["--method"] = "double-compatible"
    argv = [cmd] + (["frequency-ratio"] if cmd == "plot" else [])
    for k, v in args.items():
        argv += [k] if v is None else [k, v]
    argv += [opt, value]
    code = main(argv)
    out, err = capsys.readouterr()
    assert code in (0, 1, 2), (argv, code, err)
    assert "Traceback" not in err and "Traceback" not in out
    if code == 2:
        assert err.count("\n") == 1 and err.startswith("flexlv: error:"), (argv, err)
