"""The FRF comparison study (the paper's Fig. 4): every model's FRF on one path and its error against the FEM.

:func:`frf_study` computes what ``flexlv bode`` reports and returns it as a
typed result (:class:`FrfStudy`) whose ``to_json()`` is the command's
``--format json`` output, ``csv_rows()`` the CSV written beside the figure
and ``figures()`` the Bode figure.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import FlexlvError
from ..plant import MEAN_OUTPUTS, QUANTITY_UNITS, signal_name
# the FRF comparison functions; they move to flexlv.frf (re-exported by flexlv.response meanwhile)
from ..frf import FrfError, compare_frequency_responses

__all__ = ["FrfStudy", "frf_study", "path_units", "FRF_SOLVERS", "ERROR_HEADERS"]

#: Solvers of the FRF: modal superposition (default) or python-control's ``frequency_response``.
FRF_SOLVERS = ("modal", "python-control")
#: Column names of the error table (:meth:`FrfStudy.error_rows`).
ERROR_HEADERS = ("method", "peak_normalised_error", "median_rel_mag_error", "hinf_diff", "hinf_rel")


def path_units(input: str, output: str) -> str:
    """Units of a path's gain, e.g. ``"m/rad"`` for delta -> w_nose, ``"m/N"`` for F1_lat -> wbar_vehicle.

    Parameters
    ----------
    input, output : str
        Plant signal names.

    Returns
    -------
    str

    Examples
    --------
    >>> path_units("delta", "w_nose"), path_units("F1_lat", "thetadot_cg"), path_units("F1_ax", "ubar_vehicle")
    ('m/rad', 'rad/s/N', 'm/N')
    """
    q = MEAN_OUTPUTS.get(output, output.partition("_")[0])
    return f"{QUANTITY_UNITS.get(q, '?')}/{'rad' if input == 'delta' else 'N'}"


@dataclass(frozen=True)
class FrfStudy:
    """FRFs of several models on one path, with each reduced model's error against the FEM.

    Attributes
    ----------
    input : str
        Plant input.
    output : str
        Plant output in python-control's spelling (``w_z30p5`` for ``w_z30.5``).
    output_as_given : str
        The output as the caller spelled it.
    freq_rad : ndarray
        Frequency grid (rad/s).
    damping : float
        Modal damping ratio of the flexible plants.
    solver : str
        ``"modal"`` or ``"python-control"``.
    responses : dict
        Method -> ``control.FrequencyResponseData`` (the FEM first).
    errors : tuple of FrfError
        One per reduced model, against the FEM.
    dofs : dict
        Method -> model size (DoFs).
    units : str
        Units of the path's gain (``m/rad``...).
    hinf : bool
        Whether the H-infinity norms were computed.
    """

    input: str
    output: str
    output_as_given: str
    freq_rad: np.ndarray
    damping: float
    solver: str
    responses: dict
    errors: tuple[FrfError, ...]
    dofs: dict
    units: str
    hinf: bool

    @property
    def natural_freq(self) -> np.ndarray:
        """The frequency grid in Hz."""
        return self.freq_rad / (2 * np.pi)

    def error_rows(self) -> list[list]:
        """One row per reduced model under :data:`ERROR_HEADERS` (NaN for norms not computed)."""
        return [[e.method, e.peak_normalised_error, e.median_rel_mag_error,
                 float("nan") if e.hinf_diff is None else e.hinf_diff,
                 float("nan") if e.hinf_rel is None else e.hinf_rel] for e in self.errors]

    def csv_rows(self) -> tuple[list[str], list[list[float]]]:
        """Headers and rows of the FRF table: frequency (Hz), then each model's magnitude and phase (deg)."""
        headers = ["frequency_hz"]
        cols = []
        for m, r in self.responses.items():
            H = np.asarray(r.complex).ravel()
            headers += [f"{m}_magnitude", f"{m}_phase_deg"]
            cols += [np.abs(H), np.degrees(np.unwrap(np.angle(H)))]
        f = self.natural_freq
        return headers, [[float(f[k])] + [float(c[k]) for c in cols] for k in range(f.size)]

    def to_json(self) -> dict:
        """The study as plain data (``flexlv bode --format json``); the FRF values are in :meth:`csv_rows`."""
        out = {"input": self.input, "output": self.output, "units": self.units,
               "band_hz": [float(f"{self.natural_freq[0]:.12g}"), float(f"{self.natural_freq[-1]:.12g}")],
               "n_freq": int(self.freq_rad.size), "damping": self.damping, "solver": self.solver,
               "hinf": self.hinf, "reference": "fem", "dofs": dict(self.dofs),
               "errors": [e.__dict__ for e in self.errors]}
        if self.output_as_given != self.output:
            out["output_as_given"] = self.output_as_given
        return out

    def figures(self) -> dict:
        """The Bode figure (Fig. 4) by file stem: ``{"bode": Figure}``."""
        from .. import plots
        return {"bode": plots.bode_figure(self.responses, self.input, self.output, self.errors, self.damping,
                                          self.units, self.dofs)}


def frf_study(models: dict, input: str, output: str, omega: np.ndarray, damping: float = 0.02,
              hinf: bool = True, solver: str = "modal") -> FrfStudy:
    """FRFs of every model on one path of the flexible plant, and each reduced model's error against the FEM.

    Parameters
    ----------
    models : dict
        Method -> structural model; must contain ``"fem"``, the reference of the errors.
    input, output : str
        Plant signals (:func:`flexlv.plant`); ``w_z30.5`` is accepted and named ``w_z30p5``.
    omega : ndarray
        Frequencies (rad/s), e.g. :func:`flexlv.frf.frequency_grid`.
    damping : float
        Modal damping ratio of the elastic modes.
    hinf : bool
        Also compute the H-infinity norms of the differences (slycot).
    solver : {"modal", "python-control"}
        Modal superposition (default) or python-control's ``frequency_response``.

    Returns
    -------
    FrfStudy
    """
    if "fem" not in models:
        raise FlexlvError("frf_study needs the FEM among the models: it is the reference of the errors")
    if solver not in FRF_SOLVERS:
        raise FlexlvError(f"solver must be one of {', '.join(FRF_SOLVERS)}, got {solver!r}")
    ordered = {"fem": models["fem"], **{m: v for m, v in models.items() if m != "fem"}}
    responses, errors = compare_frequency_responses(ordered, input, output, np.asarray(omega, dtype=float),
                                                    damping=damping, hinf=hinf, solver=solver)
    name = signal_name(output)
    return FrfStudy(input=input, output=name, output_as_given=output, freq_rad=np.asarray(omega, dtype=float),
                    damping=float(damping), solver=solver, responses=responses, errors=tuple(errors),
                    dofs={m: int(mdl.n_dofs) for m, mdl in ordered.items()}, units=path_units(input, name),
                    hinf=bool(hinf))
