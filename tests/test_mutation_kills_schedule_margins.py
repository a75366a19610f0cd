"""Tests written to kill surviving mutants of ``flexlv.autopilot.schedule``'s margin schedule (issue 16).

See docs/mutation.md and docs/mutation/schedule.md.

``MarginSchedule``, ``margin_schedule``, ``first_failure`` and ``MarginFailure``; the scheduled autopilot's own
survivors are in ``tests/test_mutation_kills_schedule.py``.

Two kinds of input, both small enough to write the expected answers out here:

* a hand-made schedule of five frozen times whose margin reports are built field by field (values chosen in the
  test: targets met exactly at the boundary, missed by the rigid loop and by gain- and phase-stabilised bending
  modes, unstable times, an infinite and a NaN margin, fewer modes at some times).  Its table, text, bending
  arrays, first failure and JSON are checked against the documented contracts: the first failure found by
  scanning the hand-made table, the text table parsed back by column positions, the JSON checked to be strict
  JSON carrying the same values;
* :func:`margin_schedule` on hand-built pitch plants (rigid pitch plus one bending mode), checked against a
  direct :func:`flexlv.autopilot.margins` call on the plant at each time (the function's contract), with the
  calls to ``margins`` counted for the reuse of an unchanged plant and design.
"""

import importlib
import json
from dataclasses import asdict

import numpy as np
import pytest

from flexlv import FlexlvError
from flexlv.autopilot.actuator import Actuator
from flexlv.autopilot.design import Autopilot, DesignTargets
from flexlv.autopilot.margins import (
    BendingModeMargin,
    LoopMargins,
    MarginReport,
    margins,
)
from flexlv.pitch_plant import PitchPlant
from flexlv.plant import ModalPlant

# the module, not the function of the same name that flexlv.autopilot exports
S = importlib.import_module("flexlv.autopilot.schedule")

TG = DesignTargets()     # gain 6 dB, phase 30 deg, delay 0.1 s, bending gain 12 dB, bending phase 30 deg
NAN, INF = float("nan"), float("inf")


# --------------------------------------------------------------------------------------- hand-made schedule
def _lm(gm, pm, dm, wc=1.0):
    return LoopMargins(gm, pm, dm, wc)


def _g(f, loop_gain_db, ok):
    return BendingModeMargin(f, f"b{f:g}", "gain", loop_gain_db, None, ok)


def _p(f, loop_gain_db, pm, ok):
    return BendingModeMargin(f, f"b{f:g}", "phase", loop_gain_db, pm, ok)


def _rep(full, modes, stable, max_re, met):
    return MarginReport(full, full, tuple(modes), stable, max_re, met, TG)


TIMES = np.array([0.0, 10.0, 20.0, 30.0, 40.0])
MU = np.array([2.0, 1.0e4, 2.5e4, 3.0, 4.0])
REPORTS = (
    # 0 s: every target met, four modes (one more than the tables show by default)
    _rep(_lm(12.3456, 45.0, 0.25), [_g(5.0, -20.0, True), _p(9.0, 3.0, 60.0, True), _g(14.0, -30.0, True),
                                    _g(20.0, -40.0, True)], True, -0.2, True),
    # 10 s: every margin exactly at its target (met: the targets are minimums), two modes
    _rep(_lm(6.0, 30.0, 0.1), [_g(6.0, -12.0, True), _p(10.0, 2.0, 30.0, True)], True, -0.1, True),
    # 20 s: the first failure: rigid phase margin, mode 1 (gain-stabilised) and mode 2 (phase-stabilised)
    _rep(_lm(INF, 25.0, 0.2), [_g(7.0, -8.0, False), _p(11.0, 1.0, 20.0, False)], True, -0.05, False),
    # 30 s: the first unstable time; no gain margin at all (-inf), a NaN delay margin
    _rep(_lm(-INF, 40.0, NAN), [_p(8.0, 5.0, 35.0, True)], False, 0.3, False),
    # 40 s: unstable again, no bending mode reported
    _rep(_lm(3.0, 10.0, 0.05), [], False, 0.5, False),
)
# the criteria missed at each time, written out from the values above and DesignTargets' defaults
MISSED = [
    [],
    [],
    [("phase_margin_deg", 25.0, 30.0), ("bending1_gain_margin_db", 8.0, 12.0),
     ("bending2_phase_margin_deg", 20.0, 30.0)],
    [("stable", 0.3, 0.0), ("gain_margin_db", -INF, 6.0), ("delay_margin_s", NAN, 0.1)],
    [("stable", 0.5, 0.0), ("gain_margin_db", 3.0, 6.0), ("phase_margin_deg", 10.0, 30.0),
     ("delay_margin_s", 0.05, 0.1)],
]


