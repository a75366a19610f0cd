"""The figure functions follow python-control's conventions: ``ax=`` in, handles out, nothing else drawn.

Every check compares what was drawn with the inputs the figure was given (the
lines' data against the arrays, the Axes against the ones passed in, pyplot's
figure list against its state before the call), so a plotting bug fails.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import flexlv  # noqa: E402
from flexlv import plots  # noqa: E402
from flexlv.attitude import (closed_loop_flight, closed_loop_poles, design_autopilot, loop_frequency_response,  # noqa: E402
                             margin_grid, margins, pitch_plant)
from flexlv.comparison import ConvergenceStudy, compare_frequencies  # noqa: E402
from flexlv.errors import FlexlvError  # noqa: E402
from flexlv.io.output import MANIFEST, write_figure  # noqa: E402
from flexlv.published import paper_table1  # noqa: E402
from flexlv.frf import compare_frequency_responses, frequency_grid  # noqa: E402
from flexlv.studies.attitude import robustness_sweep  # noqa: E402

SENSOR_Z = 15.0


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def inputs(vehicle, fem):
    """Cheap inputs of every figure: a 20 s ascent, a 40-point FRF, the double-compatible attitude loop."""
    dc = flexlv.reduce(vehicle, "double-compatible")
    models = {"fem": fem, "double-compatible": dc}
    traj = flexlv.ascent(np.linspace(0.0, 20.0, 201), vehicle=vehicle)
    plant = pitch_plant(dc, SENSOR_Z)
    ap = design_autopilot(plant)
    rep = margins(plant, ap)
    omega = margin_grid(plant)
    flight = closed_loop_flight(dc, ap, plant, traj, dt_s=0.005)
    open_loop = flexlv.flight_response(dc, traj, dt_s=0.005, solver="modal")
    responses, errors = compare_frequency_responses(models, "delta", "w_nose", frequency_grid(1.0, 50.0, 40),
                                                    damping=0.02, hinf=False)
    return dict(
        comparison=compare_frequencies(vehicle, ("double-compatible",), n_modes=10, models=models),
        convergence=ConvergenceStudy([
            dict(method="free-interface", dofs=20, max_rel_error=1e-2, median_rel_error=1e-3),
            dict(method="free-interface", dofs=40, max_rel_error=1e-4, median_rel_error=0.0),
            dict(method="double-compatible", dofs=20, max_rel_error=1e-6, median_rel_error=1e-8)], n_modes=30),
        responses=responses, errors=errors, traj=traj,
        flights={m: flexlv.flight_response(mod, traj, dt_s=0.005, solver="modal") for m, mod in models.items()},
        omega=omega, L=loop_frequency_response(plant, ap, omega), report=rep,
        poles={"with filter": closed_loop_poles(plant, ap),
               "made up": np.array([-1.0 + 2j * np.pi, -1.0 - 2j * np.pi, 0.5 + 20j * np.pi])},
        flight=flight, open_loop=open_loop,
        cases=robustness_sweep(dc, ap, SENSOR_Z, freq_scales=(1.0,), dampings=(0.005,), effectiveness=(0.7, 1.0)),
    )


# name -> (call with the inputs and extra keywords, number of panels)
FIGURES = {
    "frequency_ratio_figure": (lambda d, **k: plots.frequency_ratio_figure(d["comparison"], published=paper_table1(),
                                                                           **k), 2),
    "convergence_figure": (lambda d, **k: plots.convergence_figure(d["convergence"], **k), 1),
    "bode_figure": (lambda d, **k: plots.bode_figure(d["responses"], "delta", "w_nose", d["errors"], 0.02, "m/rad",
                                                     **k), 2),
    "pitch_figure": (lambda d, **k: plots.pitch_figure(d["traj"], **k), 1),
    "flight_angles_figure": (lambda d, **k: plots.flight_angles_figure(d["traj"], **k), 2),
    "distances_figure": (lambda d, **k: plots.distances_figure(d["traj"], **k), 1),
    "deflection_figure": (lambda d, **k: plots.deflection_figure(d["flights"], zoom=(5.0, 10.0), **k), 2),
    "stations_figure": (lambda d, **k: plots.stations_figure(d["flights"]["fem"], **k), 2),
    "loop_figure": (lambda d, **k: plots.loop_figure(d["omega"], d["L"], d["report"], "loop", **k), 3),
    "pole_map_figure": (lambda d, **k: plots.pole_map_figure(d["poles"], **k), 2),
    "closed_loop_flight_figure": (lambda d, **k: plots.closed_loop_flight_figure(
        d["flight"], d["traj"].t, d["traj"].delta, d["open_loop"], **k), 4),
    "robustness_figure": (lambda d, **k: plots.robustness_figure(d["cases"], **k), 2),
}


def test_every_figure_function_is_in_the_table():
    names = {n for n in plots.__all__ if n.endswith("_figure")}
    assert names == set(FIGURES)


@pytest.mark.parametrize("name", FIGURES)
def test_without_ax_a_figure_function_makes_one_figure_of_its_panels(name, inputs):
    draw, n_panels = FIGURES[name]
    before = set(plt.get_fignums())
    h = draw(inputs)
    assert isinstance(h, plots.FigureHandles) and isinstance(h.figure, Figure)
    assert set(plt.get_fignums()) - before == {h.figure.number}  # exactly one new pyplot figure
    assert len(h.figure.axes) == n_panels and h.axes == tuple(h.figure.axes)
    assert h.lines and all(artists for artists in h.lines.values())
    for artists in h.lines.values():  # every returned artist sits on one of the returned axes
        for a in artists:
            assert getattr(a, "axes", None) in h.axes or all(p.axes in h.axes for p in a.patches)
    plt.close(h.figure)
    assert set(plt.get_fignums()) == before


@pytest.mark.parametrize("name", FIGURES)
def test_given_axes_a_figure_function_draws_into_them_only(name, inputs):
    draw, n_panels = FIGURES[name]
    fig = Figure()  # not a pyplot figure: any use of plt.gcf/plt.subplots would show in get_fignums
    spare = fig.add_subplot(2, n_panels + 1, n_panels + 1)
    given = [fig.add_subplot(2, n_panels + 1, k + 1) for k in range(n_panels)]
    before = plt.get_fignums()
    kw = dict(ax=given[0]) if n_panels == 1 else dict(ax=given)
    h = draw(inputs, **kw)
    assert plt.get_fignums() == before
    assert h.figure is fig and h.axes == tuple(given)
    assert fig.axes == [spare] + given  # no axes added or removed
    assert not spare.lines and not spare.patches and not spare.get_title()
    assert all(a.lines or a.patches for a in given)
    assert not fig.texts and fig.get_suptitle() == ""  # the owner's title is left alone


def test_two_figures_in_the_subplots_of_one_figure(inputs):
    traj = inputs["traj"]
    fig, axs = plt.subplots(1, 2)
    before = plt.get_fignums()
    hp = plots.pitch_figure(traj, ax=axs[0])
    hd = plots.distances_figure(traj, ax=axs[1])
    assert plt.get_fignums() == before
    assert fig.axes == list(axs) and hp.figure is fig and hd.figure is fig
    assert hp.axes == (axs[0],) and hd.axes == (axs[1],)
    assert [ln.get_label() for ln in axs[0].lines] == [r"$\theta(t)$", "program breakpoints"]
    assert [ln.get_label() for ln in axs[1].lines] == ["downrange x", "altitude y"]
    np.testing.assert_array_equal(hp.lines["theta"][0].get_ydata(), np.degrees(traj.theta))
    np.testing.assert_array_equal(hp.lines["breakpoints"][0].get_ydata(), traj.parameters.pitch_program.theta_deg)
    np.testing.assert_array_equal(hd.lines["x"][0].get_xdata(), traj.t)
    np.testing.assert_array_equal(hd.lines["x"][0].get_ydata(), traj.x / 1e3)
    np.testing.assert_array_equal(hd.lines["y"][0].get_ydata(), traj.y / 1e3)
    assert "time t (s)" == axs[0].get_xlabel() == axs[1].get_xlabel()


def test_multi_panel_figures_share_one_grid(inputs):
    """Bode (2 panels) down column 0, flight angles (2) and deflection (2) in the other columns' rows."""
    fig, axs = plt.subplots(2, 3)
    before = plt.get_fignums()
    hb = plots.bode_figure(inputs["responses"], "delta", "w_nose", ax=axs[:, 0])
    ha = plots.flight_angles_figure(inputs["traj"], axes=axs[0, 1:])
    hf = plots.deflection_figure(inputs["flights"], zoom=(5.0, 10.0), ax=list(axs[1, 1:]))
    assert plt.get_fignums() == before
    assert fig.axes == list(axs.ravel()) and all(h.figure is fig for h in (hb, ha, hf))
    assert hb.axes == tuple(axs[:, 0]) and ha.axes == tuple(axs[0, 1:]) and hf.axes == tuple(axs[1, 1:])
    for a in axs[:, 0]:  # one magnitude and one phase line per method
        assert len(a.lines) == len(inputs["responses"])
    assert [ln.get_label() for ln in axs[0, 1].lines] == [r"$\gamma$ (velocity)", r"$\theta$ (thrust)"]
    assert len(axs[0, 2].lines) == 2  # delta and the zero line
    for a in axs[1, 1:]:
        assert [ln.get_label() for ln in a.lines] == ["FEM", "double-compatible"]
    assert fig.get_suptitle() == ""


