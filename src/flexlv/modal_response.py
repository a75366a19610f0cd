"""Exact modal time and frequency responses (the fast path).

A structural plant with modal (or Rayleigh) damping decouples into scalar
modes ``eta'' + c eta' + omega^2 eta = f(t)``.  Each mode is discretised
exactly for an input that is linear between samples -- the first-order hold
that ``control.forced_response`` assumes -- and its recurrence is one real
all-pole filter run by ``scipy.signal.lfilter`` in C: no Python loop over
time steps, O(modes x steps) work instead of the O(states^2 x steps) of
stepping the dense state-space model.  Rigid modes
(``omega = c = 0``) are integrated in closed form by cumulative sums.

We hand-write this although python-control has ``forced_response`` and
``frequency_response``, for speed; the tests check both against those to
1e-8 relative.
"""

from __future__ import annotations

import control
import numpy as np
import scipy.linalg as sla
from scipy.signal import lfilter

from .errors import FlexlvError, check_time_grid
from .plant import ModalPlant, modal_plant

__all__ = ["modal_forced_response", "modal_frequency_response", "modal_time_response",
           "modal_frf", "UNIFORM_RTOL"]

#: Relative tolerance on the spacing of a time grid treated as uniform.
UNIFORM_RTOL = 1e-9
#: Modes processed together: bounds the (block x n_steps) temporaries.
_BLOCK = 32


def _uniform_step(T: np.ndarray) -> float:
    T = check_time_grid(T, "T")
    d = np.diff(T)
    h = (T[-1] - T[0]) / (T.size - 1)
    if np.abs(d - h).max() > UNIFORM_RTOL * h:
        raise FlexlvError(
            f"the modal response needs a uniform time grid (steps here range from {d.min():g} to {d.max():g} s); "
            f"resample the input on np.linspace(T[0], T[-1], n) or use control.forced_response"
        )
    return float(h)


def _foh_matrices(freq_rad: np.ndarray, damp: np.ndarray, h: float):
    """Exact first-order-hold discretisation of every mode, stacked.

    ``s_{k+1} = Phi s_k + P f_k + Q f_{k+1}`` with ``s = [eta, eta']``, from one
    matrix exponential of the augmented system (Van Loan) per mode.
    """
    n = freq_rad.size
    Z = np.zeros((n, 4, 4))
    Z[:, 0, 1] = 1.0
    Z[:, 1, 0] = -freq_rad**2
    Z[:, 1, 1] = -damp
    Z[:, 1, 2] = 1.0
    Z[:, 2, 3] = 1.0 / h  # input ramp: f(t) = f_k + (f_{k+1} - f_k) t / h
    E = sla.expm(Z * h)
    Phi = E[:, :2, :2]
    G0 = E[:, :2, 2]
    G1 = E[:, :2, 3]
    return Phi, G0 - G1, G1


def _recurrence_coefficients(Phi: np.ndarray, P: np.ndarray, Q: np.ndarray):
    """Real second-order recurrence of each mode, and its start from rest.

    With ``g = Phi Q + P`` and ``N = adj(zI - Phi) - zI``, the state is
    ``s_k = g u_{k-1} + N g u_{k-2} + Q f_k`` where ``u`` is the all-pole
    filter ``u_k + a1 u_{k-1} + a2 u_{k-2} = f_k`` of the modal force f
    (``a1 = -trace Phi``, ``a2 = det Phi``).  Starting from rest,
    ``s_0 = 0`` fixes the two past values ``u_{-1}, u_{-2}`` per unit f_0.
    """
    a1 = -(Phi[:, 0, 0] + Phi[:, 1, 1])
    a2 = Phi[:, 0, 0] * Phi[:, 1, 1] - Phi[:, 0, 1] * Phi[:, 1, 0]
    g = np.einsum("mij,mj->mi", Phi, Q) + P
    Nmat = np.empty_like(Phi)
    Nmat[:, 0, 0] = -Phi[:, 1, 1]
    Nmat[:, 0, 1] = Phi[:, 0, 1]
    Nmat[:, 1, 0] = Phi[:, 1, 0]
    Nmat[:, 1, 1] = -Phi[:, 0, 0]
    Ng = np.einsum("mij,mj->mi", Nmat, g)
    # [g, N g] [u_-1, u_-2]^T = -Q f_0, per unit f_0
    past = np.linalg.solve(np.stack([g, Ng], axis=2), -Q[..., None])[..., 0]
    return a1, a2, g, Ng, past


