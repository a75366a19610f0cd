"""Mesh limits checked before assembly: memory, and the round-off of the lowest modes.

:func:`check_mesh` looks only at the vehicle description (O(number of
parts), no matrices) and refuses a mesh that this machine cannot hold, or
whose lowest elastic frequency round-off would exceed flexlv's accuracy
promise, with the numbers in the message.  The eigen-solution checks of
:mod:`flexlv.eigen` remain the safety net when the estimate is off.

Accuracy model.  The lowest elastic omega^2 of a beam FE model is computed
from products ``K phi`` whose terms are of the size of the element stiffness,
omega^2_elem ~ 48 E I / (rho A h^4) (bending; 4 E / (rho h^2) axial), while
the result is of the size of the lowest elastic omega^2,
omega^2_low ~ (4.730 / L)^4 E I / (rho A) (free-free beam, longest part).
Round-off therefore grows like ``eps * kappa`` with
``kappa = omega^2_elem / omega^2_low ~ 0.1 (L / h)^4``.  The energy-norm
residual ``eta`` that :func:`flexlv.eigen.verify_modes` checks follows
``eta ~= C_ROUNDOFF * eps * kappa``; :data:`C_ROUNDOFF` is calibrated on the
refined paper vehicle (benchmarks/run.py prints the table).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from .eigen import EIGENVALUE_RTOL
from .errors import FlexlvError

__all__ = ["MeshEstimate", "mesh_estimate", "check_mesh", "available_memory_bytes", "C_ROUNDOFF",
           "MEMORY_SAFETY", "BYTES_PER_DOF"]

#: eta / (eps * kappa) measured on the refined paper FEM (first elastic mode,
#: 20 Lanczos modes): 4.5e-3 (10x), 1.2e-3 (30x), 8.5e-4 (100x), 7.6e-4
#: (120x), 3.3e-3 (150x), 4.5e-4 (200x), 7.3e-4 (300x), 4.3e-4 (500x).  The
#: largest near the limit (150x), rounded up, so that the estimate errs on the
#: side of refusing: it accepts the paper vehicle up to about --refine 106
#: (100x: true error 3.6e-6), and refuses from there (150x: 1.3e-4 measured).
C_ROUNDOFF = 4e-3
#: Refuse when the estimated peak memory exceeds this fraction of the memory
#: available now (the rest: the OS, other processes, the estimate's own error).
MEMORY_SAFETY = 0.5
#: Peak bytes per DoF of assembly (COO triplets, CSR part-space and assembled
#: copies) plus the sparse LU of ``K - sigma M`` and the residual check's LU,
#: without the Lanczos vectors: measured (VmHWM) 1.85 kB/DoF for 13 modes of
#: the 100x-500x refined FEM (2.6e4 to 1.3e5 DoFs), 3.4 kB/DoF for the
#: double-compatible reduction of the 100x mesh (core: 56 Lanczos modes);
#: with the Lanczos basis of 8 (2 n_modes + 9) B/DoF added, this constant
#: covers both.
BYTES_PER_DOF = 2500


def _size(n_bytes: float) -> str:
    return f"{n_bytes / 2**30:.1f} GiB" if n_bytes >= 2**30 else f"{n_bytes / 2**20:.0f} MiB"


def _segments(part):
    """The uniform pieces of a part: its ``segments`` when it has them, else the part itself."""
    segs = getattr(part, "segments", None)
    return tuple(segs) if segs else (part,)


def available_memory_bytes() -> int:
    """Memory available to a new allocation now (bytes): MemAvailable of /proc/meminfo, else physical memory."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return 2**62  # unknown: do not refuse on memory


@dataclass(frozen=True)
class MeshEstimate:
    """What :func:`mesh_estimate` predicts for a vehicle's FE model.

    Attributes
    ----------
    n_dofs : int
        Part-space DoFs (3 per node of every part).
    n_elements : int
    memory_bytes : float
        Estimated peak memory of assembly, factorisation and Lanczos vectors.
    available_bytes : int
    kappa : float
        Round-off amplification omega^2_elem / omega^2_low (see module docstring).
    predicted_residual : float
        ``C_ROUNDOFF * eps * kappa``: the predicted energy-norm residual of the
        lowest elastic mode (its frequency error is at most about half).
    finest_part : str
        The part (or segment) that sets ``kappa``.
    """

    n_dofs: int
    n_elements: int
    memory_bytes: float
    available_bytes: int
    kappa: float
    predicted_residual: float
    finest_part: str


