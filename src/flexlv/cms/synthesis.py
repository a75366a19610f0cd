"""Assembly of component modes into a reduced model of the whole vehicle.

Each method builds one recovery matrix ``R`` from its reduced coordinates to
part space; the reduced matrices are then the Ritz projections
``M = R^T M_p R``, ``K = R^T K_p R`` and ``B = R^T B_p`` (the paper's
M = S^T M* S, K = S^T K* S, B = S^T B*).  Because every column of ``R``
satisfies the joint compatibility exactly, each reduced model is a Ritz
approximation of the assembled FEM: its frequencies bound the FEM's from above.
"""

from __future__ import annotations

import numpy as np

from ..fem.assembly import PartsFE
from .common import ReducedModel

__all__ = ["project", "block_modes"]


def block_modes(parts: PartsFE, blocks: list[np.ndarray]) -> np.ndarray:
    """Stack per-part mode sets into one block-diagonal part-space matrix.

    Parameters
    ----------
    parts : PartsFE
        The vehicle's part models (part-space layout).
    blocks : list of ndarray
        One matrix per part, in vehicle order, with as many rows as the
        part's DoFs.

    Returns
    -------
    ndarray, shape (n_part_dofs, sum of the blocks' columns)
        Each block in its part's rows and its own columns, zero elsewhere.

    Examples
    --------
    >>> import flexlv
    >>> parts = PartsFE(flexlv.paper_vehicle())
    >>> block_modes(parts, [c.rigid_body_modes() for c in parts.components]).shape
    (264, 9)
    """
    n_cols = sum(b.shape[1] for b in blocks)
    out = np.zeros((parts.n_dofs, n_cols))
    c = 0
    for i, b in enumerate(blocks):
        out[parts.part_slice(i), c:c + b.shape[1]] = b
        c += b.shape[1]
    return out


def project(parts: PartsFE, R: np.ndarray, method: str, labels, details: dict) -> ReducedModel:
    """Build the reduced model by Ritz projection of the part-space model on the columns of ``R``.

    ``M = R^T M_p R`` and ``K = R^T K_p R``, symmetrised exactly.  The
    columns of ``R`` should satisfy the joint compatibility (not checked).

    Parameters
    ----------
    parts : PartsFE
        The vehicle's part models.
    R : ndarray, shape (n_part_dofs, n)
        Recovery matrix from the reduced coordinates to part space.
    method : str
        The method's name, stored as the model's ``method``.
    labels : sequence of str
        One label per column of ``R``.
    details : dict
        Method-specific facts, copied; ``"dofs"`` is set to ``n``.

    Returns
    -------
    ReducedModel

    Examples
    --------
    The parts' own rigid modes, unjoined, give an identity mass matrix:

    >>> import flexlv, numpy as np
    >>> parts = PartsFE(flexlv.paper_vehicle())
    >>> R = block_modes(parts, [c.rigid_body_modes() for c in parts.components])
    >>> m = project(parts, R, "toy", [f"r{i}" for i in range(9)], {})
    >>> m.n_dofs, bool(np.allclose(m.M, np.eye(9)))
    (9, True)
    """
    M = R.T @ (parts.M @ R)
    K = R.T @ (parts.K @ R)
    # exact symmetry (the products are symmetric up to round-off)
    M = 0.5 * (M + M.T)
    K = 0.5 * (K + K.T)
    details = dict(details)
    details["dofs"] = R.shape[1]
    return ReducedModel(M=M, K=K, recovery=R, parts=parts, method=method,
                        coordinate_labels=tuple(labels), details=details)