def modal_time_response(mp: ModalPlant, T: np.ndarray, U: np.ndarray) -> np.ndarray:
    """Outputs (n_outputs, n_steps) of a modal plant for inputs U on a uniform grid T.

    Zero initial state at ``T[0]``; the input is linear between samples.
    Each mode costs one real all-pole ``lfilter`` pass; the numerator taps
    and the output projection are applied block-wise by matrix products, so
    no (modes x steps) array larger than one block is ever formed.

    Parameters
    ----------
    mp : ModalPlant
        The plant in modal coordinates (frequencies in rad/s, damping
        coefficients in 1/s, output orders 0/1/2).
    T : array_like, shape (n_steps,)
        Uniform, strictly increasing time grid (s).
    U : array_like, shape (n_inputs, n_steps)
        Inputs at the samples of ``T``, in the plant's input units (a 1-D
        array is taken as one input).

    Returns
    -------
    ndarray, shape (n_outputs, n_steps)
        Outputs at the samples of ``T``, in the order of ``mp.output_names``.

    Raises
    ------
    FlexlvError
        If ``T`` is not a strictly increasing, uniform grid (to
        ``UNIFORM_RTOL``), or ``U`` does not have the shape above.

    Examples
    --------
    A rigid mode under a unit force moves as t^2 / 2:

    >>> from flexlv.plant import ModalPlant
    >>> mp = ModalPlant(freq_rad=np.array([0.0]), damp=np.array([0.0]), B=np.array([[1.0]]),
    ...                 C=np.array([[1.0]]), order=np.array([0]), n_rigid=1, input_names=("f",),
    ...                 output_names=("eta",), mode_labels=("rigid",), method="toy")
    >>> T = np.linspace(0.0, 1.0, 11)
    >>> bool(np.allclose(modal_time_response(mp, T, np.ones((1, 11)))[0], T**2 / 2, atol=1e-14))
    True
    """
    h = _uniform_step(T)
    U = np.atleast_2d(np.asarray(U, dtype=float))
    if U.shape != (len(mp.input_names), np.size(T)):
        raise FlexlvError(f"inputs U must have shape (n_inputs, n_times) = ({len(mp.input_names)}, {np.size(T)}), "
                          f"got {U.shape}")
    n_steps = U.shape[1]
    order = mp.order
    # eta'' = f - c eta' - omega^2 eta: acceleration rows read (f, eta', eta)
    Cd = mp.C * (order == 0)[:, None] - mp.C * (order == 2)[:, None] * (mp.freq_rad**2)[None, :]
    Cv = mp.C * (order == 1)[:, None] - mp.C * (order == 2)[:, None] * mp.damp[None, :]
    Ca = mp.C * (order == 2)[:, None]
    Y = (Ca @ mp.B) @ U
    rigid = (mp.freq_rad == 0) & (mp.damp == 0)
    flex = np.flatnonzero(~rigid)
    if flex.size:
        Phi, P, Q = _foh_matrices(mp.freq_rad[flex], mp.damp[flex], h)
        a1, a2, g, Ng, past = _recurrence_coefficients(Phi, P, Q)
        # the Q f_k term of every mode at once: (C Q B) U
        Y += ((Cd[:, flex] * Q[:, 0]) + (Cv[:, flex] * Q[:, 1])) @ mp.B[flex] @ U
        n_out = Y.shape[0]

        # two leading samples start each filter from rest with the right past
        # values: from zero history, inputs (u_-2, u_-1 + a1 u_-2) make the
        # all-pole filter output u_-2, u_-1 -- no lfiltic, no zi
        U_pad = np.zeros((U.shape[0], n_steps + 2))
        U_pad[:, 2:] = U
        n_out = Y.shape[0]
        # buffers reused by every block: fresh 40 MB arrays cost more in page
        # faults than the products that fill them
        F_buf = np.empty((_BLOCK, n_steps + 2))
        Z_buf = np.empty((2 * n_out, n_steps + 2))
        for start in range(0, flex.size, _BLOCK):
            j = np.arange(start, min(start + _BLOCK, flex.size))
            blk = flex[j]
            F = F_buf[:j.size]
            np.matmul(mp.B[blk], U_pad, out=F)
            u_m1 = past[j, 0] * F[:, 2]
            u_m2 = past[j, 1] * F[:, 2]
            F[:, 0] = u_m2
            F[:, 1] = u_m1 + a1[j] * u_m2
            for r, m in enumerate(j):
                F[r] = lfilter([1.0], [1.0, a1[m], a2[m]], F[r])
            W = np.vstack([Cd[:, blk] * g[j, 0] + Cv[:, blk] * g[j, 1],
                           Cd[:, blk] * Ng[j, 0] + Cv[:, blk] * Ng[j, 1]])
            # one product on the contiguous block, the shifts on the small result
            np.matmul(W, F, out=Z_buf)
            Y += Z_buf[:n_out, 1:n_steps + 1]
            Y += Z_buf[n_out:, :n_steps]
    for m in np.flatnonzero(rigid):
        f = mp.B[m] @ U
        # exact double integration of a piecewise-linear force from rest
        etad = np.concatenate([[0.0], np.cumsum(0.5 * h * (f[:-1] + f[1:]))])
        eta = np.concatenate([[0.0], np.cumsum(h * etad[:-1] + h * h * (f[:-1] / 3 + f[1:] / 6))])
        Y += np.outer(Cd[:, m], eta) + np.outer(Cv[:, m], etad)
    return Y


