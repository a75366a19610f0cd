"""Linear time-varying response between frozen-time state-space models.

A launch vehicle is analysed at frozen flight times ``t_k``: one
``control.StateSpace`` per time.  :func:`interpolated_response` simulates the
linear time-varying (LTV) system whose matrices are the frozen ones
interpolated linearly in time,

    x' = A(t) x + B(t) u,    y = C(t) x + D(t) u,
    A(t) = (1 - s) A_k + s A_{k+1},  s = (t - t_k) / (t_{k+1} - t_k)   (same for B, C, D),

with the input linear between samples (first-order hold, as
``control.forced_response``).

Integrator: per step (or per block of ``hold_s``) the exact first-order-hold
discretisation (the matrix exponential of the augmented matrix, as
``forced_response``; split into one small stacked exponential per uncoupled
block of A, e.g. 2 x 2 per mode of a modal plant) of the matrices at the
step's mid-time: the exponential midpoint rule, a second-order Magnus step.  Its global error is
O(h^2) in the step h (the tests measure the order 2.00).  A discretisation is
re-used while the matrices do not change, so a frozen run (all systems
equal) costs one exponential and is ``forced_response`` to round-off.  The
outputs are read at the samples with C(t), D(t) at the sample times.

For modal plants whose damping ratios are constant, A(t) of different times
commute (each 2x2 block ``[[0, w], [-w, -2 zeta w]]``), so the midpoint
exponential of A is exact for any ``hold_s`` within a segment; only
B(t) u(t) is approximated, to O(hold_s^2).

The LTV system depends on the realisation that is interpolated, not only on
the frozen transfer functions: with flexlv's modal states ``x = [omega eta;
eta']`` a varying omega drops the term ``omega' eta`` of ``d(omega eta)/dt``,
and the frozen modes drop the terms of the moving mode shapes (see
:mod:`flexlv.flight.direct`); both are of relative size ~``omega' / omega^2``,
small when the frequencies change slowly against their own period.  States
must mean the same thing at every frozen time: track and sign-align the
modes before building the frozen systems.
"""

from __future__ import annotations

from collections.abc import Sequence

import control
import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..errors import FlexlvError, check_time_grid
from ..plant import ModalPlant, modal_damping_coefficients
from ..threads import limit_blas_threads

__all__ = ["OUTSIDE_CHOICES", "frozen_modal_systems", "interpolated_response"]

#: What :func:`interpolated_response` does with times outside the frozen range.
OUTSIDE_CHOICES = ("refuse", "hold")
#: Relative slack (of the frozen time span) before a time counts as outside it.
_OUTSIDE_RTOL = 1e-9
#: Relative spread of the steps below which a grid is uniform (one step, one discretisation).
_UNIFORM_RTOL = 1e-9
#: Blocks up to this size (augmented) take the vectorised exponential.
_SMALL_EXPM = 16
_TAYLOR_DEGREE = 14
#: Blocks up to this size are stepped by explicit vector products (a 2 x 2 mode: 4 products).
_EXPLICIT_BLOCK = 3
#: Longest run of steps stepped before its states are turned into outputs (bounds the memory).
_CHUNK = 4096
#: Systems up to this many states are stepped by one dense product (fewer Python calls than blocks).
_DENSE_STEP = 32


