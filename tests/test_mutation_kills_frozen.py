"""Mutation kills for flexlv.flight.frozen (issue 16): frozen-time models checked against independent references.

Every model here is a 6-element free-free beam (21 FE DoFs, 3 per node) so that each ``flight_models`` call
costs milliseconds.  The references are written in the tests: the documented sizes (the elastic-mode cap
``n_dofs - 3``, the buffer ``max(4, n_modes // 2)``, the ``[study] n_modes`` default less the 3 rigid modes),
closed forms (the beam's mass rho A L plus the propellant column, 3 DoFs per node), the M-weighted MAC computed
from the shapes, the crossing definition (two tracks' frequency order exchanged), the physics of a stiffer or
softer beam (the axial mode does not depend on the bending stiffness I, the bending modes do), an FE modal
analysis of the vehicle of each time, and the documented contracts of ``aligned_modal_data``, ``to_json``,
the figures and the refusals (each message names the field and what to change).
"""

from __future__ import annotations

import dataclasses
import json

import matplotlib.pyplot as plt
import numpy as np
import pytest

import flexlv
from flexlv.errors import FlexlvError
from flexlv.flight import flight_models
from flexlv.flight.frozen import DEFAULT_N_MODES, check_frozen_times

_BEAM = flexlv.example_vehicle("single_beam")
# 6 elements (21 DoFs); a station named "gimbal" above the bottom (z = 1 m), so that the gimbal is the station
SMALL = dataclasses.replace(_BEAM, parts=(dataclasses.replace(_BEAM.parts[0], n_elements=6),),
                            stations=_BEAM.stations + (flexlv.Station("gimbal", "beam", 1.0),))
N_DOFS = 3 * (6 + 1)               # u, w, theta at each of the 7 nodes
BEAM_KG = 2700.0 * 0.5 * 30.0      # rho A L of the single beam
PROP_KG_M = 3000.0                 # line density of the propellant column (kg/m), z = 0 .. 20 - t m


class Drain:
    """SMALL with a propellant column over z = 0 .. (20 - t) m (3 t/m): mass and mode shapes change smoothly."""

    flight_end_s = 20.0

    def at_time(self, t):
        return dataclasses.replace(SMALL, distributed_masses=(
            flexlv.DistributedMass("prop", "beam", 0.0, 20.0 - t, PROP_KG_M),))


class Switch:
    """``first`` before t = 0.5 s, ``then`` after (a step change, then a constant vehicle)."""

    def __init__(self, first, then):
        self.first, self.then = first, then

    def at_time(self, t):
        return self.first if t < 0.5 else self.then


def _with_study_n_modes(v, n):
    return dataclasses.replace(v, study=dataclasses.replace(v.study, n_modes=n))


def _none_for_nan(a):
    return [[None if not np.isfinite(x) else float(x) for x in row] for row in np.atleast_2d(a)]


@pytest.fixture(scope="module")
def drain():
    # MAC threshold 0.7 (default): the 4 tracked modes are complete (MACs observed 0.980 .. 0.999)
    return flight_models(Drain(), [0.0, 2.0], method="fem", n_modes=4)


@pytest.fixture(scope="module")
def lossy():
    # threshold 0.99 above two of the MACs (observed 0.9837, 0.9795): mode2 and mode3 are lost, two tracks born
    return flight_models(Drain(), [0.0, 2.0], method="fem", n_modes=4, threshold=0.99)


# ------------------------------------------------------------------ frozen times
def test_frozen_time_rules_and_messages():
    np.testing.assert_array_equal(check_frozen_times([3.0], 10.0), [3.0])        # one time: nothing to order
    np.testing.assert_array_equal(check_frozen_times([0.0, 100.0], 100.0), [0.0, 100.0])   # the end is inside
    for times in ([5.0, 2.0], [5.0, 5.0]):          # two times already must increase
        with pytest.raises(FlexlvError, match="strictly increasing: 5 s is followed by"):
            check_frozen_times(times, None)
    with pytest.raises(FlexlvError, match=r"strictly increasing: 3 s is followed by 2 s$"):   # the offending pair
        check_frozen_times([0.0, 0.5, 3.0, 2.0], None)
    with pytest.raises(FlexlvError) as exc:
        check_frozen_times([0.0, 150.0], 100.0)
    assert str(exc.value).endswith("150 s are outside the flight: give times in [0, 100] s (the flight ends at 100 s)")
    with pytest.raises(FlexlvError) as exc:
        check_frozen_times([-1.0, 2.0], None)
    assert str(exc.value).endswith("-1 s are outside the flight: give times in t >= 0 s")