def modal_forced_response(model, T, U, inputs=None, outputs=None, damping=None, rigid_body: bool = True,
                          n_modes: int | None = None, prune: bool = True) -> control.TimeResponseData:
    """Exact modal time response of a structural model (fast ``forced_response``).

    Parameters
    ----------
    model : StructuralModel
    T : array_like
        Uniform, increasing time grid (s).  A non-uniform grid is refused.
    U : array_like, shape (n_inputs, n_times)
        Inputs, linear between samples (first-order hold, as
        ``control.forced_response``).
    inputs, outputs, damping, rigid_body, n_modes
        As :func:`flexlv.plant`.
    prune : bool
        Skip the modes that no input excites or no output sees
        (:meth:`~flexlv.plant.ModalPlant.pruned`).

    Returns
    -------
    control.TimeResponseData
        Zero initial state; outputs and inputs named as the plant's.

    Examples
    --------
    >>> import numpy as np, flexlv
    >>> dc = flexlv.reduce(flexlv.paper_vehicle(), "double-compatible")
    >>> T = np.linspace(0, 1, 1001); U = np.ones((1, T.size))
    >>> r = flexlv.modal_forced_response(dc, T, U, inputs=["delta"], outputs=["w_nose"], rigid_body=False)
    >>> r.outputs.shape
    (1001,)
    """
    mp = modal_plant(model, inputs, outputs, damping, rigid_body, n_modes)
    if prune:
        mp = mp.pruned()
    T = np.asarray(T, dtype=float)
    U = np.asarray(U, dtype=float)
    if U.ndim == 1:
        U = U[None, :]
    Y = modal_time_response(mp, T, U)
    return control.TimeResponseData(T, Y, None, U, output_labels=list(mp.output_names),
                                    input_labels=list(mp.input_names), sysname=mp.system_name,
                                    issiso=(len(mp.input_names) == 1 and len(mp.output_names) == 1))


def modal_frf(mp: ModalPlant, omega: np.ndarray) -> np.ndarray:
    """Complex FRF (n_outputs, n_inputs, n_freq) by modal superposition, O(modes) per frequency.

    ``H(jw) = (jw)^order C diag(1 / (omega_i^2 - w^2 + j w c_i)) B``; the modal
    residues ``C_oi B_ij`` are formed once and applied to the real and
    imaginary parts of the modal receptances by two real matrix products.

    Parameters
    ----------
    mp : ModalPlant
        The plant in modal coordinates (frequencies in rad/s, damping
        coefficients in 1/s, output orders 0/1/2).
    omega : array_like, shape (n_freq,)
        Frequencies (rad/s), not checked (a rigid mode is infinite at 0).

    Returns
    -------
    ndarray of complex, shape (n_outputs, n_inputs, n_freq)
        Frequency response ``H(j omega)`` in output units per input unit.

    Examples
    --------
    At resonance a mode of omega_1 = 2 rad/s and c = 0.4 1/s responds as
    1 / (j omega_1 c):

    >>> from flexlv.plant import ModalPlant
    >>> mp = ModalPlant(freq_rad=np.array([2.0]), damp=np.array([0.4]), B=np.array([[1.0]]),
    ...                 C=np.array([[1.0]]), order=np.array([0]), n_rigid=0, input_names=("f",),
    ...                 output_names=("eta",), mode_labels=("mode 1",), method="toy")
    >>> complex(modal_frf(mp, np.array([2.0]))[0, 0, 0])
    -1.25j
    """
    omega = np.asarray(omega, dtype=float)
    s = 1j * omega
    # rigid modes of the free-flying plant: a double pole at s = 0 (infinite at omega = 0, as it is)
    R = 1.0 / (mp.freq_rad[:, None] ** 2 + mp.damp[:, None] * s[None, :] + s[None, :] ** 2)  # (modes, freq)
    n_out, n_in = mp.C.shape[0], mp.B.shape[1]
    residues = (mp.C[:, None, :] * mp.B.T[None, :, :]).reshape(n_out * n_in, -1)  # (o*i, modes)
    G = (residues @ R.real + 1j * (residues @ R.imag)).reshape(n_out, n_in, omega.size)
    return G * (s[None, None, :] ** mp.order[:, None, None])


def modal_frequency_response(model, omega, inputs=None, outputs=None, damping=None, rigid_body: bool = True,
                             n_modes: int | None = None) -> control.FrequencyResponseData:
    """FRF of a structural model by modal superposition (fast ``frequency_response``).

    Parameters
    ----------
    model : StructuralModel
    omega : array_like
        Frequencies (rad/s).
    inputs, outputs, damping, rigid_body, n_modes
        As :func:`flexlv.plant`.

    Returns
    -------
    control.FrequencyResponseData
    """
    mp = modal_plant(model, inputs, outputs, damping, rigid_body, n_modes).pruned()
    omega = np.asarray(omega, dtype=float)
    if omega.ndim != 1 or np.any(~np.isfinite(omega)) or np.any(omega < 0):
        raise FlexlvError("omega must be a 1-D array of non-negative frequencies (rad/s)")
    H = modal_frf(mp, omega)
    return control.FrequencyResponseData(H, omega, inputs=list(mp.input_names), outputs=list(mp.output_names),
                                         name=mp.system_name)