def _schedule(idx, label="hand"):
    idx = list(idx)
    return S.MarginSchedule(times_s=TIMES[idx].copy(), reports=tuple(REPORTS[i] for i in idx), label=label,
                            targets=TG, mu=MU[idx].copy(), gains=-1.0 / MU[idx])


def _same(a, b):
    """Equal tuples of (name, value, target), NaN equal to NaN."""
    return len(a) == len(b) and all(
        x[0] == y[0] and (x[1] == y[1] or (np.isnan(x[1]) and np.isnan(y[1]))) and x[2] == y[2]
        for x, y in zip(a, b))


def _plain_json(x):
    """The JSON convention of the package: NaN -> null, +-inf -> "inf"/"-inf", tuples -> lists."""
    if isinstance(x, dict):
        return {k: _plain_json(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain_json(v) for v in x]
    if isinstance(x, float) and not np.isfinite(x):
        return None if np.isnan(x) else ("inf" if x > 0 else "-inf")
    return x


def test_first_failure_is_the_first_time_missing_a_target_found_by_scanning_the_table():
    ms = _schedule(range(5))
    # by hand: 0 s and 10 s meet every target (10 s exactly at the targets), 20 s is the first miss,
    # 30 s the first right-half-plane pole
    f = S.first_failure(ms)
    assert isinstance(f, S.MarginFailure) and f == ms.failure()
    assert (f.time_s, f.time_index, f.first_unstable_s) == (20.0, 2, 30.0)
    assert type(f.time_s) is float and type(f.time_index) is int and type(f.first_unstable_s) is float
    assert type(f.criteria) is tuple and _same(f.criteria, MISSED[2])
    # a failure with no unstable time: first_unstable_s is None
    f3 = S.first_failure(_schedule([0, 1, 2]))
    assert (f3.time_s, f3.time_index, f3.first_unstable_s) == (20.0, 2, None)
    # a failure that is an instability: the stability criterion first, with the largest pole real part
    fu = S.first_failure(_schedule([3, 4, 0]))
    assert (fu.time_s, fu.time_index, fu.first_unstable_s) == (30.0, 0, 30.0)
    assert _same(fu.criteria, MISSED[3])
    assert S.first_failure(_schedule([4])).criteria == tuple(MISSED[4])
    # every target met at every time (including exactly at the targets): no failure
    assert S.first_failure(_schedule([0, 1, 1, 0])) is None and _schedule([1]).failure() is None


def test_failure_json_is_the_documented_record():
    f = S.first_failure(_schedule(range(5)))
    assert f.to_json() == {"time_s": 20.0, "time_index": 2, "first_unstable_s": 30.0, "criteria": [
        {"name": "phase_margin_deg", "value": 25.0, "target": 30.0},
        {"name": "bending1_gain_margin_db", "value": 8.0, "target": 12.0},
        {"name": "bending2_phase_margin_deg", "value": 20.0, "target": 30.0}]}
    js = S.first_failure(_schedule([3, 4])).to_json()
    assert js == {"time_s": 30.0, "time_index": 0, "first_unstable_s": 30.0, "criteria": [
        {"name": "stable", "value": 0.3, "target": 0.0},
        {"name": "gain_margin_db", "value": "-inf", "target": 6.0},
        {"name": "delay_margin_s", "value": None, "target": 0.1}]}
    json.dumps(js, allow_nan=False)     # strict JSON


def test_rows_follow_the_documented_table():
    ms = _schedule(range(5))
    rows = ms.rows()
    assert len(rows) == 5
    r0 = rows[0]
    # the default shows three bending modes of the four reported at 0 s
    assert "b4" not in r0 and "b4_hz" not in r0 and "b4" in ms.rows(4)[0]
    assert list(r0) == ["t_s", "mu", "gain_margin_db", "phase_margin_deg", "delay_margin_s", "b1_hz", "b1",
                        "b2_hz", "b2", "b3_hz", "b3", "stable", "targets_met", "missed"]
    assert (r0["t_s"], r0["mu"], r0["gain_margin_db"], r0["phase_margin_deg"], r0["delay_margin_s"]) == \
        (0.0, 2.0, 12.3456, 45.0, 0.25)
    # per mode: frequency, and "G <gain margin> dB" / "P <phase margin> deg" as documented
    assert (r0["b1_hz"], r0["b1"], r0["b2_hz"], r0["b2"], r0["b3_hz"], r0["b3"]) == \
        (5.0, "G 20.0 dB", 9.0, "P 60 deg", 14.0, "G 30.0 dB")
    assert [set(r) >= {"b1", "b2"} and "b3" not in r for r in rows[1:3]] == [True, True]
    assert (rows[3]["b1"], "b1" in rows[4], rows[2]["b1"], rows[2]["b2"]) == ("P 35 deg", False, "G 8.0 dB",
                                                                              "P 20 deg")
    for r, rep, miss in zip(rows, REPORTS, MISSED):
        assert r["stable"] is rep.closed_loop_stable and r["targets_met"] is rep.targets_met
        assert r["missed"] == ", ".join(n for n, _, _ in miss)
    assert rows[2]["missed"] == "phase_margin_deg, bending1_gain_margin_db, bending2_phase_margin_deg"
    assert rows[3]["missed"] == "stable, gain_margin_db, delay_margin_s"
    assert ms.rows(1)[1] == {k: v for k, v in rows[1].items() if not k.startswith("b2")}


def _parse_table(text):
    """The aligned table read back by column positions: (label, keys, cells); checks the alignment on the way."""
    label, *lines = text.split("\n")
    header = lines[0]
    assert len({len(s) for s in lines}) == 1, "every line of the table has the same width"
    keys = header.split()
    spans, start = [], 0
    for key in keys:
        end = header.index(key, start) + len(key)       # right-aligned: a key ends where its column ends
        assert header[start:end].strip() == key
        spans.append((start, end))
        assert header[end:end + 2].strip() == ""
        start = end + 2
    assert spans[-1][1] == len(header)
    cells = []
    for line in lines[1:]:
        row = []
        for s, e in spans:
            c = line[s:e]
            assert line[e:e + 2] in ("", "  ")          # columns separated by two blanks
            assert not c.strip() or c[-1] != " ", f"cell {c!r} right-aligned"
            row.append(c.strip())
        cells.append(dict(zip(keys, row)))
    return label, keys, cells


def test_text_table_parses_back_to_the_rows():
    ms = _schedule(range(5), label="scheduled design")
    label, keys, cells = _parse_table(ms.text())
    assert label == "scheduled design" and keys == list(ms.rows()[0])
    assert "b4" not in keys and _parse_table(ms.text(4))[1][-4:-3] == ["b4"]
    rows = ms.rows()
    for c, r in zip(cells, rows):
        for k in keys:
            v = r.get(k, "")
            if isinstance(v, bool):
                assert c[k] == ("yes" if v else "NO")
            elif isinstance(v, float) and np.isfinite(v):
                assert float(c[k]) == pytest.approx(v, rel=5e-4)     # four significant digits
            elif isinstance(v, float):
                assert c[k] == {INF: "inf", -INF: "-inf"}.get(v, "nan")
            else:
                assert c[k] == v                          # strings as they are, a missing mode blank
    # the number format (4 significant digits; from 1e4 up, exponent form with its digits kept for a
    # fixed width): regression pin of the table's layout
    assert (cells[0]["gain_margin_db"], cells[0]["delay_margin_s"], cells[1]["mu"], cells[2]["mu"]) == \
        ("12.35", "0.25", "1.000e+04", "2.500e+04")
    assert (cells[2]["gain_margin_db"], cells[2]["b3"], cells[4]["b1_hz"]) == ("inf", "", "")
    assert (cells[0]["stable"], cells[3]["stable"], cells[2]["targets_met"]) == ("yes", "NO", "NO")
    assert cells[4]["missed"] == "stable, gain_margin_db, phase_margin_deg, delay_margin_s"
    one = _parse_table(_schedule([0]).text(1))   # one row; a header wider than its cells
    assert one[1] == ["t_s", "mu", "gain_margin_db", "phase_margin_deg", "delay_margin_s", "b1_hz", "b1",
                      "stable", "targets_met", "missed"]
    assert one[2] == [{"t_s": "0", "mu": "2", "gain_margin_db": "12.35", "phase_margin_deg": "45",
                       "delay_margin_s": "0.25", "b1_hz": "5", "b1": "G 20.0 dB", "stable": "yes",
                       "targets_met": "yes", "missed": ""}]


def test_bending_arrays_per_mode_and_time():
    ms = _schedule(range(5))
    assert ms.n_bending == 4
    n = NAN
    expected = {
        "freq_hz": [[5, 9, 14, 20], [6, 10, n, n], [7, 11, n, n], [8, n, n, n], [n, n, n, n]],
        "loop_gain_db": [[-20, 3, -30, -40], [-12, 2, n, n], [-8, 1, n, n], [5, n, n, n], [n, n, n, n]],
        "gain_margin_db": [[20, -3, 30, 40], [12, -2, n, n], [8, -1, n, n], [-5, n, n, n], [n, n, n, n]],
        "phase_margin_deg": [[n, 60, n, n], [n, 30, n, n], [n, 20, n, n], [35, n, n, n], [n, n, n, n]],
        "phase": [[0, 1, 0, 0], [0, 1, n, n], [0, 1, n, n], [1, n, n, n], [n, n, n, n]],
    }
    for q, e in expected.items():
        got = ms.bending(q)
        assert got.dtype == np.float64 and got.shape == (5, 4), q
        np.testing.assert_array_equal(got, np.array(e, dtype=float), err_msg=q)
    with pytest.raises(FlexlvError, match="unknown bending quantity 'damping'"):
        ms.bending("damping")


def test_json_is_strict_and_carries_the_table_the_reports_and_the_failure():
    ms = _schedule(range(5), label="fixed at 0 s")
    js = ms.to_json()
    assert set(js) == {"label", "times_s", "mu", "gains", "targets", "rows", "reports", "failure"}
    back = json.loads(json.dumps(js, allow_nan=False))      # plain, strict JSON
    assert back == js
    assert js["label"] == "fixed at 0 s" and js["times_s"] == TIMES.tolist() and js["mu"] == MU.tolist()
    assert js["gains"] == (-1.0 / MU).tolist()
    assert js["targets"] == {k: float(v) for k, v in asdict(TG).items()}
    assert js["rows"] == [_plain_json(r) for r in ms.rows(4)]
    assert js["rows"][3]["delay_margin_s"] is None and js["rows"][2]["gain_margin_db"] == "inf"
    assert js["reports"] == [_plain_json(r.to_json()) for r in REPORTS]
    assert js["failure"] == S.first_failure(ms).to_json() and js["failure"]["time_s"] == 20.0
    assert _schedule([0, 1]).to_json()["failure"] is None


def test_plot_draws_every_design_into_the_given_axes():
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 3)
    try:
        a, b = _schedule([0, 1, 2], label="scheduled"), _schedule([0, 2, 3], label="fixed")
        h = a.plot(axes=axes.ravel(), others=(b,))
        assert h.figure is fig and tuple(h.axes) == tuple(axes.ravel())
        for lab, ms in (("scheduled", a), ("fixed", b)):
            (line,) = h.lines[f"{lab} gain_margin"]
            np.testing.assert_array_equal(line.get_xdata(), ms.times_s)
            y = ms.gain_margin_db
            np.testing.assert_array_equal(line.get_ydata(), np.where(np.isfinite(y), y, np.nan))
    finally:
        plt.close(fig)