# ----------------------------------------------------------- drawn data = inputs
def test_frequency_ratio_lines_are_the_ratios(inputs):
    cmp, pub = inputs["comparison"], paper_table1()
    h = plots.frequency_ratio_figure(cmp, published=pub)
    for panel in range(2):
        ln = h.lines["double-compatible"][panel]
        np.testing.assert_array_equal(ln.get_xdata(), np.arange(1, cmp.n_modes + 1))
        np.testing.assert_array_equal(ln.get_ydata(), cmp.ratio("double-compatible"))
        k = min(cmp.n_modes, pub.n_modes)
        np.testing.assert_array_equal(h.lines["double-compatible: published"][panel].get_ydata(),
                                      pub.ratio("double-compatible")[:k])
    assert h.axes[1].get_ylim() == (0.999, 1.01)
    assert "Fig. 3" in h.get_suptitle()


def test_convergence_lines_are_the_errors(inputs):
    study = inputs["convergence"]
    h = plots.convergence_figure(study)
    mx, med = h.lines["free-interface"]
    np.testing.assert_array_equal(mx.get_xdata(), [20, 40])
    np.testing.assert_array_equal(mx.get_ydata(), [1e-2, 1e-4])
    np.testing.assert_array_equal(med.get_ydata(), [1e-3, 1e-16])  # a zero error is drawn at the 1e-16 floor
    np.testing.assert_array_equal(h.lines["double-compatible"][0].get_ydata(), [1e-6])
    assert set(h.lines) == {"free-interface", "double-compatible"}
    assert h.axes[0].get_yscale() == "log"


