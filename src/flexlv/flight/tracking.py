"""Mode tracking across frozen flight times by the modal assurance criterion (MAC).

As propellant drains the natural frequencies move, and two modes may cross
(or veer) in frequency: the k-th mode by frequency at one time is then not
the k-th mode at the next.  :func:`track_modes` gives each mode an identity
(a *track*) that follows its shape, not its rank.

Choices (and why):

* **Mass-weighted MAC**, ``MAC_ij = (a_i^T M b_j)^2 / ((a_i^T M a_i)(b_j^T M b_j))``
  with ``M`` the mean of the two times' mass matrices.  The DoFs mix metres
  and radians, so an unweighted MAC depends on the length unit and on the
  mesh; with ``M`` the mass-normalised modes of one time are orthonormal,
  so the MAC between two distinct modes of the same model is exactly 0 and
  a frozen (constant) vehicle tracks as the identity with MAC 1.  For a
  reduced model the shapes recovered to part space with the part-space
  mass matrix give exactly the reduced model's own inner product
  (``R^T M_p R = M_red``).  The mean of the two mass matrices makes the
  criterion symmetric in time (tracking backwards pairs the same modes).
* **Assignment**: the pairs between neighbouring times maximise the total
  MAC (:func:`scipy.optimize.linear_sum_assignment`), not a greedy
  best-match per mode, so two modes close in shape and frequency are never
  both given to the same successor.
* **Threshold** (default :data:`MAC_THRESHOLD` = 0.7): a pair is accepted only
  if its MAC reaches it.  The successors are (nearly) M-orthonormal, so by
  Bessel's inequality a mode's MACs with them sum to at most about 1: above
  0.5 a match is unique, and 0.7 leaves room for the change of the mass
  matrix between two frozen points.  A mode whose assigned successor falls
  below the threshold is reported *lost* (its track ends) and the successor
  starts a new track (*born*).  A lost track is not resumed later.
* **Signs**: each matched shape is given the sign that makes its inner
  product with its (sign-aligned) predecessor positive, so interpolating a
  mode's data between neighbouring times is meaningful.
* **Topology changes** (different DoF sets, e.g. boosters jettisoned):
  the MAC is computed on the DoFs common to both times, matched by their
  labels (``part:node:component``), with the mass matrix restricted to them.
  Modes living on the removed parts have little motion on the common DoFs
  and are reported lost; modes of the remaining structure carry on when
  their shape on the common DoFs still matches.  The change is recorded in
  :attr:`ModeTracking.topology_changes`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linear_sum_assignment

from ..errors import FlexlvError

__all__ = ["track_modes", "ModeTracking", "TrackEvent", "TopologyChange", "MAC_THRESHOLD", "mac_matrix"]

#: Least MAC between a mode and its successor for the pair to be the same mode (see the module docstring).
MAC_THRESHOLD = 0.7


@dataclass(frozen=True)
class TrackEvent:
    """A track ending (``kind="lost"``) or starting after the first time (``kind="born"``).

    Attributes
    ----------
    kind : str
        ``"lost"`` or ``"born"``.
    track : int
        Track (column) index.
    label : str
        The track's label.
    time_index : int
        For ``"lost"``: the last time the track exists; for ``"born"``: the first.
    time_s : float or None
        That time (s), when the times were given.
    mode_index : int
        The mode's index (elastic modes in ascending frequency) at ``time_index``.
    best_mac : float
        Lost: the largest MAC of the mode with any successor (it can exceed the
        threshold when that successor is assigned to a mode matching it better);
        born: with any predecessor.
    reason : str
        One line.
    """

    kind: str
    track: int
    label: str
    time_index: int
    time_s: float | None
    mode_index: int
    best_mac: float
    reason: str

    def to_json(self) -> dict:
        """Plain-JSON form."""
        return dict(kind=self.kind, track=self.track, label=self.label, time_index=self.time_index,
                    time_s=self.time_s, mode_index=self.mode_index, best_mac=_json_float(self.best_mac),
                    reason=self.reason)


@dataclass(frozen=True)
class TopologyChange:
    """The DoF set changed between ``time_index - 1`` and ``time_index`` (a part removed or added).

    Attributes
    ----------
    time_index : int
    time_s : float or None
    n_dofs_before, n_dofs_after : int
    n_common_dofs : int
        DoFs (matched by label) on which the MAC of this step was computed.
    """

    time_index: int
    time_s: float | None
    n_dofs_before: int
    n_dofs_after: int
    n_common_dofs: int

    def to_json(self) -> dict:
        """Plain-JSON form."""
        return dict(time_index=self.time_index, time_s=self.time_s, n_dofs_before=self.n_dofs_before,
                    n_dofs_after=self.n_dofs_after, n_common_dofs=self.n_common_dofs)


@dataclass(frozen=True, eq=False)
class ModeTracking:
    """Mode identities across an ordered sequence of frozen times.

    Attributes
    ----------
    index : ndarray of int, shape (n_times, n_tracks)
        Column of the mode of each track at each time in the shapes given
        to :func:`track_modes`; -1 where the track does not exist.
    signs : ndarray, shape (n_times, n_tracks)
        +1 or -1: multiply the shape by it to align it with its predecessor; 0 where absent.
    mac : ndarray, shape (n_times, n_tracks)
        MAC of the track's mode with its predecessor; nan at its first time and where absent.
    labels : tuple of str
        ``mode<k>``: the tracks present at the first time numbered by
        ascending frequency there, then the tracks born later, in order of birth.
    lost, born : tuple of TrackEvent
        Every track that ended before the last time, every track that started after the first.
    topology_changes : tuple of TopologyChange
    crossings : tuple of (int, str, str)
        ``(time_index, a, b)``: tracks ``a`` and ``b`` exchanged their frequency
        order between ``time_index - 1`` and ``time_index`` (only when frequencies were given).
    times_s : ndarray or None
        The frozen times (s), when given.
    threshold : float
        The MAC threshold used.
    """

    index: np.ndarray
    signs: np.ndarray
    mac: np.ndarray
    labels: tuple[str, ...]
    lost: tuple[TrackEvent, ...]
    born: tuple[TrackEvent, ...]
    topology_changes: tuple[TopologyChange, ...]
    crossings: tuple[tuple[int, str, str], ...]
    times_s: np.ndarray | None
    threshold: float

    @property
    def n_times(self) -> int:
        return int(self.index.shape[0])

    @property
    def n_tracks(self) -> int:
        return int(self.index.shape[1])

    @property
    def present(self) -> np.ndarray:
        """Boolean (n_times, n_tracks): the track exists at that time."""
        return self.index >= 0

    def complete_tracks(self) -> np.ndarray:
        """Return the indices of the tracks that exist at every time.

        Returns
        -------
        ndarray of int
            Track indices, in track order.
        """
        return np.flatnonzero(self.present.all(axis=0))

    def aligned(self, time_index: int, values: np.ndarray) -> np.ndarray:
        """Pick and sign-align per-mode columns of one time into track order.

        Parameters
        ----------
        time_index : int
            Which frozen time.
        values : ndarray, shape (..., n_modes_k)
            Per-mode data at that time (e.g. shapes, slopes), last axis in
            the mode order given to :func:`track_modes`.

        Returns
        -------
        ndarray, shape (..., n_tracks)
            ``values[..., index] * sign`` per track, nan where the track is absent.
        """
        values = np.asarray(values, dtype=float)
        idx = self.index[time_index]
        out = np.full(values.shape[:-1] + (idx.size,), np.nan)
        ok = idx >= 0
        out[..., ok] = values[..., idx[ok]] * self.signs[time_index, ok]
        return out

    def to_json(self) -> dict:
        """Plain-JSON form (nan as null)."""
        return dict(
            labels=list(self.labels), threshold=self.threshold,
            times_s=None if self.times_s is None else [float(t) for t in self.times_s],
            index=self.index.tolist(), signs=self.signs.astype(int).tolist(),
            mac=[[_json_float(x) for x in row] for row in self.mac],
            lost=[e.to_json() for e in self.lost], born=[e.to_json() for e in self.born],
            topology_changes=[c.to_json() for c in self.topology_changes],
            crossings=[list(c) for c in self.crossings],
        )


def _json_float(x) -> float | None:
    x = float(x)
    return x if np.isfinite(x) else None


def mac_matrix(a: np.ndarray, b: np.ndarray, mass=None) -> tuple[np.ndarray, np.ndarray]:
    """Mass-weighted modal assurance criterion between two sets of shapes.

    Parameters
    ----------
    a : ndarray, shape (n_dofs, n_a)
    b : ndarray, shape (n_dofs, n_b)
        Shapes as columns, on the same DoFs.
    mass : ndarray or sparse matrix, shape (n_dofs, n_dofs), optional
        Weighting (mass) matrix; None for the unweighted MAC.

    Returns
    -------
    mac : ndarray, shape (n_a, n_b)
        In [0, 1]; 0 for a shape of zero norm.
    cross : ndarray, shape (n_a, n_b)
        The inner products ``a^T M b`` (their signs align the shapes).

    Examples
    --------
    >>> import numpy as np
    >>> mac, cross = mac_matrix(np.eye(3)[:, :2], np.array([[1.0], [1.0], [0.0]]))
    >>> mac.ravel().tolist(), cross.ravel().tolist()
    ([0.5, 0.5], [1.0, 1.0])
    """
    Mb = b if mass is None else mass @ b
    Ma = a if mass is None else mass @ a
    cross = np.asarray(a.T @ Mb)
    na = np.einsum("ij,ij->j", a, np.asarray(Ma))
    nb = np.einsum("ij,ij->j", b, np.asarray(Mb))
    denom = np.outer(na, nb)
    with np.errstate(divide="ignore", invalid="ignore"):
        mac = np.where(denom > 0, cross ** 2 / np.where(denom > 0, denom, 1.0), 0.0)
    return np.clip(mac, 0.0, 1.0), cross


def _sub(M, idx):
    if idx is None:
        return M
    if sp.issparse(M):
        return sp.csr_array(M)[idx][:, idx]
    return np.asarray(M)[np.ix_(idx, idx)]


def _common(labels_a, labels_b):
    """Index arrays of the DoFs common to two label lists (order of the first)."""
    pos_b = {lab: i for i, lab in enumerate(labels_b)}
    ia = [i for i, lab in enumerate(labels_a) if lab in pos_b]
    return np.array(ia, dtype=int), np.array([pos_b[labels_a[i]] for i in ia], dtype=int)


def track_modes(shapes: Sequence[np.ndarray], masses: Sequence | None, dof_labels: Sequence | None = None,
                times_s: Sequence[float] | None = None, freq_rad: Sequence[np.ndarray] | None = None,
                threshold: float = MAC_THRESHOLD, n_report: int | None = None) -> ModeTracking:
    """Track modes across an ordered sequence of frozen times by MAC between neighbouring times.

    Parameters
    ----------
    shapes : sequence of ndarray, each (n_dofs_k, n_modes_k)
        The modes at each time as columns (physical DoFs: part space, so
        that reduced models are compared on their recovered shapes), in
        ascending frequency.  Pass elastic modes only: the rigid modes are
        known by construction.
    masses : sequence of (n_dofs_k, n_dofs_k) matrices, or None
        Mass matrices (kg) that weight the MAC (see the module docstring);
        None for the unweighted MAC (unit-dependent: not recommended).
    dof_labels : sequence of sequences of str, optional
        Labels of each time's DoFs.  Needed when the DoF sets differ
        (a topology change); then the MAC uses the common DoFs.
    times_s : sequence of float, optional
        The times (s), for the reports.
    freq_rad : sequence of ndarray, optional
        The frequencies (rad/s) of each time's modes, for the crossing report.
    threshold : float
        Least MAC (0 < threshold <= 1) for a pair to be one mode.
    n_report : int, optional
        Only the lowest ``n_report`` modes of each time matter: a track that
        is never among them is dropped, and a loss is reported only for a mode
        among them (the modes above are a buffer that absorbs modes entering
        and leaving the computed set).  Default: every mode.

    Returns
    -------
    ModeTracking

    Raises
    ------
    FlexlvError
        If the inputs are inconsistent (counts, shapes, labels) or the threshold is not in (0, 1].

    Examples
    --------
    Two modes exchange their frequency order; the tracks follow the shapes:

    >>> import numpy as np
    >>> a = np.eye(3)[:, :2]
    >>> b = a[:, ::-1] * [1.0, -1.0]          # swapped order, one sign flipped
    >>> tr = track_modes([a, b], [np.eye(3), np.eye(3)])
    >>> tr.index.tolist(), tr.signs.tolist()
    ([[0, 1], [1, 0]], [[1.0, 1.0], [-1.0, 1.0]])
    """
    shapes = [np.asarray(s, dtype=float) for s in shapes]
    n_times = len(shapes)
    if n_times == 0:
        raise FlexlvError("track_modes: no frozen times given (shapes is empty)")
    if isinstance(threshold, bool) or not isinstance(threshold, (int, float)) or not 0 < threshold <= 1:
        raise FlexlvError(f"track_modes: threshold must be a MAC in (0, 1], got {threshold!r}")
    for k, s in enumerate(shapes):
        if s.ndim != 2:
            raise FlexlvError(f"track_modes: shapes[{k}] must be a 2-D array (DoFs x modes), got {s.ndim}-D")
        # no-mutate: added after the mutation triage (docs/mutation/tracking.md), so the mutant names still hold
        if not np.all(np.isfinite(s)):  # pragma: no mutate
            raise FlexlvError(f"track_modes: shapes[{k}] has non-finite entries (NaN or inf); give the mode shapes "
                              f"of a solved eigenproblem")
    if masses is not None and len(masses) != n_times:
        raise FlexlvError(f"track_modes: {len(masses)} mass matrices for {n_times} frozen times; give one per time")
    for k, s in enumerate(shapes):
        if masses is not None and masses[k].shape != (s.shape[0], s.shape[0]):
            raise FlexlvError(f"track_modes: masses[{k}] is {masses[k].shape}, shapes[{k}] has {s.shape[0]} DoFs")
    if dof_labels is not None:
        if len(dof_labels) != n_times:
            raise FlexlvError(f"track_modes: {len(dof_labels)} DoF label lists for {n_times} frozen times")
        dof_labels = [tuple(lab) for lab in dof_labels]
        for k, lab in enumerate(dof_labels):
            if len(lab) != shapes[k].shape[0]:
                raise FlexlvError(f"track_modes: dof_labels[{k}] has {len(lab)} labels for {shapes[k].shape[0]} DoFs")
    elif len({s.shape[0] for s in shapes}) > 1:
        raise FlexlvError("track_modes: the shapes have different DoF counts (a topology change); "
                          "give dof_labels so that the common DoFs can be matched")
    if times_s is not None:
        times_s = np.asarray(times_s, dtype=float)
        if times_s.shape != (n_times,):
            raise FlexlvError(f"track_modes: {times_s.size} times for {n_times} sets of shapes")
    if freq_rad is not None:
        freq_rad = [np.asarray(f, dtype=float) for f in freq_rad]
        if len(freq_rad) != n_times or any(f.shape != (s.shape[1],) for f, s in zip(freq_rad, shapes)):
            raise FlexlvError("track_modes: freq_rad must give one frequency per mode at every time")
    n_rep = [s.shape[1] if n_report is None else min(int(n_report), s.shape[1]) for s in shapes]

    def tk(k):
        return None if times_s is None else float(times_s[k])

    # tracks as growing lists: per track {time_index: (mode, sign, mac)}
    tracks: list[dict[int, tuple[int, float, float]]] = [{0: (j, 1.0, np.nan)} for j in range(shapes[0].shape[1])]
    owner = list(range(shapes[0].shape[1]))  # track of each mode at the previous time
    lost_raw, born_raw, topo = [], [], []
    for k in range(1, n_times):
        a, b = shapes[k - 1], shapes[k]
        ia = ib = None
        if dof_labels is not None and dof_labels[k] != dof_labels[k - 1]:
            ia, ib = _common(dof_labels[k - 1], dof_labels[k])
            topo.append(TopologyChange(k, tk(k), a.shape[0], b.shape[0], int(ia.size)))
            a, b = a[ia], b[ib]
        signs_prev = np.array([tracks[t][k - 1][1] for t in owner]) if owner else np.zeros(0)
        a = a * signs_prev
        if masses is None:
            M = None
        else:
            M = 0.5 * (_sub(masses[k - 1], ia) + _sub(masses[k], ib))
        if a.shape[1] and b.shape[1] and a.shape[0]:
            mac, cross = mac_matrix(a, b, M)
        else:
            mac = cross = np.zeros((a.shape[1], b.shape[1]))
        rows, cols = linear_sum_assignment(mac, maximize=True) if mac.size else (np.zeros(0, int),) * 2
        new_owner = [-1] * b.shape[1]
        for i, j in zip(rows, cols):
            if mac[i, j] >= threshold:
                t = owner[i]
                tracks[t][k] = (int(j), 1.0 if cross[i, j] >= 0 else -1.0, float(mac[i, j]))
                new_owner[j] = t
        matched_prev = {owner[i] for i, j in zip(rows, cols) if mac[i, j] >= threshold}
        assigned = {int(i): float(mac[i, j]) for i, j in zip(rows, cols)}
        for i, t in enumerate(owner):
            if t not in matched_prev:
                best = float(mac[i].max()) if mac.shape[1] else 0.0
                lost_raw.append((t, k - 1, i, best, k, assigned.get(i)))
        for j in range(b.shape[1]):
            if new_owner[j] < 0:
                tracks.append({k: (j, 1.0, np.nan)})
                new_owner[j] = len(tracks) - 1
                best = float(mac[:, j].max()) if mac.shape[0] else 0.0
                born_raw.append((new_owner[j], k, j, best))
        owner = new_owner

    # keep the tracks that are ever among the lowest n_report modes
    keep = [t for t, tr in enumerate(tracks) if any(j < n_rep[k] for k, (j, _, _) in tr.items())]
    new_id = {t: c for c, t in enumerate(keep)}
    labels = tuple(f"mode{c + 1}" for c in range(len(keep)))
    index = -np.ones((n_times, len(keep)), dtype=int)
    signs = np.zeros((n_times, len(keep)))
    macs = np.full((n_times, len(keep)), np.nan)
    for t in keep:
        for k, (j, s, m) in tracks[t].items():
            index[k, new_id[t]], signs[k, new_id[t]], macs[k, new_id[t]] = j, s, m
    topo_at = {c.time_index for c in topo}
    lost = []
    for t, k, i, best, k_next, got in lost_raw:
        if t in new_id and i < n_rep[k]:
            if best < threshold:
                why = f"best MAC {best:.3f} with any mode at the next time is below {threshold:g}"
            else:  # its best match is a better match of another mode
                why = (f"its best match (MAC {best:.3f}) is assigned to another mode that matches it better; "
                       f"what is left for it has MAC {got or 0.0:.3f} < {threshold:g}")
            if k_next in topo_at:
                why += " (MAC on the DoFs common across a topology change)"
            lost.append(TrackEvent("lost", new_id[t], labels[new_id[t]], k, tk(k), i, best, why))
    born = [TrackEvent("born", new_id[t], labels[new_id[t]], k, tk(k), j, best,
                       f"no mode at the previous time matches it (best MAC {best:.3f} < {threshold:g})")
            for t, k, j, best in born_raw if t in new_id]
    crossings = []
    if freq_rad is not None:
        for k in range(1, n_times):
            both = np.flatnonzero((index[k - 1] >= 0) & (index[k] >= 0))
            f0 = freq_rad[k - 1][index[k - 1, both]]
            f1 = freq_rad[k][index[k, both]]
            for p in range(both.size):
                for q in range(p + 1, both.size):
                    if (f0[p] - f0[q]) * (f1[p] - f1[q]) < 0:
                        crossings.append((k, labels[both[p]], labels[both[q]]))
    return ModeTracking(index=index, signs=signs, mac=macs, labels=labels, lost=tuple(lost), born=tuple(born),
                        topology_changes=tuple(topo), crossings=tuple(crossings), times_s=times_s,
                        threshold=float(threshold))