# ----------------------------------------------------------------------------- margin_schedule on real plants
W_MODES = (30.0, 40.0)      # bending frequencies of the two plants (rad/s)


def _plant(w, res) -> PitchPlant:
    """Rigid pitch (residue -mu, mu = 2) and one bending mode at ``w`` rad/s (damping coefficient 0.01 w)."""
    modal = ModalPlant(np.r_[0.0, w], np.r_[0.0, 0.01 * w], np.r_[-2.0, res].reshape(-1, 1), np.ones((3, 2)),
                       np.array([0, 1, 2]), 1, ("delta",), ("theta_s", "q_s", "accel"), ("rigid", f"bend {w:g}"),
                       "hand")
    return PitchPlant(modal, 0.0, 2.0, 0.0, 0.0)


ACT = Actuator(bandwidth_rad_s=50.0, damping=0.7, delay_s=0.02)
P1, P2 = _plant(W_MODES[0], 0.5), _plant(W_MODES[1], 0.8)
A1, A2 = Autopilot(2.25, 2.1, -0.5, (), ACT), Autopilot(2.0, 2.0, -0.5, (), ACT)
# phase-margin target between the two designs' rigid phase margins (observed 58.8 and 59.5 deg): the targets
# change the verdict, so a report made with the default targets differs
TG_STRICT = DesignTargets(phase_margin_deg=59.0)