def _check_systems(times_s, systems) -> tuple[np.ndarray, list]:
    times = np.asarray(times_s, dtype=float)
    if times.ndim != 1 or times.size < 1:
        raise FlexlvError("times_s must be a 1-D array of at least one frozen time (s)")
    if not np.all(np.isfinite(times)):
        raise FlexlvError("times_s contains non-finite values; give finite frozen times (s)")
    if np.any(np.diff(times) <= 0):
        k = int(np.flatnonzero(np.diff(times) <= 0)[0]) + 1
        raise FlexlvError(f"times_s must be strictly increasing: times_s[{k}] = {times[k]:g} s "
                          f"follows {times[k - 1]:g} s")
    systems = list(systems)
    if len(systems) != times.size:
        raise FlexlvError(f"systems: give one frozen system per frozen time ({times.size}), got {len(systems)}")
    ref = systems[0]
    for k, sys in enumerate(systems):
        if not isinstance(sys, control.StateSpace):
            raise FlexlvError(f"systems[{k}] must be a control.StateSpace, got {type(sys).__name__}")
        if not sys.isctime(strict=True):
            raise FlexlvError(f"systems[{k}] is a discrete-time system (dt = {sys.dt}); give continuous-time systems")
        # no-mutate: added after the mutation triage (docs/mutation/ltv.md), so the function's mutant names still hold
        if not all(np.all(np.isfinite(getattr(sys, x))) for x in "ABCD"):  # pragma: no mutate
            raise FlexlvError(f"systems[{k}] (t = {times[k]:g} s) has non-finite entries (NaN or inf) in its "
                              f"A, B, C or D matrix; give finite frozen systems")
        for what in ("state", "input", "output"):
            a, b = getattr(ref, f"{what}_labels"), getattr(sys, f"{what}_labels")
            if list(a) != list(b):
                if len(a) != len(b):
                    detail = f"{len(b)} {what}s instead of {len(a)}"
                else:
                    i = next(i for i, (x, y) in enumerate(zip(a, b)) if x != y)
                    detail = f"{what} {i} is {b[i]!r} instead of {a[i]!r}"
                raise FlexlvError(f"systems[{k}] (t = {times[k]:g} s) does not match systems[0]: {detail}; "
                                  f"every frozen system needs the same {what} labels in the same order "
                                  f"(align the modes first)")
    return times, systems


def _components(As: np.ndarray) -> list[np.ndarray]:
    """Groups of states that A couples (at any frozen time), as (n_groups, size) index arrays per size.

    A modal plant is block diagonal (2 x 2 per mode): its augmented matrix
    exponential splits into one small exponential per block, computed stacked.
    """
    pattern = sp.csr_array(np.any(As != 0, axis=0))
    n_comp, label = connected_components(pattern, directed=False)
    groups: dict[int, list[np.ndarray]] = {}
    for c in range(n_comp):
        idx = np.flatnonzero(label == c)
        groups.setdefault(idx.size, []).append(idx)
    return [np.array(g) for g in groups.values()]


def _small_expm(Z: np.ndarray) -> np.ndarray:
    """Stacked exponential of many small matrices (n_b, k, k), vectorised over the stack.

    Scaling and squaring with a degree-14 Taylor polynomial on ``Z / 2^s``
    (1-norm at most 1/2, remainder below 2^-15 / 15! ~ 2e-17), ``s`` per
    matrix; scipy's ``expm`` loops over a stack in Python, 30 us a matrix.
    """
    norm = np.abs(Z).sum(axis=1).max(axis=1)
    s = np.maximum(0, np.ceil(np.log2(np.maximum(norm, 1e-300) / 0.5))).astype(int)
    X = Z / (2.0 ** s)[:, None, None]
    eye = np.eye(Z.shape[1])
    E = eye + X / _TAYLOR_DEGREE
    for j in range(_TAYLOR_DEGREE - 1, 0, -1):
        E = eye + (X @ E) / j
    for i in range(int(s.max(initial=0))):
        sq = E @ E
        E = np.where((i < s)[:, None, None], sq, E)
    return E


def _foh(A_blocks: list[np.ndarray], B: np.ndarray, h: float, groups: list[np.ndarray]):
    """Exact first-order-hold discretisation (Ad blocks, Bd0, Bd1) over a step h, as forced_response.

    ``A_blocks[g]`` (n_b, k, k) are the blocks of A on ``groups[g]``; the
    returned Ad blocks are laid out the same way.

    ``expm([[A h, B h, 0], [0, 0, I], [0, 0, 0]])`` has the top row
    ``[e^{Ah}, phi1(Ah) B h, phi2(Ah) B h]`` (phi1 = sum X^j/(j+1)!, phi2 = sum
    X^j/(j+2)!).  Each group of equally sized uncoupled blocks of A takes one
    stacked exponential, of the augmented matrix with B (size k + 2m) or, when
    smaller, with the identity in place of B (size 3k: phi1 and phi2 themselves,
    then times B h), so that many inputs cost nothing extra.
    """
    n, m = B.shape
    Ad, Bd0, Bd1 = [], np.empty((n, m)), np.empty((n, m))
    for idx, A_b in zip(groups, A_blocks):
        n_b, k = idx.shape
        Ab = A_b * h
        Bb = B[idx] * h
        with_b = k + 2 * m <= 3 * k
        w = m if with_b else k
        Z = np.zeros((n_b, k + 2 * w, k + 2 * w))
        Z[:, :k, :k] = Ab
        Z[:, :k, k:k + w] = Bb if with_b else np.eye(k)
        Z[:, k:k + w, k + w:] = np.eye(w)
        E = _small_expm(Z) if k + 2 * w <= _SMALL_EXPM else sla.expm(Z)
        G0, G1 = E[:, :k, k:k + w], E[:, :k, k + w:]
        if not with_b:
            G0, G1 = G0 @ Bb, G1 @ Bb
        Ad.append(E[:, :k, :k])
        Bd1[idx] = G1
        Bd0[idx] = G0 - G1
    return Ad, Bd0, Bd1


