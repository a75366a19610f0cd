"""Mutation kills for ``flexlv.flight.tracking`` (issue 16, item 5; see docs/mutation/tracking.md).

Every case is a few unit vectors in 2 to 4 DoFs whose MACs are closed forms (ratios of small integers, cos^2 of a
rotation), so the expected index, signs, events, reasons and JSON are written out by hand from the documented rules.
"""

import json

import numpy as np
import pytest
import scipy.sparse as sp

from flexlv import FlexlvError
from flexlv.flight import mac_matrix, track_modes

E3 = np.eye(3)
E4 = np.eye(4)


# ---------------------------------------------------------------------------------------------- mac_matrix
def test_mac_matrix_closed_forms_of_unnormalised_shapes():
    # unweighted: a = (1/2, 1/2), b = (1, 0): a.b = 1/2, |a|^2 = 1/2, |b|^2 = 1 -> MAC = (1/4) / (1/2) = 1/2
    mac, cross = mac_matrix(np.array([[0.5], [0.5]]), np.array([[1.0], [0.0]]))
    assert mac.tolist() == [[0.5]] and cross.tolist() == [[0.5]]
    # weighted, M = diag(1, 4): a = (1, 1), b = (1, 0): a'Mb = 1, a'Ma = 5, b'Mb = 1 -> MAC = 1/5 (unweighted: 1/2)
    a, b, M = np.array([[1.0], [1.0]]), np.array([[1.0], [0.0]]), np.diag([1.0, 4.0])
    for mass in (M, sp.csr_array(M)):
        mac, cross = mac_matrix(a, b, mass)
        assert mac.tolist() == [[0.2]] and cross.tolist() == [[1.0]]
        mac, cross = mac_matrix(b, a, mass)   # the roles swapped: the same MAC (symmetry)
        assert mac.tolist() == [[0.2]]


def test_mac_matrix_stays_in_the_unit_interval_at_round_off():
    # Cauchy-Schwarz: MAC <= 1.  For these shapes the raw ratio of a shape with itself comes out 1 + 4.4e-16
    # (einsum and matmul sum in different orders): the documented range [0, 1] is enforced, not approximate.
    rng = np.random.default_rng(2)
    X = rng.standard_normal((7, 4))
    A = rng.standard_normal((7, 7))
    M = A @ A.T + np.eye(7)
    MX = M @ X
    raw = (X.T @ MX) ** 2 / np.outer(np.einsum("ij,ij->j", X, MX), np.einsum("ij,ij->j", X, MX))
    assert raw.max() > 1.0    # the case this test is about (observed 1 + 4.4e-16)
    mac, _ = mac_matrix(X, X, M)
    assert mac.max() <= 1.0 and mac.min() >= 0.0
    np.testing.assert_allclose(np.diag(mac), 1.0, rtol=1e-15)


# ---------------------------------------------------------------------------------------------- weighting
def test_tracking_mac_uses_the_mean_of_the_two_mass_matrices():
    # a = (1, 1) at t0, b = (1, 0) at t1; M0 = diag(1, 3), M1 = diag(1, 5): mean diag(1, 4) -> MAC = 1/5 exactly
    # (M0 alone: 1/4, M1 alone: 1/6, unweighted: 1/2)
    a, b = np.array([[1.0], [1.0]]), np.array([[1.0], [0.0]])
    tr = track_modes([a, b], [np.diag([1.0, 3.0]), np.diag([1.0, 5.0])], threshold=0.1)
    assert tr.index.tolist() == [[0], [0]]
    assert tr.mac[1, 0] == pytest.approx(0.2, rel=1e-15)
    # masses=None is the documented unweighted MAC
    tr = track_modes([a, b], None, threshold=0.1)
    assert tr.mac[1, 0] == pytest.approx(0.5, rel=1e-15)