@pytest.fixture(scope="module")
def direct():
    """margins() called directly on each (plant, design) pair: the contract margin_schedule must keep."""
    return {(i, j): margins(p, a, TG_STRICT) for i, p in enumerate((P1, P2)) for j, a in enumerate((A1, A2))}


_MEMO: dict = {}


@pytest.fixture()
def calls(monkeypatch):
    """Counts the margins() calls made by margin_schedule (each distinct call on the default grid computed once)."""
    seen = []

    def counted(p, ap, targets=None, omega=None):
        seen.append((p, ap))
        if omega is not None:
            return margins(p, ap, targets, omega=omega)
        key = (id(p), id(ap), targets)     # margins is a pure function of these (plants and designs are frozen)
        if key not in _MEMO:
            _MEMO[key] = margins(p, ap, targets)
        return _MEMO[key]
    monkeypatch.setattr(S, "margins", counted)
    return seen


def test_fixed_design_reuses_the_report_of_an_unchanged_plant(direct, calls):
    ms = S.margin_schedule([P1, P1, P2], A1, [0, 10, 20], TG_STRICT)
    assert ms.label == "fixed" and ms.n_times == 3 and len(ms.reports) == 3
    assert ms.times_s.dtype == np.float64 and ms.times_s.tolist() == [0.0, 10.0, 20.0]   # integer times given
    assert ms.targets is TG_STRICT and all(r.targets is TG_STRICT for r in ms.reports)
    assert [r.to_json() for r in ms.reports] == [direct[0, 0].to_json()] * 2 + [direct[1, 0].to_json()]
    assert [r.targets_met for r in ms.reports] == [False, False, False]   # 58.8 deg < 59 deg
    # an unchanged vehicle and design: the same report, computed once
    assert ms.reports[1] is ms.reports[0] and calls == [(P1, A1), (P2, A1)]
    assert ms.gains.tolist() == [-0.5] * 3 and ms.mu.tolist() == [2.0] * 3
    assert S.margin_schedule([P1], A1, [0.0], label="held").label == "held"


