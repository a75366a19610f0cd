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
    """Block-diagonal part-space matrix of per-part mode sets (N x sum of kept)."""
    n_cols = sum(b.shape[1] for b in blocks)
    out = np.zeros((parts.n_dofs, n_cols))
    c = 0
    for i, b in enumerate(blocks):
        out[parts.part_slice(i), c:c + b.shape[1]] = b
        c += b.shape[1]
    return out


def project(parts: PartsFE, R: np.ndarray, method: str, labels, details: dict) -> ReducedModel:
    """Ritz projection of the part-space model on the columns of ``R``."""
    M = R.T @ (parts.M @ R)
    K = R.T @ (parts.K @ R)
    # exact symmetry (the products are symmetric up to round-off)
    M = 0.5 * (M + M.T)
    K = 0.5 * (K + K.T)
    details = dict(details)
    details["dofs"] = R.shape[1]
    return ReducedModel(M=M, K=K, recovery=R, parts=parts, method=method,
                        coordinate_labels=tuple(labels), details=details)