class _Interpolant:
    """Matrices of the frozen systems, interpolated linearly in time (exact copies on frozen segments)."""

    def __init__(self, times: np.ndarray, systems: list):
        self.times = times
        self.A = np.array([np.asarray(s.A, dtype=float) for s in systems])
        self.groups = _components(self.A)
        # only the coupled blocks of A are interpolated: O(n) work per step for a modal plant, not O(n^2)
        self.A_blocks = [self.A[:, g[:, :, None], g[:, None, :]] for g in self.groups]
        self.B = np.array([np.asarray(s.B, dtype=float) for s in systems])
        self.C = np.array([np.asarray(s.C, dtype=float) for s in systems])
        self.D = np.array([np.asarray(s.D, dtype=float) for s in systems])
        n_seg = max(times.size - 1, 1)
        # a segment whose two ends are equal keeps its matrices bit for bit
        self.frozen = np.array([times.size == 1 or all(np.array_equal(X[k], X[k + 1]) for X in
                                                       (self.A, self.B, self.C, self.D)) for k in range(n_seg)])

    def locate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Segment index and fraction s in [0, 1] of each time (held constant beyond the ends)."""
        t = np.asarray(t, dtype=float)
        if self.times.size == 1:
            return np.zeros(t.shape, int), np.zeros(t.shape)
        j = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, self.times.size - 2)
        s = np.clip((t - self.times[j]) / (self.times[j + 1] - self.times[j]), 0.0, 1.0)
        return j, s

    def at(self, X: np.ndarray, j: int, s: float) -> np.ndarray:
        if self.frozen[j] or s == 0.0:
            return X[j]
        if s == 1.0:
            return X[j + 1]
        return (1.0 - s) * X[j] + s * X[j + 1]

    def blocks_at(self, j: int, s: float) -> list[np.ndarray]:
        return [self.at(Ab, j, s) for Ab in self.A_blocks]


def _check_inputs(U, n_inputs: int, n_times: int) -> np.ndarray:
    U = np.asarray(U, dtype=float)
    if U.ndim == 0:
        U = np.full((n_inputs, n_times), float(U))
    elif U.ndim == 1 and n_inputs == 1:
        U = U[None, :]
    if U.shape != (n_inputs, n_times):
        raise FlexlvError(f"inputs U must have shape (n_inputs, n_times) = ({n_inputs}, {n_times}), got {U.shape}")
    if not np.all(np.isfinite(U)):
        raise FlexlvError("inputs U contain non-finite values; give finite numbers")
    return U


def _step_blocks(T: np.ndarray, hold_s: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Block id of each step and the time at which each step's matrices are evaluated."""
    mid = 0.5 * (T[:-1] + T[1:])
    if hold_s is None:
        return np.arange(mid.size), mid
    if not np.isfinite(hold_s) or hold_s <= 0:
        raise FlexlvError(f"hold_s must be a positive duration (s) or None, got {hold_s!r}")
    block = np.floor((T[:-1] - T[0]) / hold_s + 1e-9).astype(int)
    # each block's matrices at the middle of the time the block spans
    first = np.r_[0, np.flatnonzero(np.diff(block)) + 1]
    last = np.r_[first[1:], mid.size]
    t_eval = np.empty(mid.size)
    for a, b in zip(first, last):
        t_eval[a:b] = 0.5 * (T[a] + T[b])
    return block, t_eval