def test_bode_lines_are_the_frequency_response(inputs):
    h = plots.bode_figure(inputs["responses"], "delta", "w_nose", inputs["errors"], 0.02, "m/rad")
    for m, resp in inputs["responses"].items():
        H = np.squeeze(resp.complex)
        mag, ph = h.lines[m]
        np.testing.assert_allclose(mag.get_xdata(), resp.omega / (2 * np.pi), rtol=1e-12)
        np.testing.assert_allclose(mag.get_ydata(), 20 * np.log10(np.abs(H)), rtol=1e-12, atol=1e-9)
        # the phase may be shifted by whole turns; its direction must be the response's
        phr = np.radians(ph.get_ydata())
        np.testing.assert_allclose(np.exp(1j * phr), H / np.abs(H), atol=1e-9)
    assert "m/rad" in h.axes[0].get_ylabel() and h.axes[1].get_xlabel() == "frequency (Hz)"
    assert "w_nose" in h.texts[0].get_text()  # the old Figure attributes still answer
    assert any("peak-norm. err." in t.get_text() for t in h.axes[0].get_legend().get_texts())


def test_flight_angle_lines_are_the_trajectory(inputs):
    traj = inputs["traj"]
    h = plots.flight_angles_figure(traj)
    np.testing.assert_array_equal(h.lines["gamma"][0].get_ydata(), np.degrees(traj.gamma))
    np.testing.assert_array_equal(h.lines["theta"][0].get_ydata(), np.degrees(traj.theta))
    np.testing.assert_array_equal(h.lines["delta"][0].get_ydata(), np.degrees(traj.delta))
    assert h.lines["delta"][0].axes is h.axes[1]