def mesh_estimate(vehicle, n_modes: int = 60) -> MeshEstimate:
    """Memory and round-off estimates of a vehicle's FE model (cheap: no matrices).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle whose parts (and segments) set the mesh.
    n_modes : int
        Modes the Lanczos solver will be asked for (its basis has 2 n_modes + 1 vectors).

    Returns
    -------
    MeshEstimate
        DoFs, elements, peak memory (bytes) against the memory available now,
        and the round-off amplification and predicted residual.
    """
    n_dofs = 0
    n_el = 0
    w_elem, name_elem = 0.0, ""
    w_low = np.inf
    for p in vehicle.parts:
        n_dofs += int(p.n_dofs)
        for s in _segments(p):
            ne = int(s.n_elements)
            n_el += ne
            E, A, I, rho, L = (float(s.E_Pa), float(s.A_m2), float(s.I_m4), float(s.density_kg_m3),
                               float(s.length_m))
            h = L / ne
            w = max(48 * E * I / (rho * A * h**4), 4 * E / (rho * h**2))
            if w > w_elem:
                w_elem, name_elem = w, getattr(s, "name", p.name)
        # lowest free-free bending omega^2 of the part as a whole (its segments' mean properties)
        segs = _segments(p)
        Lp = sum(float(s.length_m) for s in segs)
        EI = sum(float(s.E_Pa) * float(s.I_m4) * float(s.length_m) for s in segs) / Lp
        rA = sum(float(s.density_kg_m3) * float(s.A_m2) * float(s.length_m) for s in segs) / Lp
        w_low = min(w_low, (4.730 / Lp) ** 4 * EI / rA)
    kappa = w_elem / w_low
    ncv = 2 * n_modes + 1
    memory = n_dofs * (BYTES_PER_DOF + 8.0 * (ncv + 8))
    return MeshEstimate(n_dofs=n_dofs, n_elements=n_el, memory_bytes=memory,
                        available_bytes=available_memory_bytes(), kappa=kappa,
                        predicted_residual=C_ROUNDOFF * np.finfo(float).eps * kappa, finest_part=name_elem)


def check_mesh(vehicle, n_modes: int = 60) -> MeshEstimate:
    """Refuse, before assembly, a mesh that cannot be held in memory or solved to flexlv's accuracy.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle whose FE mesh (parts, segments, element counts) is
        checked; no matrices are built.
    n_modes : int
        Modes the Lanczos solver will be asked for (sizes its basis in the
        memory estimate).

    Raises
    ------
    FlexlvError
        When the estimated peak memory exceeds ``MEMORY_SAFETY`` of the
        available memory, or when the predicted round-off residual of the
        lowest elastic mode exceeds :data:`flexlv.eigen.EIGENVALUE_RTOL`
        (a frequency error of 1e-4), with both numbers and what to change.

    Returns
    -------
    MeshEstimate
        The estimates, when the mesh is accepted.

    Examples
    --------
    >>> import flexlv
    >>> est = check_mesh(flexlv.paper_vehicle())
    >>> est.n_elements, est.n_dofs                  # 15 + 55 + 15 elements, 3 DoFs per node
    (85, 264)
    """
    est = mesh_estimate(vehicle, n_modes)
    name = getattr(vehicle, "name", "the vehicle")
    if est.memory_bytes > MEMORY_SAFETY * est.available_bytes:
        raise FlexlvError(
            f"mesh of {name!r} too large for this machine: {est.n_elements} elements, {est.n_dofs} DoFs need "
            f"about {_size(est.memory_bytes)} (assembly, factorisation and Lanczos vectors), but only "
            f"{_size(est.available_bytes)} is available (limit {MEMORY_SAFETY:g} of it); "
            f"use fewer elements (n_elements, or a smaller --refine)")
    if est.predicted_residual > EIGENVALUE_RTOL:
        # elements scale the kappa by (h_old / h_new)^4: the largest refinement that passes
        shrink = (EIGENVALUE_RTOL / est.predicted_residual) ** 0.25
        raise FlexlvError(
            f"mesh of {name!r} too fine to solve accurately in double precision: the elements of "
            f"{est.finest_part!r} are so short that round-off in the lowest elastic mode is predicted at "
            f"{est.predicted_residual:.1e} relative (eps x kappa, kappa = {est.kappa:.1e}), above the "
            f"accepted {EIGENVALUE_RTOL:.0e} (a frequency error of {EIGENVALUE_RTOL / 2:.0e}); use at most about "
            f"{shrink:.2g} times the elements (a coarser --refine or n_elements): the cubic beam element is "
            f"converged to 1e-8 long before that")
    return est