# ------------------------------------------------------------------ n_modes and the modal bases
@pytest.mark.parametrize("file_n, expected", [
    (12, 9),                 # the example file's [study] n_modes = 12, less the 3 rigid modes
    (7, 4), (4, 1),
    (3, DEFAULT_N_MODES),    # no elastic mode left after the rigid ones: the default
    (None, DEFAULT_N_MODES),
    (30, N_DOFS - 3),        # capped by the model: 18 elastic modes
])
def test_default_n_modes_comes_from_the_study_settings(file_n, expected):
    fm = flight_models(_with_study_n_modes(SMALL, file_n), [0.0], method="fem")
    assert fm.n_modes == expected and isinstance(fm.n_modes, int)
    assert fm.tracking.n_tracks == expected
    # the basis holds the reported modes, the documented buffer and the 3 rigid modes, where the model has them
    assert fm.bases[0].shapes.shape[1] == min(N_DOFS, 3 + expected + max(4, expected // 2))


def test_default_n_modes_is_capped_by_the_smallest_model():
    tiny = _with_study_n_modes(dataclasses.replace(SMALL, parts=(dataclasses.replace(SMALL.parts[0],
                                                                                     n_elements=2),)), None)
    fm = flight_models(tiny, [0.0, 1.0], method="fem")
    assert fm.n_modes == 3 * 3 - 3          # 9 DoFs less the 3 rigid modes, below the default 10


@pytest.mark.parametrize("n_modes", [1, 9, 12, N_DOFS - 3])
def test_basis_size_is_the_reported_modes_plus_the_documented_buffer(n_modes):
    fm = flight_models(SMALL, [0.0], method="fem", n_modes=n_modes)
    assert fm.n_modes == n_modes and fm.method == "fem"
    # 1 -> 8, 9 -> 16, 12 -> 21 (buffer 6), 18 -> 21 (all the model has)
    assert fm.bases[0].shapes.shape[1] == min(N_DOFS, 3 + n_modes + max(4, n_modes // 2))
    np.testing.assert_allclose(fm.natural_freq[0], flexlv.fem_model(SMALL).frequencies(3 + n_modes)[3:],
                               rtol=1e-10)


def test_n_modes_refusals():
    with pytest.raises(FlexlvError, match="has only 18; ask for at most 18"):
        flight_models(SMALL, [0.0], method="fem", n_modes=N_DOFS - 2)
    for bad in (0, -1, True, 1.5, 2.0):
        with pytest.raises(FlexlvError, match="n_modes .elastic modes tracked. must be a positive integer"):
            flight_models(SMALL, [0.0], method="fem", n_modes=bad)


def test_a_model_after_a_step_change_has_its_own_modes():
    # A, then B at the 2nd and 3rd times: B's model is built once (3rd time reuses it), and its modes are B's
    heavy = dataclasses.replace(SMALL, lumped_masses=(flexlv.LumpedMass("payload", "beam", 30.0, 5000.0),))
    fm = flight_models(Switch(SMALL, heavy), [0.0, 1.0, 2.0], method="fem", n_modes=3)
    assert fm.models[1] is fm.models[2] and fm.models[0] is not fm.models[1]
    for k, v in ((0, SMALL), (1, heavy), (2, heavy)):
        np.testing.assert_allclose(fm.bases[k].natural_freq[3:6], flexlv.fem_model(v).frequencies(6)[3:],
                                   rtol=1e-10)


# ------------------------------------------------------------------ tracking inputs
def test_tracking_gets_the_times_the_masses_and_the_threshold(drain, lossy):
    np.testing.assert_array_equal(drain.tracking.times_s, [0.0, 2.0])
    assert [e.time_s for e in lossy.lost] == [0.0, 0.0]
    assert drain.tracking.threshold == 0.7 and lossy.tracking.threshold == 0.99
    assert [e.label for e in lossy.lost] == ["mode2", "mode3"]
    # the MAC of each track with its predecessor, mass-weighted with the mean mass of the two times
    S = [np.asarray(m.recovery @ b.shapes[:, b.n_rigid:]) for m, b in zip(drain.models, drain.bases)]
    M = 0.5 * (drain.models[0].parts.M + drain.models[1].parts.M)
    for t in range(drain.tracking.n_tracks):
        a, b = S[0][:, drain.tracking.index[0, t]], S[1][:, drain.tracking.index[1, t]]
        mac = (a @ M @ b) ** 2 / ((a @ M @ a) * (b @ M @ b))
        assert drain.tracking.mac[1, t] == pytest.approx(mac, rel=1e-10)   # unweighted: 4e-4 .. 9e-3 off


def test_crossing_of_an_axial_and_a_bending_mode_is_reported():
    # halving the bending stiffness I lowers the bending modes and leaves the axial ones (E A) unchanged:
    # the 4th bending mode (108.5 Hz) falls below the first axial mode (85.8 Hz)
    soft = dataclasses.replace(SMALL, parts=(dataclasses.replace(SMALL.parts[0], I_m4=0.1),))
    fm = flight_models(Switch(SMALL, soft), [0.0, 1.0], method="fem", n_modes=5)
    f = fm.freq_rad
    axial = [t for t in range(fm.tracking.n_tracks) if abs(f[1, t] / f[0, t] - 1) < 1e-9]
    assert len(axial) == 1
    expected = [(1, fm.labels[p], fm.labels[q]) for p in range(f.shape[1]) for q in range(p + 1, f.shape[1])
                if (f[0, p] - f[0, q]) * (f[1, p] - f[1, q]) < 0]
    assert expected and list(fm.tracking.crossings) == expected
    assert all(fm.labels[axial[0]] in c[1:] for c in expected)


# ------------------------------------------------------------------ aligned modal data
def test_aligned_modal_data_contract(drain):
    d = drain.aligned_modal_data(inputs="delta", outputs="w_z12.5")     # one name as a bare string
    assert d["input_names"] == ("delta",) and d["output_names"] == ("w_z12p5",) and d["n_rigid"] == 3
    np.testing.assert_array_equal(d["times_s"], [0.0, 2.0])
    assert d["input_gain"].shape == (2, 3 + 4, 1) and d["output_shape"].shape == (2, 1, 3 + 4)
    assert d["mode_labels"] == ("rigid_axial", "rigid_transverse", "rigid_pitch", "mode1", "mode2", "mode3", "mode4")
    # delta: every engine at its nominal thrust (1 MN here) = thrust x the unit lateral load of the engine
    both = drain.aligned_modal_data(inputs=["delta", "main_lat"])
    np.testing.assert_allclose(both["input_gain"][..., 0], 1e6 * both["input_gain"][..., 1], rtol=1e-14)
    # no inputs, no outputs, no rigid modes: empty columns, elastic frequencies only
    e = drain.aligned_modal_data(inputs=(), outputs=(), rigid_body=False)
    assert e["input_gain"].shape == (2, 4, 0) and e["output_shape"].shape == (2, 0, 4)
    assert e["n_rigid"] == 0 and e["output_order"].shape == (0,) and e["output_order"].dtype.kind == "i"
    np.testing.assert_array_equal(e["freq_rad"], drain.freq_rad)
    for bad in (-1, True, 1.5):
        with pytest.raises(FlexlvError, match="n_modes must be a non-negative integer"):
            drain.aligned_modal_data(n_modes=bad)


def test_aligned_modal_data_without_engines_has_zero_delta_gain():
    fm = flight_models(dataclasses.replace(SMALL, engines=()), [0.0], method="fem", n_modes=2)
    g = fm.aligned_modal_data(inputs=["delta"])["input_gain"]
    assert g.shape == (1, 3 + 2, 1) and not np.any(g)


def test_aligned_modal_data_refusals(drain, lossy):
    with pytest.raises(FlexlvError) as exc:
        lossy.aligned_modal_data(n_modes=3)
    msg = str(exc.value)
    assert "only 2 are tracked" in msg and "(not tracked throughout: mode2, mode3, mode5, mode6)" in msg
    assert "ask for at most 2" in msg
    # a basis whose rigid-mode count differs at one time (built by hand: the documented refusal)
    b1 = dataclasses.replace(drain.bases[1], n_rigid=2)
    odd = dataclasses.replace(drain, bases=(drain.bases[0], b1))
    with pytest.raises(FlexlvError, match=r"rigid-mode count changes along the flight \(\[2, 3\]\)"):
        odd.aligned_modal_data()


# ------------------------------------------------------------------ JSON, gimbal, figures
def test_to_json_against_closed_forms(lossy):
    fm = lossy
    js = json.loads(json.dumps(fm.to_json(), allow_nan=False))     # plain JSON: no NaN
    assert set(js) == {"method", "n_modes", "times_s", "n_dofs", "mass_kg", "mode_labels", "natural_freq_hz",
                       "gimbal_station", "gimbal_displacement", "lost", "tracking"}
    assert js["method"] == "fem" and js["n_modes"] == 4 and js["times_s"] == [0.0, 2.0]
    assert js["n_dofs"] == [N_DOFS, N_DOFS]
    np.testing.assert_allclose(js["mass_kg"], [BEAM_KG + PROP_KG_M * 20.0, BEAM_KG + PROP_KG_M * 18.0], rtol=1e-12)
    assert js["mode_labels"] == [f"mode{i}" for i in range(1, 7)]
    # nan (a track absent at that time) -> null, the rest the frequencies in Hz
    hz = np.array([b.natural_freq for b in fm.bases])
    expected = [[hz[k, 3 + j] if j >= 0 else None for j in fm.tracking.index[k]] for k in range(2)]
    assert [[None if x is None else pytest.approx(x, rel=1e-12) for x in row] for row in expected] \
        == js["natural_freq_hz"]
    assert js["natural_freq_hz"][1][1] is None and js["natural_freq_hz"][0][4] is None
    assert js["gimbal_station"] == "gimbal"
    assert js["gimbal_displacement"] == _none_for_nan(fm.sensor_displacement(1.0))   # the station by its z
    assert js["lost"] == [e.to_json() for e in fm.lost] and len(js["lost"]) == 2
    assert js["tracking"] == json.loads(json.dumps(fm.tracking.to_json()))


def test_gimbal_station_without_a_named_gimbal_and_with_one_time():
    plain = dataclasses.replace(SMALL, stations=_BEAM.stations)
    fm = flight_models(plain, [0.0], method="fem", n_modes=2)
    assert fm.gimbal_station() == 0.0            # the main part's bottom
    fm2 = flight_models(SMALL, [0.0], method="fem", n_modes=2)
    assert fm2.gimbal_station() == "gimbal"
    np.testing.assert_array_equal(fm2.gimbal_displacement(), fm2.sensor_displacement(1.0))


def test_figures_draw_into_the_given_axes(drain):
    fig, ax = plt.subplots()
    h = drain.plot_modes(ax=ax)
    assert h.axes == (ax,) and h.figure is fig
    fig2, axs = plt.subplots(1, 2)
    h2 = drain.plot_sensor(sensor_z_m=5.0, axes=axs)
    assert h2.axes == tuple(axs) and h2.figure is fig2
    slope, disp = h2.lines["mode1"]
    np.testing.assert_array_equal(slope.get_ydata(), drain.sensor_slope(5.0)[:, 0])   # not the 15 m default
    np.testing.assert_array_equal(disp.get_ydata(), drain.gimbal_displacement()[:, 0])
    plt.close(fig), plt.close(fig2)