def test_deflection_and_station_lines_are_the_outputs(inputs):
    flights = inputs["flights"]
    h = plots.deflection_figure(flights, zoom=(5.0, 10.0))
    for m, r in flights.items():
        w = np.asarray(r.outputs[list(r.output_labels).index("w_cg")]) * 1e3
        full, zoom = h.lines[m]
        # long histories are drawn by their envelope: samples of the data, with every extreme kept
        np.testing.assert_array_equal(full.get_ydata(), plots.envelope(r.time, w)[1])
        assert full.get_ydata().max() == w.max() and full.get_ydata().min() == w.min()
        assert np.all(np.isin(full.get_xdata(), r.time)) and np.all(np.diff(full.get_xdata()) > 0)
        sel = (r.time >= 5.0) & (r.time <= 10.0)
        np.testing.assert_array_equal(zoom.get_xdata(), plots.envelope(r.time[sel], w[sel])[0])
        np.testing.assert_array_equal(zoom.get_ydata(), plots.envelope(r.time[sel], w[sel])[1])
    r = flights["fem"]
    labels = list(r.output_labels)
    hs = plots.stations_figure(r)
    for o in ("w_gimbal", "w_joint_lower", "w_joint_upper", "w_cg", "w_nose"):
        np.testing.assert_array_equal(hs.lines[o][0].get_ydata(),
                                      plots.envelope(r.time, r.outputs[labels.index(o)] * 1e3)[1])
    np.testing.assert_allclose(hs.lines["shortening"][0].get_ydata(), plots.envelope(
        r.time, (r.outputs[labels.index("u_gimbal")] - r.outputs[labels.index("u_nose")]) * 1e3)[1])
    with pytest.raises(FlexlvError, match="no output 'w_tail'"):
        plots.deflection_figure(flights, output="w_tail")


def test_loop_lines_are_the_loop_and_its_margins(inputs):
    omega, L, rep = inputs["omega"], inputs["L"], inputs["report"]
    h = plots.loop_figure(omega, L, rep)
    np.testing.assert_array_equal(h.lines["magnitude"][0].get_xdata(), omega / (2 * np.pi))
    np.testing.assert_allclose(h.lines["magnitude"][0].get_ydata(), 20 * np.log10(np.abs(L)))
    np.testing.assert_allclose(np.cos(np.radians(h.lines["phase"][0].get_ydata())), np.cos(np.angle(L)), atol=1e-9)
    assert h.lines["crossover"][0].get_xdata()[0] == pytest.approx(rep.full_loop.crossover_rad_s / (2 * np.pi))
    assert len(h.lines["bending_peaks"]) == len(rep.modes) > 0
    for ln, m in zip(h.lines["bending_peaks"], rep.modes):
        assert (ln.get_xdata()[0], ln.get_ydata()[0]) == (m.freq_hz, m.loop_gain_db)
    nich = h.lines["nichols"][0]
    finite = np.isfinite(nich.get_xdata())
    np.testing.assert_allclose(nich.get_ydata()[finite], 20 * np.log10(np.abs(L)))  # only NaN breaks added
    assert np.all((nich.get_xdata()[finite] >= -360) & (nich.get_xdata()[finite] < 0))


def test_pole_map_marks_the_unstable_poles(inputs):
    poles = inputs["poles"]
    h = plots.pole_map_figure(poles)
    p = poles["with filter"]
    assert len(h.lines["with filter"]) == (1 if (p.real <= 0).all() else 2)
    np.testing.assert_array_equal(h.lines["with filter"][0].get_xdata(), p.real[p.real <= 0])
    stable, unstable = h.lines["made up"]
    np.testing.assert_array_equal(stable.get_ydata(), [1.0, -1.0])  # imaginary parts in Hz
    np.testing.assert_array_equal(unstable.get_xdata(), [0.5])
    np.testing.assert_array_equal(unstable.get_ydata(), [10.0])
    assert unstable.get_label() == "unstable (1)"
    assert [a.get_title() for a in h.axes] == list(poles)
    with pytest.raises(FlexlvError, match="poles is empty"):
        plots.pole_map_figure({})