@limit_blas_threads  # many small matrix exponentials and products: BLAS threads only cost
def interpolated_response(times_s, systems: Sequence[control.StateSpace], T, U=0.0, X0=0.0, *,
                          outside: str = "refuse", hold_s: float | None = None,
                          return_states: bool = True) -> control.TimeResponseData:
    """Response of the LTV system interpolated linearly between frozen-time systems.

    Parameters
    ----------
    times_s : array_like, shape (n_frozen,)
        Frozen times (s), strictly increasing; one is allowed (a time-invariant run).
    systems : sequence of control.StateSpace
        One continuous-time system per frozen time, all with the same state,
        input and output labels in the same order (states must mean the same
        thing at every time: align modal states, e.g. by MAC tracking, first).
    T : array_like, shape (n_times,)
        Strictly increasing time grid (s); need not be uniform.
    U : float or array_like, shape (n_inputs, n_times)
        Inputs at the samples of ``T`` (linear between samples); a 1-D array
        for one input, a scalar for a constant input.
    X0 : float or array_like, shape (n_states,)
        State at ``T[0]``.
    outside : {"refuse", "hold"}
        A time of ``T`` outside ``[times_s[0], times_s[-1]]`` is refused
        (default), or the end systems are held constant beyond the ends.
    hold_s : float, optional
        Hold the interpolated matrices constant over blocks of this duration
        (s, from ``T[0]``), evaluated at each block's mid-time: fewer matrix
        exponentials, error O(hold_s^2).  Default: re-evaluate at every step.
    return_states : bool
        Keep the states (n_states x n_times floats: 570 MB for the 506-state
        FEM plant over 140 s at 1 ms); False returns outputs only.

    Returns
    -------
    control.TimeResponseData
        Named outputs, states and inputs, addressable by label as
        python-control's (``resp.outputs["w_cg"]``, ``resp.states[...]``).

    Raises
    ------
    FlexlvError
        If the frozen times or systems do not match (different labels or
        sizes, a discrete-time system), the grid is bad, ``T`` leaves the
        frozen range with ``outside="refuse"``, or ``U``/``X0`` have the
        wrong shape.

    Examples
    --------
    Frozen (one system) it is ``control.forced_response``:

    >>> import control, numpy as np
    >>> sys = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]], inputs="u", outputs="y", states="x")
    >>> T = np.linspace(0.0, 1.0, 11)
    >>> r = interpolated_response([0.0], [sys], T, np.ones(11))
    >>> bool(np.allclose(r.outputs, control.forced_response(sys, T, np.ones(11)).outputs, atol=1e-14))
    True
    """
    times, systems = _check_systems(times_s, systems)
    if outside not in OUTSIDE_CHOICES:
        raise FlexlvError(f"outside must be one of {', '.join(OUTSIDE_CHOICES)}, got {outside!r}")
    T = check_time_grid(T, "T")
    if outside == "refuse" and times.size > 1:
        slack = _OUTSIDE_RTOL * (times[-1] - times[0])
        if T[0] < times[0] - slack or T[-1] > times[-1] + slack:
            raise FlexlvError(f"time grid T spans [{T[0]:g}, {T[-1]:g}] s, outside the frozen times "
                              f"[{times[0]:g}, {times[-1]:g}] s; add frozen systems there, or pass "
                              f"outside='hold' to hold the end systems")
    ref = systems[0]
    n, m = ref.nstates, ref.ninputs
    U = _check_inputs(U, m, T.size)
    x0 = np.asarray(X0, dtype=float)
    x = np.full(n, float(x0)) if x0.ndim == 0 else x0.copy()
    if x.shape != (n,) or not np.all(np.isfinite(x)):
        raise FlexlvError(f"X0 must be a scalar or a finite array of shape ({n},) (one value per state), "
                          f"got shape {x0.shape}")
    interp = _Interpolant(times, systems)
    groups = interp.groups
    block, t_eval = _step_blocks(T, hold_s)
    seg, frac = interp.locate(t_eval)
    h = np.diff(T)
    h_mean = (T[-1] - T[0]) / (T.size - 1)
    if np.abs(h - h_mean).max() <= _UNIFORM_RTOL * h_mean:
        # a uniform grid: one step for all (forced_response's dt), so one discretisation serves
        h = np.full(h.size, h_mean)

    # states in block order: group g holds its blocks' states contiguously, (n_b, k) row-major
    perm = np.concatenate([g.ravel() for g in groups])
    spans = np.cumsum([0] + [g.size for g in groups])
    Y = np.empty((ref.noutputs, T.size))
    X = np.empty((n, T.size)) if return_states else None
    jj, ss = interp.locate(T)

    def emit(samples: np.ndarray, Xs: np.ndarray) -> None:
        # outputs at the samples, with C(t), D(t) at the sample times
        if X is not None:
            X[:, samples] = Xs
        for jseg in np.unique(jj[samples]):
            sel = samples[jj[samples] == jseg]
            Xj = Xs[:, jj[samples] == jseg]
            lo = interp.C[jseg] @ Xj + interp.D[jseg] @ U[:, sel]
            if interp.frozen[jseg]:
                Y[:, sel] = lo
                continue
            sj = ss[sel]
            Y[:, sel] = (1.0 - sj) * lo + sj * (interp.C[jseg + 1] @ Xj + interp.D[jseg + 1] @ U[:, sel])

    emit(np.array([0]), x[:, None])
    xp = x[perm]
    cache_key, disc = None, None
    k = 0
    n_steps = h.size
    while k < n_steps:
        # a run: consecutive steps with the same block and step (one discretisation), at most _CHUNK long
        k1 = k + 1
        while k1 < n_steps and k1 - k < _CHUNK and block[k1] == block[k] and h[k1] == h[k]:
            k1 += 1
        j, s = int(seg[k]), float(frac[k])
        key = (j, 0.0 if interp.frozen[j] else s, h[k])
        if key != cache_key:
            B = interp.at(interp.B, j, key[1])
            coef, Bd0, Bd1 = _foh(interp.blocks_at(j, key[1]), B, h[k], groups)
            Ap = None
            if n <= _DENSE_STEP:  # small: one dense product per step, in block order
                Ap = np.zeros((n, n))
                for g, blocks in enumerate(coef):
                    lo, kk = spans[g], blocks.shape[1]
                    for b in range(blocks.shape[0]):
                        Ap[lo + b * kk:lo + (b + 1) * kk, lo + b * kk:lo + (b + 1) * kk] = blocks[b]
            disc = (Bd0[perm], Bd1[perm], coef, Ap)
            cache_key = key
        Bp0, Bp1, coef, Ap = disc
        Fp = np.ascontiguousarray((Bp0 @ U[:, k:k1] + Bp1 @ U[:, k + 1:k1 + 1]).T)  # (steps, n) block order
        Xp = np.empty((k1 - k, n))
        for i in range(k1 - k) if Ap is not None else ():
            xp = Ap @ xp + Fp[i]
            Xp[i] = xp
        for i in range(k1 - k) if Ap is None else ():
            nxt = Xp[i]
            for g, blocks in enumerate(coef):
                lo, hi = spans[g], spans[g + 1]
                kk = blocks.shape[1]
                xg = xp[lo:hi].reshape(-1, kk)
                if kk <= _EXPLICIT_BLOCK:
                    out = nxt[lo:hi].reshape(-1, kk)
                    for r in range(kk):
                        acc = blocks[:, r, 0] * xg[:, 0]
                        for c in range(1, kk):
                            acc += blocks[:, r, c] * xg[:, c]
                        out[:, r] = acc
                else:
                    nxt[lo:hi] = np.einsum("bij,bj->bi", blocks, xg).ravel()
            nxt += Fp[i]
            xp = nxt
        Xs = np.empty((n, k1 - k))
        Xs[perm] = Xp.T
        emit(np.arange(k + 1, k1 + 1), Xs)
        k = k1

    return control.TimeResponseData(
        T, Y, X, U, issiso=ref.issiso(), output_labels=list(ref.output_labels),
        state_labels=list(ref.state_labels) if return_states else None, input_labels=list(ref.input_labels), sysname=ref.name,
        title=f"Interpolated time-varying response of {ref.name} ({times.size} frozen times)",
        trace_types=["forced"], plot_inputs=True)


