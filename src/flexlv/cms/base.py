"""The contract of a component-mode-synthesis method (one base class; one file per method).

A method says what it is called and how it is drawn, which retained counts it
accepts, and how it builds the recovery matrix ``R`` from its reduced
coordinates to the part-space DoFs; the reduced model is then the Ritz
projection ``M = R^T M_p R``, ``K = R^T K_p R`` (:func:`~flexlv.cms.synthesis.project`),
the same for every method.  Registering an instance
(:func:`flexlv.cms.registry.register`) makes it available to
:func:`flexlv.reduce`, the command line, the convergence study, Fig. 3 and
the report, with no other edit (AMfe's constraint-formulation family is the
model: one base class, one file per strategy).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..fem.assembly import PartsFE

__all__ = ["Recovery", "SynthesisMethod"]


@dataclass(frozen=True)
class Recovery:
    """What a method builds: the recovery matrix and what its coordinates are.

    Attributes
    ----------
    matrix : ndarray, shape (n_part_dofs, n_coordinates)
        Part-space displacements per reduced coordinate, ``u = R q``; every
        column satisfies the joints' compatibility.
    labels : tuple of str
        One label per reduced coordinate.
    details : dict
        Method facts (``retained_modes`` per part, ``size_rule``, ...).
    """

    matrix: np.ndarray
    labels: tuple
    details: dict = field(default_factory=dict)


class SynthesisMethod(ABC):
    """Base class of the synthesis methods.

    Class attributes
    ----------------
    name : str
        The method's name (``flexlv.reduce(vehicle, name)``, ``--method name``).
    label : str
        Legend label.
    style : dict
        Matplotlib line style (color, marker, linestyle) of the method's curves.
    retained_counts : str
        What a retained count per part counts (e.g. "free-free modes").
    """

    name: ClassVar[str]
    label: ClassVar[str]
    style: ClassVar[dict] = {}
    retained_counts: ClassVar[str] = "component modes"

    @abstractmethod
    def recovery(self, parts: PartsFE, retained: dict) -> Recovery:
        """The recovery matrix for the retained counts.

        Parameters
        ----------
        parts : PartsFE
            The vehicle's part FE models.
        retained : dict
            Part name -> retained count (or ``("cutoff", f_hz)``), validated
            by :func:`~flexlv.cms.common.resolve_retained`.

        Returns
        -------
        Recovery
        """

    def max_retained(self, parts: PartsFE) -> dict[str, int]:
        """Largest admissible retained count per part (the convergence study's caps).

        Parameters
        ----------
        parts : PartsFE

        Returns
        -------
        dict
            Part name -> count.  Default: every DoF of the part.
        """
        return {c.part.name: c.n_dofs for c in parts.components}

    def min_retained(self, parts: PartsFE) -> dict[str, int]:
        """Smallest admissible retained count per part (default 3: the rigid modes of a free part).

        Parameters
        ----------
        parts : PartsFE

        Returns
        -------
        dict
            Part name -> count.
        """
        return {c.part.name: 3 for c in parts.components}

    def reduce(self, parts: PartsFE, retained: dict):
        """The reduced model: the Ritz projection on :meth:`recovery`.

        Parameters
        ----------
        parts : PartsFE
        retained : dict
            As for :meth:`recovery`.

        Returns
        -------
        ReducedModel
        """
        from .synthesis import project
        rec = self.recovery(parts, retained)
        return project(parts, rec.matrix, self.name, rec.labels, rec.details)

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r}>"