def test_a_part_added_restricts_the_new_mass_matrix_to_the_common_dofs():
    # t0: part a (a:0, a:1), shape (1, 1), M0 = diag(1, 3).  t1: part c added (a:0, a:1, c:0), M1 = diag(1, 5, 7),
    # shapes (1, 0, 0) and (0, 0, 1).  Common DoFs a:0, a:1 with mean mass diag(1, 4): MAC 1/5; the c mode is born.
    lab0, lab1 = ("a:0", "a:1"), ("a:0", "a:1", "c:0")
    S0 = np.array([[1.0], [1.0]])
    S1 = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    tr = track_modes([S0, S1], [np.diag([1.0, 3.0]), np.diag([1.0, 5.0, 7.0])], dof_labels=[lab0, lab1],
                     threshold=0.1)
    assert tr.index.tolist() == [[0, -1], [0, 1]]
    assert tr.mac[1, 0] == pytest.approx(0.2, rel=1e-15)
    (change,) = tr.topology_changes
    assert (change.time_index, change.n_dofs_before, change.n_dofs_after, change.n_common_dofs) == (1, 2, 3, 2)
    assert [(e.label, e.time_index, e.mode_index, e.best_mac) for e in tr.born] == [("mode2", 1, 1, 0.0)]


# ---------------------------------------------------------------------------------------------- threshold
def test_a_mac_equal_to_the_threshold_is_accepted():
    # "a pair is accepted only if its MAC reaches it": unit vectors have MAC exactly 1, so threshold 1 (documented
    # as valid, (0, 1]) keeps every track
    tr = track_modes([E3, E3[:, [1, 0, 2]]], [E3, E3], threshold=1)
    assert tr.index.tolist() == [[0, 1, 2], [1, 0, 2]]
    assert tr.lost == () and tr.born == () and tr.threshold == 1.0 and type(tr.threshold) is float
    assert tr.mac[1].tolist() == [1.0, 1.0, 1.0]


@pytest.mark.parametrize("threshold", [True, "0.5", None, np.nan])
def test_threshold_must_be_a_number_in_the_unit_interval(threshold):
    with pytest.raises(FlexlvError, match="threshold"):
        track_modes([E3, E3], [E3, E3], threshold=threshold)


def test_freq_rad_needs_one_entry_per_time():
    with pytest.raises(FlexlvError, match="freq_rad"):
        track_modes([E3, E3], [E3, E3], freq_rad=[[1.0, 2.0, 3.0]])
    with pytest.raises(FlexlvError, match="freq_rad"):
        track_modes([E3, E3], [E3, E3], freq_rad=[[1.0, 2.0, 3.0], [1.0, 2.0]])


# ---------------------------------------------------------------------------------------------- lost and born
def test_lost_reason_when_the_best_match_reaches_the_threshold_but_is_taken():
    # t0: e1, e2; t1: one shape (2, 1, 0): MAC 4/5 with e1, 1/5 with e2 (exact in binary: 1/5 == 0.2).
    # With threshold 0.2, e2's best MAC equals the threshold but its only successor goes to e1: e2 is lost
    # through the assignment (not "below"), and nothing is left for it (MAC 0).
    tr = track_modes([E3[:, :2], np.array([[2.0], [1.0], [0.0]])], [E3, E3], threshold=0.2)
    assert tr.index.tolist() == [[0, 1], [0, -1]]
    (lost,) = tr.lost
    assert (lost.kind, lost.track, lost.label, lost.time_index, lost.time_s, lost.mode_index) == (
        "lost", 1, "mode2", 0, None, 1)
    assert lost.best_mac == 0.2
    assert lost.reason == ("its best match (MAC 0.200) is assigned to another mode that matches it better; "
                           "what is left for it has MAC 0.000 < 0.2")


