"""Second-order structural model -> python-control state-space plant.

States are modal coordinates of the model's mass-normalised modes,
``x = [omega eta; eta_dot]`` (each elastic displacement scaled by its
frequency: a balanced realisation, see
:meth:`ModalPlant.state_space_matrices`), so that modal and Rayleigh damping
are exact and diagonal;
``coordinates="physical"`` gives ``x = [q; q_dot]`` instead, for checks.  The
free-flying plant keeps the three rigid-body modes (six poles at the origin);
the flexible plant (``rigid_body=False``) is the paper's flexible vibration
equation, Eqs. (28)-(32): the load is projected by ``I - M T_g T_g^T`` so that
it has no rigid-body component, and the rigid coordinates are dropped.

Signals are named: inputs ``F1_lat, F1_ax, ...`` (transverse and axial thrust
components of each engine, N) and ``delta`` (all engines gimballed together,
small angle, at nominal thrust, rad); outputs ``<quantity>_<station>`` with
quantity ``w, u, theta`` (m, m, rad), their rates ``wdot, udot, thetadot`` and
accelerations ``wddot, uddot, thetaddot``, and station a named station
(``gimbal, joint_lower, joint_upper, cg, nose``) or ``z<metres>`` on the main
part.  python-control refuses a ``.`` in a signal name, so a fractional
station is spelled with ``p`` for the decimal point: ``w_z30p5`` is the
transverse displacement at z = 30.5 m.  The natural spelling ``w_z30.5`` is
accepted wherever an output is named and becomes ``w_z30p5`` in the returned
system's output names (:func:`signal_name`).  ``wbar_vehicle`` and ``ubar_vehicle`` are the
mass-weighted mean transverse and axial displacements of the whole vehicle,
the displacement of the mass centre of Eq. (27).

Each plant's system name is derived from the model, the method, the signals
and the plant kind (:func:`system_name`), e.g.
``double-compatible_delta_to_w_nose_flexible``, so that plants of one model
interconnect without duplicate-name warnings; long names end in a short
stable hash of the signal lists instead.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import control
import numpy as np

from .damping import Rayleigh, modal_damping_coefficients
from .errors import FlexlvError
from .model import StructuralModel

__all__ = ["output_rows", "Rayleigh", "ModalPlant", "modal_plant", "plant", "modal_damping_coefficients",
           "inertia_relief_projector", "signal_name", "system_name", "DEFAULT_STATIONS", "QUANTITY_UNITS",
           "MINIMAL_RTOL"]

#: Stations of the default outputs.
DEFAULT_STATIONS = ("gimbal", "joint_lower", "joint_upper", "cg", "nose")
#: Relative coupling below which ``minimal=True`` drops a mode (see :meth:`ModalPlant.pruned`).
MINIMAL_RTOL = 1e-12
#: System names longer than this end in a hash of the signal lists instead.
_MAX_NAME = 64
#: Units of every output quantity.
QUANTITY_UNITS = {
    "w": "m", "u": "m", "theta": "rad",
    "wdot": "m/s", "udot": "m/s", "thetadot": "rad/s",
    "wddot": "m/s^2", "uddot": "m/s^2", "thetaddot": "rad/s^2",
}


def inertia_relief_projector(model: StructuralModel) -> np.ndarray:
    """The paper's ``I - M T_g T_g^T`` (Eq. 32), in model coordinates.

    Applied to a load, it removes the part that accelerates the vehicle as a
    rigid body: ``T_g^T (I - M T_g T_g^T) F = 0`` for mass-normalised T_g.

    Parameters
    ----------
    model : StructuralModel
        FEM or reduced model; its exact rigid-body modes are used when it can
        represent them, else its eigen-solution's rigid modes.

    Returns
    -------
    ndarray, shape (n_dofs, n_dofs)
    """
    Tg = model.rigid_body_modes()
    if Tg is None:  # a model without the vehicle's rigid motions: its eigen-solution's rigid modes
        basis = model.modal_analysis(min(model.n_dofs, 10))
        Tg = basis.shapes[:, :basis.n_rigid]
    return np.eye(model.n_dofs) - np.asarray(model.M @ Tg) @ Tg.T


#: Whole-vehicle outputs: mass-weighted mean displacements (Eq. 27).
MEAN_OUTPUTS = {"wbar_vehicle": "w", "ubar_vehicle": "u"}


def signal_name(name: str) -> str:
    """The python-control spelling of an output name: ``w_z30.5`` -> ``w_z30p5``.

    Only the decimal point of a ``z<metres>`` station is rewritten; every
    other name is returned unchanged.

    Parameters
    ----------
    name : str
        Output name as the user typed it.

    Returns
    -------
    str

    Examples
    --------
    >>> signal_name("w_z30.5"), signal_name("theta_nose")
    ('w_z30p5', 'theta_nose')
    """
    q, sep, station = str(name).partition("_")
    if sep and station.startswith("z") and "." in station:
        return f"{q}_{station.replace('.', 'p')}"
    return str(name)


def system_name(method: str, inputs: Sequence[str], outputs: Sequence[str], kind: str) -> str:
    """Name of a plant: ``<method>_<inputs>_to_<outputs>_<kind>``, hashed when long.

    Parameters
    ----------
    method : str
        The model's method (``fem``, ``double-compatible``...).
    inputs, outputs : sequence of str
        Signal names, joined by ``+``.
    kind : str
        ``flexible``, ``free`` (free-flying) or ``physical``.

    Returns
    -------
    str
        At most 64 characters; above that ``<method>_<n_in>in_<n_out>out_<kind>_<hash>``
        with an 8-hex-digit BLAKE2 hash of the signal lists (stable across runs).
    """
    full = f"{method}_{'+'.join(inputs)}_to_{'+'.join(outputs)}_{kind}"
    if len(full) <= _MAX_NAME:
        return full
    import hashlib
    digest = hashlib.blake2b(full.encode(), digest_size=4).hexdigest()
    return f"{method}_{len(inputs)}in_{len(outputs)}out_{kind}_{digest}"


def _parse_output(name: str) -> tuple[str, str, int]:
    if name in MEAN_OUTPUTS:
        return MEAN_OUTPUTS[name], "mean", 0
    q, sep, station = name.partition("_")
    if not sep or q not in QUANTITY_UNITS or not station:
        raise FlexlvError(
            f"unknown output {name!r}: outputs are <quantity>_<station>, quantity one of "
            f"{', '.join(QUANTITY_UNITS)}, station a named station or z<metres> (e.g. w_nose, theta_z30), "
            f"or {' / '.join(MEAN_OUTPUTS)} (mass-weighted mean displacement, Eq. 27)"
        )
    base = q.removesuffix("ddot").removesuffix("dot") if q not in ("u", "w", "theta") else q
    order = 2 if q.endswith("ddot") else 1 if q.endswith("dot") else 0
    if station.startswith("z"):
        try:
            station = float(station[1:].replace("p", "."))
        except ValueError:
            pass
    return base, station, order


@dataclass(frozen=True)
class ModalPlant:
    """A structural plant in modal coordinates (the numbers behind :func:`plant`).

    ``eta_i'' + c_i eta_i' + omega_i^2 eta_i = B_i u`` and
    ``y = C_out (d/dt)^order eta``.

    Attributes
    ----------
    freq_rad : ndarray (n_modes,)
        Natural frequencies (rad/s), rigid modes (if kept) first.
    damp : ndarray (n_modes,)
        Modal damping coefficients ``c_i = 2 zeta_i omega_i`` (1/s).
    B : ndarray (n_modes, n_inputs)
        Modal input matrix.
    C : ndarray (n_outputs, n_modes)
        Modal output matrix (displacement-like rows).
    order : ndarray of int (n_outputs,)
        0 displacement, 1 rate, 2 acceleration, per output.
    n_rigid : int
        Rigid modes kept in the plant (0 for the flexible plant).
    input_names, output_names, mode_labels : tuple of str
    method : str
        The structural model's method.
    """

    freq_rad: np.ndarray
    damp: np.ndarray
    B: np.ndarray
    C: np.ndarray
    order: np.ndarray
    n_rigid: int
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    mode_labels: tuple[str, ...]
    method: str

    @property
    def n_modes(self) -> int:
        return self.freq_rad.size

    @property
    def damping_ratio(self) -> np.ndarray:
        """zeta_i = c_i / (2 omega_i) (NaN for rigid modes)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.freq_rad > 0, self.damp / (2 * np.where(self.freq_rad > 0, self.freq_rad, 1)), np.nan)

    def mode_poles(self) -> np.ndarray:
        """One pole per mode (1/s): ``-c_i/2 + j sqrt(omega_i^2 - c_i^2/4)``, the upper-half-plane one.

        With ``c_i = 2 zeta_i omega_i`` this is ``-zeta wn + j wn sqrt(1 - zeta^2)``; the
        plant's other pole of the mode is its conjugate (a rigid mode: a double pole at 0).
        """
        disc = np.sqrt((self.freq_rad**2 - (self.damp / 2) ** 2).astype(complex))
        return -self.damp / 2 + 1j * disc

    def pruned(self, rtol: float = MINIMAL_RTOL) -> "ModalPlant":
        """The same plant without the modes that no input excites or no output sees.

        A mode is dropped when ``|C_i| |B_i| <= rtol * max_j |C_j| |B_j|``
        (column and row norms): e.g. the axial modes in a lateral path.  The
        transfer function changes by at most that fraction of the largest
        modal residue, and the state dimension (hence the cost of slycot's
        H-infinity norm, cubic in it) shrinks.

        Parameters
        ----------
        rtol : float
            Relative coupling below which a mode is dropped (default :data:`MINIMAL_RTOL`).

        Returns
        -------
        ModalPlant
        """
        coupling = np.linalg.norm(self.C, axis=0) * np.linalg.norm(self.B, axis=1)
        keep = coupling > rtol * coupling.max() if coupling.size and coupling.max() > 0 else np.ones(self.n_modes, bool)
        keep[: self.n_rigid] = True  # rigid modes stay: they carry the free-flying poles
        idx = np.flatnonzero(keep)
        return ModalPlant(self.freq_rad[idx], self.damp[idx], self.B[idx], self.C[:, idx], self.order,
                          self.n_rigid, self.input_names, self.output_names,
                          tuple(self.mode_labels[i] for i in idx), self.method)

    @property
    def state_scale(self) -> np.ndarray:
        """Scale of each mode's first state: omega_i for elastic modes, 1 for rigid ones."""
        return np.where(self.freq_rad > 0, self.freq_rad, 1.0)

    def state_space_matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """A, B, C, D of the first-order form with ``x = [omega eta; eta_dot]``.

        Each elastic mode's displacement state is scaled by its frequency,
        so that both states of a mode have the same size and A holds
        ``+-omega_i`` instead of ``omega_i^2`` and 1: a balanced realisation.
        With it python-control's frequency response (slycot's Hessenberg
        method) of the 500-state FEM plant is accurate to ~1e-12 instead of
        ~1e-6.  Rigid modes keep ``eta``.
        """
        n = self.n_modes
        w = self.state_scale
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.diag(w)
        A[n:, :n] = -np.diag(self.freq_rad**2 / w)
        A[n:, n:] = -np.diag(self.damp)
        Bss = np.vstack([np.zeros_like(self.B), self.B])
        Css = np.zeros((self.C.shape[0], 2 * n))
        D = np.zeros((self.C.shape[0], self.B.shape[1]))
        for k, o in enumerate(self.order):
            if o == 0:
                Css[k, :n] = self.C[k] / w
            elif o == 1:
                Css[k, n:] = self.C[k]
            else:
                Css[k, :n] = -self.C[k] * self.freq_rad**2 / w
                Css[k, n:] = -self.C[k] * self.damp
                D[k] = self.C[k] @ self.B
        return A, Bss, Css, D

    def state_labels(self) -> list[str]:
        """``omega_eta_<mode>`` (elastic) or ``eta_<mode>`` (rigid), then ``etadot_<mode>``."""
        first = [f"{'omega_eta' if w > 0 else 'eta'}_{l}" for w, l in zip(self.freq_rad, self.mode_labels)]
        return first + [f"etadot_{l}" for l in self.mode_labels]

    def to_statespace(self, name: str | None = None) -> control.StateSpace:
        """The python-control plant with named inputs, outputs and states.

        Parameters
        ----------
        name : str, optional
            System name (default: :attr:`system_name`, unique per model, method and signals).

        Returns
        -------
        control.StateSpace
        """
        A, B, C, D = self.state_space_matrices()
        return control.ss(A, B, C, D, inputs=list(self.input_names), outputs=list(self.output_names),
                          states=self.state_labels(), name=name or self.system_name)

    @property
    def system_name(self) -> str:
        """The derived system name (:func:`system_name`)."""
        return system_name(self.method, self.input_names, self.output_names,
                           "free" if self.n_rigid else "flexible")

    def dc_gain(self) -> np.ndarray:
        """Static gain (n_outputs, n_inputs) of the elastic modes.

        For the flexible plant this is the inertia-relief static deflection
        per unit load, ``C Omega^-2 B``; rate and acceleration outputs have
        zero static gain (their feed-through cancels at steady state).
        """
        e = slice(self.n_rigid, None)
        static = (self.C[:, e] / self.freq_rad[e]**2) @ self.B[e]
        return np.where((self.order == 0)[:, None], static, 0.0)