def frozen_modal_systems(modal_data, inputs: Sequence[str], outputs: Sequence[str], damping=0.01,
                         name: str = "frozen") -> tuple[np.ndarray, list[control.StateSpace]]:
    """Flexible modal plants at the frozen times from tracked, sign-aligned modal data.

    The glue between the frozen-time models and :func:`interpolated_response`:
    ``eta_i'' + 2 zeta omega_i eta_i' + omega_i^2 eta_i = G_i u``,
    ``y = S eta`` at each frozen time, states ``[omega eta; eta']`` named by
    the tracked mode labels (the realisation of :meth:`flexlv.plant.ModalPlant.to_statespace`).

    Parameters
    ----------
    modal_data : mapping
        ``times_s`` (n_k,), ``freq_rad`` (n_k, n_m) in rad/s, ``input_gain``
        (n_k, n_m, n_in) = Phi^T B per unit input, ``output_shape``
        (n_k, n_out, n_m) (displacement outputs), ``mode_labels`` (n_m,):
        the dictionary of ``FlightModels.aligned_modal_data``.
    inputs, outputs : sequence of str
        Names of the n_in inputs and n_out outputs.
    damping : float or sequence of float
        Modal damping ratio, one for all modes or one per tracked mode.
    name : str
        Prefix of the system names (``<name>_t<time>``).

    Returns
    -------
    times_s : ndarray (n_k,)
    systems : list of control.StateSpace

    Raises
    ------
    FlexlvError
        If a key is missing, the shapes disagree, a frequency is not finite
        and positive (a mode that does not exist at a time: drop it or track
        it), or the names do not match the sizes.

    Examples
    --------
    >>> data = {"times_s": [0.0, 10.0], "freq_rad": [[40.0], [44.0]], "input_gain": [[[1e-3]], [[1.1e-3]]],
    ...         "output_shape": [[[2e-3]], [[2.1e-3]]], "mode_labels": ["bending1"]}
    >>> times, systems = frozen_modal_systems(data, ["delta"], ["w_nose"])
    >>> systems[1].state_labels
    ['omega_eta_bending1', 'etadot_bending1']
    """
    missing = [k for k in ("times_s", "freq_rad", "input_gain", "output_shape", "mode_labels") if k not in modal_data]
    if missing:
        raise FlexlvError(f"modal_data lacks {', '.join(missing)}; give the dict of FlightModels.aligned_modal_data")
    times = np.asarray(modal_data["times_s"], dtype=float)
    freq = np.asarray(modal_data["freq_rad"], dtype=float)
    gain = np.asarray(modal_data["input_gain"], dtype=float)
    shape = np.asarray(modal_data["output_shape"], dtype=float)
    labels = tuple(str(x) for x in modal_data["mode_labels"])
    n_k, n_m = times.size, len(labels)
    inputs, outputs = list(inputs), list(outputs)
    expect = {"freq_rad": (freq, (n_k, n_m)), "input_gain": (gain, (n_k, n_m, len(inputs))),
              "output_shape": (shape, (n_k, len(outputs), n_m))}
    for key, (arr, want) in expect.items():
        if arr.shape != want:
            raise FlexlvError(f"modal_data[{key!r}] has shape {arr.shape}, expected {want} "
                              f"(n_times, n_modes, inputs {inputs}, outputs {outputs})")
    if not np.all(np.isfinite(freq) & (freq > 0)):
        k, m = np.argwhere(~(np.isfinite(freq) & (freq > 0)))[0]
        raise FlexlvError(f"modal_data['freq_rad'] of mode {labels[m]!r} at t = {times[k]:g} s is {freq[k, m]!r}: "
                          f"a mode missing at a frozen time cannot be interpolated; drop it from the tracked set")
    # no-mutate: added after the mutation triage (docs/mutation/ltv.md), so the function's mutant names still hold
    for key, arr in (("input_gain", gain), ("output_shape", shape)):  # pragma: no mutate
        if not np.all(np.isfinite(arr)):  # pragma: no mutate
            raise FlexlvError(f"modal_data[{key!r}] has non-finite entries (NaN or inf) at t = "
                              f"{times[np.argwhere(~np.isfinite(arr))[0][0]]:g} s; give finite mode shapes and gains")
    systems = []
    for k in range(n_k):
        damp = modal_damping_coefficients(np.r_[0.0, freq[k]], 1, np.r_[damping] if np.ndim(damping) else damping)[1:]
        mp = ModalPlant(freq_rad=freq[k], damp=damp, B=gain[k], C=shape[k], order=np.zeros(len(outputs), int),
                        n_rigid=0, input_names=tuple(inputs), output_names=tuple(outputs), mode_labels=labels,
                        method=name)
        systems.append(mp.to_statespace(name=f"{name}_t{times[k]:g}".replace(".", "p")))
    return times, systems