def test_lost_and_born_in_a_rotated_pair_with_closed_form_macs():
    # t0: A = e1, B = e2.  t1: b0 = cos(th) e1 + sin(th) e2, b1 = cos(ph) (-sin(th) e1 + cos(th) e2) + sin(ph) e3
    # (orthonormal).  MACs: A-b0 cos^2 th, B-b0 sin^2 th, A-b1 cos^2 ph sin^2 th, B-b1 cos^2 ph cos^2 th.
    # th = 40 deg, ph = 60 deg, threshold 0.3: the assignment A-b0 + B-b1 (0.734) beats A-b1 + B-b0 (0.516);
    # B's best (b0, 0.413) is taken, what is left (b1, 0.147) is below 0.3: B lost, b1 born with best 0.147.
    th, ph = np.radians(40.0), np.radians(60.0)
    b0 = np.array([np.cos(th), np.sin(th), 0.0])
    b1 = np.array([-np.cos(ph) * np.sin(th), np.cos(ph) * np.cos(th), np.sin(ph)])
    mac_b_b0, mac_b_b1 = np.sin(th) ** 2, np.cos(ph) ** 2 * np.cos(th) ** 2
    tr = track_modes([E3[:, :2], np.column_stack([b0, b1])], [E3, E3], threshold=0.3)
    assert tr.labels == ("mode1", "mode2", "mode3")
    assert tr.index.tolist() == [[0, 1, -1], [0, -1, 1]]
    assert tr.signs.tolist() == [[1.0, 1.0, 0.0], [1.0, 0.0, 1.0]]      # a born track starts with sign +1
    assert tr.mac[1, 0] == pytest.approx(np.cos(th) ** 2, rel=1e-14)
    (lost,) = tr.lost
    assert (lost.kind, lost.label, lost.time_index, lost.time_s, lost.mode_index) == ("lost", "mode2", 0, None, 1)
    assert lost.best_mac == pytest.approx(mac_b_b0, rel=1e-14)
    assert lost.reason == (f"its best match (MAC {mac_b_b0:.3f}) is assigned to another mode that matches it "
                           f"better; what is left for it has MAC {mac_b_b1:.3f} < 0.3")
    assert f"{mac_b_b1:.3f}" == "0.147"
    (born,) = tr.born
    assert (born.kind, born.track, born.label, born.time_index, born.time_s, born.mode_index) == (
        "born", 2, "mode3", 1, None, 1)
    assert born.best_mac == pytest.approx(mac_b_b1, rel=1e-14)     # max(A-b1 0.103, B-b1 0.147)
    assert born.reason == f"no mode at the previous time matches it (best MAC {mac_b_b1:.3f} < 0.3)"
    # aligned: track order, nan where absent
    np.testing.assert_array_equal(tr.aligned(1, [[10, 20]]), [[10.0, np.nan, 20.0]])


def test_a_time_with_no_modes_ends_every_track_and_starts_new_ones():
    # t1 has no modes at all: both tracks end at t0 (best MAC 0: nothing to match), t2's two modes are born
    # with best MAC 0 (no predecessor)
    empty = np.zeros((3, 0))
    tr = track_modes([E3[:, :2], empty, E3[:, :2]], [E3] * 3, times_s=[0.0, 1.0, 2.0])
    assert tr.index.tolist() == [[0, 1, -1, -1], [-1, -1, -1, -1], [-1, -1, 0, 1]]
    assert [(e.label, e.time_index, e.time_s, e.mode_index, e.best_mac) for e in tr.lost] == [
        ("mode1", 0, 0.0, 0, 0.0), ("mode2", 0, 0.0, 1, 0.0)]
    assert all(e.reason == "best MAC 0.000 with any mode at the next time is below 0.7" for e in tr.lost)
    assert [(e.label, e.time_index, e.time_s, e.mode_index, e.best_mac) for e in tr.born] == [
        ("mode3", 2, 2.0, 0, 0.0), ("mode4", 2, 2.0, 1, 0.0)]
    assert tr.signs[2].tolist() == [0.0, 0.0, 1.0, 1.0]