def _output_row(model: StructuralModel, quantity: str, station) -> np.ndarray:
    """Row reading ``quantity`` at ``station``, or the mass-weighted mean (Eq. 27)."""
    if station == "mean":
        parts = model.parts
        shape = parts.rigid_body_shapes()[:, 1 if quantity == "w" else 0]
        weights = parts.M @ shape
        return (weights / (shape @ weights)) @ model.recovery
    return model.output_matrix(quantity, station)


def _select_inputs(model: StructuralModel, inputs: Sequence[str] | None, project: np.ndarray | None):
    Bq, names = model.engine_loads()
    if project is not None:
        Bq = project @ Bq
    cols = {n: Bq[:, k] for k, n in enumerate(names)}
    thrust = {e.name: e.thrust_N for e in model.vehicle.engines}
    cols["delta"] = sum(thrust[e] * cols[f"{e}_lat"] for e in thrust) if thrust else np.zeros(model.n_dofs)
    if inputs is None:
        inputs = list(names)
    if isinstance(inputs, str):
        inputs = [inputs]
    for n in inputs:
        if n not in cols:
            raise FlexlvError(f"unknown input {n!r}; valid inputs: {', '.join(cols)}")
    return np.column_stack([cols[n] for n in inputs]), tuple(inputs)


def output_rows(model: StructuralModel, outputs: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """The rows that read named outputs from a model's coordinates, and each output's derivative order.

    The one place where an output list becomes rows: the modal plant, the
    physical-coordinate plant and the static checks all use it.

    Parameters
    ----------
    model : StructuralModel
    outputs : sequence of str
        Output names ``<quantity>_<station>`` or ``wbar_vehicle`` / ``ubar_vehicle``
        (see the module docstring).

    Returns
    -------
    rows : ndarray, shape (n_outputs, n_dofs)
        Displacement-like rows: the output is ``rows @ (d/dt)^order q``.
    orders : ndarray of int, shape (n_outputs,)
        0 displacement, 1 rate, 2 acceleration.

    Examples
    --------
    >>> import flexlv
    >>> fem = flexlv.fem_model(flexlv.paper_vehicle())
    >>> rows, orders = output_rows(fem, ["w_nose", "thetadot_z30.5"])
    >>> rows.shape, orders.tolist()
    ((2, 256), [0, 1])
    """
    rows, orders = [], []
    for name in outputs:
        q, station, order = _parse_output(name)
        try:
            rows.append(_output_row(model, q, station))
        except FlexlvError as exc:
            raise FlexlvError(f"output {name!r}: {exc}") from None
        orders.append(order)
    return (np.array(rows) if rows else np.zeros((0, model.n_dofs))), np.array(orders, dtype=int)


def default_outputs(model: StructuralModel) -> list[str]:
    stations = [s.name for s in model.vehicle.all_stations()]
    ordered = [s for s in DEFAULT_STATIONS if s in stations] + [s for s in stations if s not in DEFAULT_STATIONS]
    return [f"{q}_{s}" for s in ordered for q in ("w", "u", "theta")]


def modal_plant(model: StructuralModel, inputs: Sequence[str] | None = None,
                outputs: Sequence[str] | None = None, damping=None, rigid_body: bool = True,
                n_modes: int | None = None, minimal: bool = False) -> ModalPlant:
    """The modal-coordinate plant of a structural model: the numbers behind :func:`plant`.

    Parameters
    ----------
    model : StructuralModel
    inputs, outputs : sequence of str, optional
        Signal names as for :func:`plant`.
    damping : None, float, sequence or Rayleigh
        Modal damping ratio(s) of the elastic modes, or Rayleigh damping.
    rigid_body : bool
        Free-flying (True) or flexible plant of Eq. (32) (False).
    n_modes : int, optional
        Modes kept (default: all of a dense model).
    minimal : bool
        Return :meth:`ModalPlant.pruned` (tolerance :data:`MINIMAL_RTOL`).

    Returns
    -------
    ModalPlant
    """
    if not isinstance(model, StructuralModel):
        raise FlexlvError(f"plant() takes a structural model (flexlv.fem_model or flexlv.reduce), "
                          f"got {type(model).__name__}")
    basis = model.modal_analysis(n_modes)
    Phi = basis.shapes
    keep = slice(0, None) if rigid_body else slice(basis.n_rigid, None)
    project = None if rigid_body else inertia_relief_projector(model)
    Bq, in_names = _select_inputs(model, inputs, project)
    if outputs is None:
        outputs = default_outputs(model)
    if isinstance(outputs, str):
        outputs = [outputs]
    rows, orders = output_rows(model, outputs)
    C = rows @ Phi[:, keep]
    Bm = Phi[:, keep].T @ Bq
    freq = basis.freq_rad[keep]
    n_rigid = basis.n_rigid if rigid_body else 0
    damp = modal_damping_coefficients(freq, n_rigid, damping)
    mp = ModalPlant(freq_rad=freq, damp=damp, B=Bm, C=C, order=orders,
                    n_rigid=n_rigid, input_names=in_names, output_names=tuple(signal_name(o) for o in outputs),
                    mode_labels=basis.labels[keep], method=model.method)
    return mp.pruned() if minimal else mp


def plant(model: StructuralModel, inputs: Sequence[str] | None = None, outputs: Sequence[str] | None = None,
          damping=None, rigid_body: bool = True, coordinates: str = "modal",
          n_modes: int | None = None, minimal: bool = False) -> control.StateSpace:
    """A python-control plant of a structural model (FEM or reduced).

    Parameters
    ----------
    model : StructuralModel
    inputs : list of str, optional
        Default: every engine's ``<name>_lat`` and ``<name>_ax`` thrust
        component (N).  ``delta`` is the linearised gimbal angle (rad).
    outputs : list of str, optional
        ``<quantity>_<station>``; default ``w, u, theta`` at every station.
        A fractional station may be typed ``w_z30.5``; it is named
        ``w_z30p5`` in the returned system (python-control forbids ``.``).
    damping : None, float, sequence or Rayleigh
        Modal damping ratio(s) of the elastic modes, or Rayleigh damping.
    rigid_body : bool
        True: free-flying plant (rigid modes kept).  False: flexible plant of
        Eq. (32), load projected by ``I - M T_g T_g^T``, rigid modes dropped.
    coordinates : {"modal", "physical"}
        States ``[omega eta; eta_dot]`` (default) or ``[q; q_dot]`` (dense
        models, free-flying only).
    n_modes : int, optional
        Modes kept in the plant (default: all of a dense model).
    minimal : bool
        Drop the modes that the chosen inputs cannot reach or the chosen
        outputs cannot see: mode i goes when ``|C_i| |B_i| <= 1e-12 max_j
        |C_j| |B_j|`` (:data:`MINIMAL_RTOL`, column and row 2-norms), e.g. the
        axial modes of a lateral path (delta -> w_nose on the double-compatible
        model: 146 -> 70 states).  The FRF changes by at most that fraction of
        the largest modal residue.  Modal coordinates only.

    Returns
    -------
    control.StateSpace
        Named inputs, outputs and states; system name from
        :func:`system_name` (e.g. ``double-compatible_delta_to_w_nose_flexible``).

    Examples
    --------
    >>> import flexlv
    >>> dc = flexlv.reduce(flexlv.paper_vehicle(), "double-compatible")
    >>> sys = flexlv.plant(dc, inputs=["delta"], outputs=["w_nose"], damping=0.01, rigid_body=False)
    >>> sys.ninputs, sys.noutputs, sys.nstates
    (1, 1, 146)
    """
    if coordinates not in ("modal", "physical"):
        raise FlexlvError(f"coordinates must be 'modal' or 'physical', got {coordinates!r}")
    if minimal and coordinates != "modal":
        raise FlexlvError("minimal=True drops modes: it needs coordinates='modal'")
    mp = modal_plant(model, inputs, outputs, damping, rigid_body, n_modes, minimal=minimal)
    if coordinates == "modal":
        return mp.to_statespace()
    if not rigid_body:
        raise FlexlvError("the flexible plant (rigid_body=False) drops rigid coordinates: use coordinates='modal'")
    basis = model.modal_analysis(n_modes)
    if basis.n_modes != model.n_dofs:
        raise FlexlvError("physical coordinates need every mode of the model (a dense model)")
    M = np.asarray(model.M.toarray() if hasattr(model.M, "toarray") else model.M)
    K = np.asarray(model.K.toarray() if hasattr(model.K, "toarray") else model.K)
    Phi = basis.shapes
    # modal damping in physical coordinates: C = M Phi diag(c) Phi^T M
    Cdamp = M @ Phi @ np.diag(mp.damp) @ Phi.T @ M
    Minv = np.linalg.inv(M)
    n = model.n_dofs
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ Cdamp]])
    Bq, _ = _select_inputs(model, mp.input_names, None)
    Bss = np.vstack([np.zeros_like(Bq), Minv @ Bq])
    rows, _ = output_rows(model, mp.output_names)
    Css = np.zeros((rows.shape[0], 2 * n))
    D = np.zeros((rows.shape[0], Bq.shape[1]))
    for k, o in enumerate(mp.order):
        if o == 0:
            Css[k, :n] = rows[k]
        elif o == 1:
            Css[k, n:] = rows[k]
        else:
            Css[k] = rows[k] @ A[n:]
            D[k] = rows[k] @ Bss[n:]
    states = [f"q_{l}" for l in model.coordinate_labels] + [f"qdot_{l}" for l in model.coordinate_labels]
    return control.ss(A, Bss, Css, D, inputs=list(mp.input_names), outputs=list(mp.output_names),
                      states=states, name=system_name(model.method, mp.input_names, mp.output_names, "physical"))