def test_scheduled_designs_are_evaluated_pair_by_pair(direct, calls):
    ms = S.margin_schedule([P1, P1, P2], [A1, A2, A2], [0.0, 10.0, 20.0], TG_STRICT)
    assert ms.label == "scheduled"
    # a new design on the same plant, then a new plant with the same design: both recomputed
    assert [r.to_json() for r in ms.reports] == [direct[0, 0].to_json(), direct[0, 1].to_json(),
                                                 direct[1, 1].to_json()]
    assert [r.targets_met for r in ms.reports] == [False, True, True]
    assert calls == [(P1, A1), (P1, A2), (P2, A2)]
    sa = S.ScheduledAutopilot(times_s=np.array([0.0, 10.0, 20.0]), autopilots=(A1, A1, A2), mu=np.full(3, 2.0),
                              first_bending_hz=np.full(3, 5.0), notch_track=None, notch_source=("plant",) * 3,
                              switch_times_s=(), filter_kind="custom")
    calls.clear()
    ms2 = S.margin_schedule([P1, P1, P1], sa, [0.0, 10.0, 20.0], label="sched")
    assert ms2.label == "sched" and ms2.targets == DesignTargets() and calls == [(P1, A1), (P1, A2)]
    assert ms2.reports[2].to_json() == margins(P1, A2).to_json() and ms2.reports[2].targets == DesignTargets()
    assert S.margin_schedule([P1], sa.autopilots[:1], [0.0]).label == "scheduled"
    assert S.margin_schedule([P1], sa.autopilots[:1], [0.0], label="").label == "scheduled"
    calls.clear()
    assert S.margin_schedule([P1], S.ScheduledAutopilot(
        times_s=np.zeros(1), autopilots=(A1,), mu=np.full(1, 2.0), first_bending_hz=np.full(1, 5.0),
        notch_track=None, notch_source=("plant",), switch_times_s=(), filter_kind="custom"), [0.0]).label == \
        "scheduled"


def test_omega_is_built_for_each_plant_and_used(direct, calls):
    seen = []

    def grid(p):
        # a coarse grid that misses the bending peaks (5 points across each mode's band, none at the mode)
        seen.append(p)
        w = p.modal.freq_rad[1]
        return np.unique(np.r_[np.logspace(-2, 3, 300), np.linspace(w - 1.9, w + 1.9, 4)])

    ms = S.margin_schedule([P1, P2], A1, [0.0, 5.0], TG_STRICT, omega=grid)
    assert seen == [P1, P2]
    for i, (p, r) in enumerate(zip((P1, P2), ms.reports)):
        ref = margins(p, A1, TG_STRICT, omega=grid(p))
        assert r.to_json() == ref.to_json()
        # the grid matters: the bending peak read on it is lower than on margins' own grid (observed: 1.2 and
        # 9.5 dB lower)
        assert r.modes[0].loop_gain_db < direct[i, 0].modes[0].loop_gain_db - 0.1