def test_a_topology_change_with_no_common_dofs_loses_every_mode():
    # all of part a removed, part c added: no DoF in common, so no MAC at all (0 by the zero-norm rule)
    tr = track_modes([E3[:, :2], E3[:, :2]], [E3, E3], dof_labels=[("a:0", "a:1", "a:2"), ("c:0", "c:1", "c:2")])
    (change,) = tr.topology_changes
    assert (change.n_dofs_before, change.n_dofs_after, change.n_common_dofs, change.time_s) == (3, 3, 0, None)
    assert tr.index.tolist() == [[0, 1, -1, -1], [-1, -1, 0, 1]]
    assert [(e.label, e.best_mac) for e in tr.lost] == [("mode1", 0.0), ("mode2", 0.0)]
    assert [(e.label, e.best_mac) for e in tr.born] == [("mode3", 0.0), ("mode4", 0.0)]
    assert tr.lost[0].reason == ("best MAC 0.000 with any mode at the next time is below 0.7"
                                 " (MAC on the DoFs common across a topology change)")


def test_a_loss_in_the_buffer_is_not_reported():
    # n_report = 1: track mode1 (e1) is the lowest mode at t0, moves to index 1 (the buffer) at t1 and is lost
    # between t1 and t2 from there.  "a loss is reported only for a mode among them [the lowest n_report]".
    tr = track_modes([E3[:, :2], E3[:, [1, 0]], E3[:, [1, 2]]], [E3] * 3, n_report=1)
    assert tr.labels == ("mode1", "mode2")      # e3, born at t2 in the buffer, never among the lowest: dropped
    assert tr.index.tolist() == [[0, 1], [1, 0], [-1, 0]]
    assert tr.lost == () and tr.born == ()


# ---------------------------------------------------------------------------------------------- crossings
def test_crossings_over_three_times_with_a_lost_and_a_born_track():
    # t0 e1, e2, e3 at 1, 2, 3 rad/s; t1 e2, e1, e3 at 1.5, 1.8, 3 (mode1 and mode2 exchange their order);
    # t2 e2, e4, e3 at 1.6, 1.6, 2.6 (mode1 lost after t1, e4 born as mode4; a tie is not an exchange).
    # The only crossing is (1, mode1, mode2); at t2 only mode2 and mode3 exist at both times, in the same order.
    tr = track_modes([E4[:, :3], E4[:, [1, 0, 2]], E4[:, [1, 3, 2]]], [E4] * 3,
                     freq_rad=[[1.0, 2.0, 3.0], [1.5, 1.8, 3.0], [1.6, 1.6, 2.6]])
    assert tr.index.tolist() == [[0, 1, 2, -1], [1, 0, 2, -1], [-1, 0, 2, 1]]
    assert tr.crossings == ((1, "mode1", "mode2"),)


def test_close_or_touching_frequencies_are_not_a_crossing():
    # the same three shapes at both times; separations below 1 rad/s, and two frequencies equal at t1: the order
    # is never exchanged (the sign of the product of differences is >= 0 for every pair)
    tr = track_modes([E3, E3], [E3, E3], freq_rad=[[1.0, 1.2, 1.5], [1.1, 1.1, 1.5]])
    assert tr.crossings == ()


# ---------------------------------------------------------------------------------------------- integer input
def test_integer_shapes_frequencies_and_times_are_taken_as_floats():
    # the MAC is invariant to the scale of the shapes and a crossing to the scale of the frequencies; integer
    # input of large magnitude (2**32) must not overflow int64 in the products (2**64 wraps to 0)
    S = np.eye(3, dtype=np.int64)[:, :2] * 2 ** 32
    tr = track_modes([S, S[:, ::-1]], None, times_s=[0, 5],
                     freq_rad=[np.array([1, 2 ** 32 + 1]), np.array([1, 2 ** 32 + 1])])
    assert tr.index.tolist() == [[0, 1], [1, 0]] and tr.lost == ()
    assert tr.mac[1].tolist() == [1.0, 1.0]
    assert tr.crossings == ((1, "mode1", "mode2"),)
    assert tr.times_s.dtype == np.float64 and tr.times_s.tolist() == [0.0, 5.0]