def test_closed_loop_flight_lines_are_the_flight(inputs):
    fl, traj, ol = inputs["flight"], inputs["traj"], inputs["open_loop"]
    h = plots.closed_loop_flight_figure(fl, traj.t, traj.delta, ol)
    np.testing.assert_array_equal(h.lines["theta_cmd"][0].get_ydata(), plots.envelope(fl.time, np.degrees(fl.theta_cmd))[1])
    np.testing.assert_array_equal(h.lines["theta"][0].get_ydata(), plots.envelope(fl.time, np.degrees(fl.theta))[1])
    np.testing.assert_array_equal(h.lines["tracking_error"][0].get_ydata(),
                                  plots.envelope(fl.time, np.degrees(fl.theta_cmd - fl.theta))[1])
    np.testing.assert_array_equal(h.lines["delta"][0].get_ydata(), plots.envelope(fl.time, np.degrees(fl.delta))[1])
    np.testing.assert_array_equal(h.lines["paper_delta"][0].get_ydata(), np.degrees(traj.delta))
    d = fl.deflections
    shown = [o for o in d.output_labels if o.startswith("w_")][:2]
    for o in shown:
        np.testing.assert_array_equal(h.lines[o][0].get_ydata(),
                                      plots.envelope(d.time, d.outputs[list(d.output_labels).index(o)] * 1e3)[1])
    assert h.lines[f"paper_{shown[0]}"][0].axes is h.axes[3]
    assert [h.lines[k][0].axes for k in ("theta", "tracking_error", "delta")] == list(h.axes[:3])


def test_robustness_bars_and_lines_are_the_cases(inputs):
    cases = inputs["cases"]
    rows = [c.row() for c in cases]
    h = plots.robustness_figure(cases)
    (bars,) = h.lines["bending_gain_margin"]
    np.testing.assert_array_equal([b.get_height() for b in bars], [min(r["min_bending_gain_margin_db"], 60)
                                                                   for r in rows])
    np.testing.assert_array_equal(h.lines["gain_margin"][0].get_ydata(), [r["gain_margin_db"] for r in rows])
    np.testing.assert_array_equal(h.lines["phase_margin"][0].get_ydata(), [r["phase_margin_deg"] for r in rows])
    np.testing.assert_array_equal(h.lines["delay_margin"][0].get_ydata(), [r["delay_margin_s"] * 100 for r in rows])
    assert len(h.axes[0].get_xticklabels()) == len(cases) == 2


# ----------------------------------------------------------- saving and bad axes
def test_save_and_write_figure_take_the_handles(inputs, tmp_path):
    before = set(plt.get_fignums())
    h = plots.pitch_figure(inputs["traj"])
    plots.save(h, tmp_path / "a.png")
    assert (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert set(plt.get_fignums()) == before  # save closed it
    h = plots.distances_figure(inputs["traj"])
    out = write_figure(h, tmp_path / "out" / "b.png", "test")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and "b.png" in (tmp_path / "out" / MANIFEST).read_text()
    assert set(plt.get_fignums()) == before
    fig, _ = plt.subplots()  # a plain Figure still works
    plots.save(fig, tmp_path / "c.png")
    assert (tmp_path / "c.png").exists() and set(plt.get_fignums()) == before
    h.savefig(tmp_path / "d.png")  # savefig delegates (the figure is closed but still drawable)
    assert (tmp_path / "d.png").exists()


def test_wrong_axes_name_the_parameter_and_the_count(inputs):
    fig = Figure()
    a, b, c = (fig.add_subplot(1, 3, k) for k in (1, 2, 3))
    with pytest.raises(FlexlvError, match="flight_angles_figure: ax must be a sequence of 2 matplotlib Axes"):
        plots.flight_angles_figure(inputs["traj"], ax=[a, b, c])
    with pytest.raises(FlexlvError, match="loop_figure: ax must be a sequence of 3"):
        plots.loop_figure(inputs["omega"], inputs["L"], inputs["report"], ax=a)
    with pytest.raises(FlexlvError, match="not both"):
        plots.flight_angles_figure(inputs["traj"], ax=[a, b], axes=[a, b])
    with pytest.raises(FlexlvError, match="pitch_figure: ax must be one matplotlib Axes"):
        plots.pitch_figure(inputs["traj"], ax=[a, b])
    assert not any(x.lines for x in (a, b, c))


def test_envelope_keeps_every_spike_and_is_a_subsequence():
    t = np.linspace(0.0, 160.0, 160001)
    y = 1e-3 * np.sin(2 * np.pi * 6.26 * t)
    y[123457] = 0.5  # a one-sample spike must not vanish from the figure
    y[98765] = -0.4
    td, yd = plots.envelope(t, y)
    assert td.size <= plots.MAX_LINE_POINTS
    assert 0.5 in yd and -0.4 in yd
    idx = np.searchsorted(t, td)
    np.testing.assert_array_equal(t[idx], td)
    np.testing.assert_array_equal(y[idx], yd)
    short = np.arange(10.0)
    assert plots.envelope(short, short)[0] is not None and plots.envelope(short, short)[0].size == 10