# ---------------------------------------------------------------------------------------------- JSON
@pytest.fixture(scope="module")
def topo_tracking():
    # t0: DoFs (b:0, a:0, a:1, a:2); modes a:0, a:1 and the part-b mode, at 1, 2, 3 rad/s.
    # t1, t2: part b removed, DoFs (a:0, a:1, a:2); modes -a:1, a:0 (order exchanged, a sign flip) and a:2 (new),
    # at 1.5, 1.8, 4 rad/s.  Unit vectors: every MAC is 1 or 0.
    lab0, lab1 = ("b:0", "a:0", "a:1", "a:2"), ("a:0", "a:1", "a:2")
    S0 = E4[:, [1, 2, 0]]
    S1 = np.column_stack([-E3[:, 1], E3[:, 0], E3[:, 2]])
    return track_modes([S0, S1, S1], [E4, E3, E3], dof_labels=[lab0, lab1, lab1], times_s=[0.0, 5.0, 10.0],
                       freq_rad=[[1.0, 2.0, 3.0], [1.5, 1.8, 4.0], [1.5, 1.8, 4.0]])


def test_to_json_is_the_documented_contract_key_by_key(topo_tracking):
    js = topo_tracking.to_json()
    json.dumps(js, allow_nan=False)   # plain JSON: nan written as null
    why_lost = ("best MAC 0.000 with any mode at the next time is below 0.7"
                " (MAC on the DoFs common across a topology change)")
    expected = {
        "labels": ["mode1", "mode2", "mode3", "mode4"],
        "threshold": 0.7,
        "times_s": [0.0, 5.0, 10.0],
        "index": [[0, 1, 2, -1], [1, 0, -1, 2], [1, 0, -1, 2]],
        "signs": [[1, 1, 1, 0], [1, -1, 0, 1], [1, -1, 0, 1]],
        "mac": [[None] * 4, [1.0, 1.0, None, None], [1.0, 1.0, None, 1.0]],
        "lost": [{"kind": "lost", "track": 2, "label": "mode3", "time_index": 0, "time_s": 0.0, "mode_index": 2,
                  "best_mac": 0.0, "reason": why_lost}],
        "born": [{"kind": "born", "track": 3, "label": "mode4", "time_index": 1, "time_s": 5.0, "mode_index": 2,
                  "best_mac": 0.0, "reason": "no mode at the previous time matches it (best MAC 0.000 < 0.7)"}],
        "topology_changes": [{"time_index": 1, "time_s": 5.0, "n_dofs_before": 4, "n_dofs_after": 3,
                              "n_common_dofs": 3}],
        "crossings": [[1, "mode1", "mode2"]],
    }
    assert list(js) == list(expected)
    for key, value in expected.items():
        assert js[key] == value, key
    # integers stay integers (signs documented as +1 / -1 / 0, indices and counts)
    assert all(type(x) is int for row in js["signs"] for x in row)
    for event in js["lost"] + js["born"] + js["topology_changes"]:
        assert all(type(event[k]) is int for k in event if k in ("track", "time_index", "mode_index", "n_dofs_before",
                                                                  "n_dofs_after", "n_common_dofs"))


def test_to_json_without_times():
    tr = track_modes([E3[:, :2], E3[:, [1, 2]]], [E3, E3])
    js = tr.to_json()
    assert js["times_s"] is None and tr.times_s is None
    assert [e["time_s"] for e in js["lost"] + js["born"]] == [None, None]
    assert js["mac"] == [[None, None, None], [None, 1.0, None]]


# a NaN or inf shape made every MAC of it 0 silently (found by the mutation triage, fixed in track_modes)
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_shapes_are_refused(bad):
    S = E3[:, :2].copy()
    S[0, 0] = bad
    with pytest.raises(FlexlvError, match=r"^track_modes: shapes\[1\] has non-finite entries"):
        track_modes([E3[:, :2], S], [E3, E3])
