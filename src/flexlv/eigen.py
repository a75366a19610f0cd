"""Eigen-solvers of the structural models, each answer checked before it is returned.

Two solvers: :func:`dense_modes` (every mode, LAPACK, block by block when the
pencil decouples) and :func:`sparse_lowest_modes` (shift-invert Lanczos and a
Rayleigh-Ritz re-solve, for large sparse models).  Every solution passes
:func:`verify_modes` or raises a :class:`~flexlv.errors.FlexlvError` that gives
the numbers:

* **M-orthogonality** ``max |Phi^T M Phi - I| <= ORTHOGONALITY_TOL``;
* **residuals** in the energy norm (see :func:`relative_residuals`): for each
  elastic pair, ``eta = sqrt(r^T K^+ r / phi^T K phi)`` with
  ``r = K phi - omega^2 M phi`` is a rigorous bound on the relative distance
  from the computed omega^2 to the nearest exact eigenvalue of the pencil;
  it must stay below :data:`EIGENVALUE_RTOL`.  (The sharper Kato-Temple
  bound ``eta^2 / gap`` is not used: it holds in exact arithmetic only, and
  missed the 1.1e-4 round-off error of the 200x refined FEM, which ``eta``
  refuses.)  (The plain 2-norm ratio
  ``||r|| / ||K phi||`` is useless on fine meshes: it is dominated by the
  round-off of the product ``K phi`` itself, 0.3 to 1.0 on the 100x refined
  vehicle whose first frequency is right to 3e-6, whereas that round-off sits
  at the top of the spectrum, where the K^+ weighting makes it negligible.)
* **Sturm count** (:func:`sturm_count`): the inertia of ``K - sigma M``
  at a shift between the last returned and the next eigenvalue equals the
  number of modes returned, so no mode was skipped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .errors import FlexlvError

__all__ = ["DENSE_LIMIT", "EIGENVALUE_RTOL", "ORTHOGONALITY_TOL", "EigenCheck", "omega2_scale", "split_rigid",
           "dense_modes", "sparse_lowest_modes", "fix_signs", "relative_residuals", "sturm_count", "verify_modes"]

#: Models (and parts) with more coordinates than this use sparse shift-invert
#: Lanczos for their lowest modes; below it all modes are computed densely.
DENSE_LIMIT = 1000
#: Fewest modes the Lanczos solver computes, however few are asked for: a
#: larger Ritz space gives the lowest modes a smaller residual on fine meshes
#: (100x refined FEM, first elastic mode: eta 1.5e-4 with 6 modes, 6e-5 with
#: 14, 1.7e-5 with 20), for little more time (0.23 s -> 0.35 s there).
MIN_LANCZOS_MODES = 20
#: Largest accepted energy-norm relative residual ``eta`` of a computed
#: elastic mode.  ``eta`` bounds the relative error of omega^2 in exact
#: arithmetic, so the frequency error is about ``eta / 2`` or less: 5e-5, half
#: the 1e-4 that flexlv promises on the first elastic frequency (issue 11);
#: the factor 2 covers the round-off of evaluating the bound itself (it
#: held to within 12 % at every measured level, e.g. 500x refined FEM: eta
#: 5.2e-3 for a true omega^2 error of 5.8e-3).  Measured eta of the first
#: elastic mode of the refined paper FEM (20 Lanczos modes; true frequency
#: error in brackets): 8e-12 (1x, 3e-8 discretisation), 9e-9 (10x, 8e-10),
#: 1.8e-7 (30x, 2e-8), 1.7e-5 (100x, 3.6e-6), 3.1e-5 (120x, 3.3e-6),
#: 3.2e-4 (150x, 1.3e-4), 1.4e-4 (200x, 5.8e-5), 1.1e-3 (300x, 1.7e-4),
#: 5.2e-3 (500x, 2.9e-3): accepted up to 120x, refused from 150x.
EIGENVALUE_RTOL = 1e-4
#: Largest accepted ``max |Phi^T M Phi - I|``.  A loss of orthogonality delta
#: couples the modal coordinates by delta, so 1e-6 keeps that coupling two
#: decades below the 1e-4 accuracy flexlv promises; the solvers return
#: ~1e-15 (dense, paper FEM), 1e-11 (Lanczos, 100x refined FEM) and 2e-8
#: (300x), so only a broken solution trips it (the accuracy itself is the
#: residual check's job).
ORTHOGONALITY_TOL = 1e-6


def _dense(a) -> np.ndarray:
    return a.toarray() if sp.issparse(a) else np.asarray(a)


def omega2_scale(K, M) -> float:
    """Return the largest diagonal ratio K_ii / M_ii: the scale of the model's top omega^2.

    Parameters
    ----------
    K, M : ndarray or sparse matrix, shape (n, n)
        Stiffness and mass matrices (any consistent units; flexlv's are N/m,
        N m/rad, kg, kg m^2).

    Returns
    -------
    float
        ``max |K_ii| / |M_ii|`` ((rad/s)^2); a zero ``M_ii`` counts as 1e-300.

    Examples
    --------
    >>> omega2_scale(np.diag([4.0, 9.0]), np.eye(2))
    9.0
    """
    kd = K.diagonal() if sp.issparse(K) else np.diag(K)
    md = M.diagonal() if sp.issparse(M) else np.diag(M)
    return float(np.max(np.abs(kd) / np.maximum(np.abs(md), 1e-300)))


@dataclass(frozen=True)
class EigenCheck:
    """What :func:`verify_modes` measured.

    Attributes
    ----------
    orthogonality : float
        ``max |Phi^T M Phi - I|``.
    residual : ndarray
        Energy-norm relative residual ``eta`` of every mode (0 for rigid modes).
    error_bound : ndarray
        Bound on the relative error of each omega^2 (``eta``).
    sturm_shift : float or None
        The shift sigma ((rad/s)^2) of the Sturm count, None when not counted.
    sturm_count : int or None
        Number of eigenvalues of the pencil below ``sturm_shift``.
    """

    orthogonality: float
    residual: np.ndarray
    error_bound: np.ndarray
    sturm_shift: float | None
    sturm_count: int | None


def _solver(A):
    """A solve with the symmetric matrix ``A`` (sparse LU or dense Cholesky/LU); FlexlvError when singular."""
    try:
        if sp.issparse(A):
            return spla.splu(sp.csc_matrix(A)).solve
        try:
            c = sla.cho_factor(A)
            return lambda b: sla.cho_solve(c, b)
        except np.linalg.LinAlgError:
            lu = sla.lu_factor(A, check_finite=True)
            return lambda b: sla.lu_solve(lu, b)
    except (RuntimeError, np.linalg.LinAlgError, ValueError) as exc:
        raise FlexlvError(f"the residual check cannot factor the stiffness matrix ({exc}): it is singular "
                          f"beyond its rigid modes") from None


def relative_residuals(K, M, lam: np.ndarray, vec: np.ndarray, n_rigid: int = 0) -> np.ndarray:
    """Energy-norm relative residuals ``eta_j = sqrt(r_j^T K^+ r_j / phi_j^T K phi_j)``.

    With ``r = K phi - lam M phi`` and ``phi`` M-orthogonal to the rigid modes,
    ``eta`` bounds ``min_k |1 - lam / lam_k|`` over the exact eigenvalues
    ``lam_k`` (a weighted mean of their squares equals ``eta^2``).  ``K^+ r``
    is computed without a shift (which fine meshes would lose in round-off):
    ``r`` is made exactly free of the rigid modes' loads, and ``K`` is held
    at ``n_rigid`` DoFs chosen by pivoted QR of the rigid shapes (a
    statically determinate support), so that ``r^T K_ff^-1 r_f = r^T K^+ r``.
    Rigid modes (the first ``n_rigid``) get 0; :func:`split_rigid` checks them.

    Parameters
    ----------
    K, M : ndarray or sparse matrix, shape (n, n)
        Stiffness and mass matrices of the pencil.
    lam : ndarray, shape (m,)
        Computed eigenvalues omega^2 ((rad/s)^2), rigid ones first.
    vec : ndarray, shape (n, m)
        Computed M-normalised modes (columns), in the order of ``lam``.
    n_rigid : int
        Number of leading rigid modes (exact shapes, not checked here).

    Returns
    -------
    ndarray, shape (m,)
        ``eta`` of each mode: 0 for the rigid modes, ``inf`` where it cannot
        be evaluated (``phi^T K phi <= 0``).

    Raises
    ------
    FlexlvError
        If ``K`` (held at ``n_rigid`` DoFs) is singular, i.e. singular beyond
        its rigid modes.

    Examples
    --------
    >>> K = np.array([[2.0, -1.0], [-1.0, 2.0]])
    >>> lam, vec = dense_modes(K, np.eye(2))
    >>> bool(relative_residuals(K, np.eye(2), lam, vec).max() < 1e-14)
    True
    """
    eta = np.zeros(lam.size)
    el = np.arange(n_rigid, lam.size)
    if el.size == 0:
        return eta
    X = vec[:, el]
    KX = K @ X
    R = KX - (M @ X) * lam[el]
    n = K.shape[0]
    if n_rigid:
        Pr = vec[:, :n_rigid]
        R = R - M @ (Pr @ (Pr.T @ R))  # r is free of rigid-mode loads: drop the round-off there
        _, _, piv = sla.qr(Pr.T, pivoting=True, mode="economic")
        held = np.sort(piv[:n_rigid])
        free = np.setdiff1d(np.arange(n), held)
        Kff = K[free][:, free] if sp.issparse(K) else np.asarray(K)[np.ix_(free, free)]
        num = np.einsum("ij,ij->j", R[free], _solver(Kff)(R[free]))
    else:
        num = np.einsum("ij,ij->j", R, _solver(K)(R))
    den = np.einsum("ij,ij->j", X, KX)
    with np.errstate(divide="ignore", invalid="ignore"):
        e = np.sqrt(np.abs(num) / np.where(den > 0, den, np.nan))
    eta[el] = np.where(np.isfinite(e), e, np.inf)
    return eta


def sturm_count(K, M, sigma: float) -> int:
    """Number of eigenvalues of ``K phi = lam M phi`` below ``sigma`` (Sylvester's law of inertia).

    Sparse: LU of ``K - sigma M`` in natural order without pivoting (SuperLU,
    ``permc_spec="NATURAL"``, ``diag_pivot_thresh=0``), i.e. ``L D L^T`` with
    ``D = diag(U)``: the count is that of the negative pivots.  The banded FE
    matrices factor so with little fill.  Dense: ``scipy.linalg.ldl``
    (Bunch-Kaufman), counting the negative eigenvalues of its 1x1 and 2x2 blocks.

    Parameters
    ----------
    K, M : ndarray or sparse matrix, shape (n, n)
        Symmetric stiffness and mass matrices of the pencil.
    sigma : float
        Shift ((rad/s)^2), not an eigenvalue.

    Returns
    -------
    int
        Number of eigenvalues ``lam < sigma``.

    Raises
    ------
    FlexlvError
        (sparse only) If ``K - sigma M`` cannot be factored without pivoting,
        or SuperLU pivoted anyway.

    Examples
    --------
    >>> K = np.array([[2.0, -1.0], [-1.0, 2.0]])     # eigenvalues 1 and 3
    >>> sturm_count(K, np.eye(2), 2.0), sturm_count(K, np.eye(2), 4.0)
    (1, 2)
    """
    if sp.issparse(K) or sp.issparse(M):
        A = sp.csc_matrix(K - sigma * M)
        try:
            lu = spla.splu(A, permc_spec="NATURAL", diag_pivot_thresh=0.0,
                           options=dict(SymmetricMode=True))
        except RuntimeError as exc:
            raise FlexlvError(f"Sturm count: K - sigma M at sigma = {sigma:.6g} (rad/s)^2 cannot be factored "
                              f"without pivoting ({exc})") from None
        n = A.shape[0]
        if not (np.array_equal(lu.perm_r, np.arange(n)) and np.array_equal(lu.perm_c, np.arange(n))):
            raise FlexlvError("Sturm count: the LU of K - sigma M pivoted, so its pivots do not give the inertia")
        d = lu.U.diagonal()
        return int(np.sum(d < 0))
    A = _dense(K) - sigma * _dense(M)
    _, D, _ = sla.ldl(A, lower=True)
    n = D.shape[0]
    count, i = 0, 0
    while i < n:
        if i + 1 < n and D[i + 1, i] != 0.0:
            a, b, c = D[i, i], D[i + 1, i], D[i + 1, i + 1]
            det = a * c - b * b
            count += 1 if det < 0 else (2 if a + c < 0 else 0)
            i += 2
        else:
            count += int(D[i, i] < 0)
            i += 1
    return count


def verify_modes(K, M, lam: np.ndarray, vec: np.ndarray, n_rigid: int, what: str,
                 lam_next: float | None = None, sturm: bool = True,
                 rtol: float = EIGENVALUE_RTOL) -> EigenCheck:
    """Check an eigen-solution of ``K phi = lam M phi``; raise FlexlvError when it fails.

    Parameters
    ----------
    K, M : ndarray or sparse
        Stiffness and mass matrices of the pencil, shape (n, n).
    lam, vec : ndarray
        Ascending omega^2 ((rad/s)^2) and M-normalised modes (columns).
    n_rigid : int
        Leading rigid modes (exact shapes; not residual-checked).
    what : str
        Names the model in the error message.
    lam_next : float, optional
        The next computed eigenvalue above ``lam[-1]``: the Sturm shift is
        placed between the two.  Without it, no Sturm count (a dense solution
        of all modes cannot skip one).
    sturm : bool
        Count at all (off where the LU would cost more than the solution).
    rtol : float
        Accepted relative error bound of omega^2 (see :data:`EIGENVALUE_RTOL`).

    Returns
    -------
    EigenCheck
    """
    G = vec.T @ (M @ vec)
    orth = float(np.abs(G - np.eye(lam.size)).max()) if lam.size else 0.0
    if not orth <= ORTHOGONALITY_TOL:
        raise FlexlvError(
            f"{what}: the computed modes are not mass-orthonormal (max |Phi^T M Phi - I| = {orth:.1e} > "
            f"{ORTHOGONALITY_TOL:.0e}); the eigen-solution is wrong, refusing it")
    eta = relative_residuals(K, M, lam, vec, n_rigid)
    bound = eta
    if lam.size and np.any(bound > rtol):
        j = int(np.argmax(bound))
        raise FlexlvError(
            f"{what}: mode {j + 1} (omega^2 = {lam[j]:.6g} (rad/s)^2) has an energy-norm relative residual "
            f"{eta[j]:.1e} > the accepted {rtol:.0e}, so its frequency may be off by {eta[j] / 2:.1e}; "
            f"the eigen-solution is not accurate enough (round-off of a too fine mesh?), refusing it")
    shift = count = None
    if sturm and lam_next is not None and lam.size:
        top = lam[-1]
        if lam_next > top * (1 + 4 * rtol) + 1e-300:
            shift = 0.5 * (top + lam_next)
            count = sturm_count(K, M, shift)
            if count != lam.size:
                raise FlexlvError(
                    f"{what}: Sturm count {count} eigenvalues below omega^2 = {shift:.6g} (rad/s)^2, but the "
                    f"solver found {lam.size}: it skipped {count - lam.size} mode(s); refusing its answer")
    return EigenCheck(orth, eta, bound, shift, count)


def split_rigid(lam: np.ndarray, vec: np.ndarray, M, rigid: np.ndarray | None,
                lam_tol: float) -> tuple[np.ndarray, np.ndarray, int]:
    """Classify the rigid modes of an eigen-solution and clean them.

    When the exact rigid shapes ``rigid`` (mass-normalised, mutually
    mass-orthogonal) are known, the rigid modes are the computed modes lying
    in their span (M-projection > 1/2): a test on shapes, robust where the
    rigid modes' round-off in omega^2 approaches the first elastic omega^2
    (refined meshes, where that round-off grows as h^-4).  They are replaced
    by the exact shapes, the elastic modes are re-orthogonalised against them,
    and their omega^2 set to 0.  Otherwise a mode is rigid when
    ``omega^2 < lam_tol``.

    Parameters
    ----------
    lam : ndarray, shape (m,)
        Ascending computed eigenvalues omega^2 ((rad/s)^2).
    vec : ndarray, shape (n, m)
        M-normalised modes (columns) in the order of ``lam``.
    M : ndarray or sparse matrix, shape (n, n)
        Mass matrix.
    rigid : ndarray, shape (n, k), or None
        Exact rigid-body shapes (mass-normalised, mutually M-orthogonal), or
        None to classify by ``lam_tol`` only.  The shape test is used only if
        exactly ``k`` computed modes, the first ``k``, lie in their span;
        otherwise the ``lam_tol`` count stands.
    lam_tol : float
        Eigenvalues below this ((rad/s)^2) are rigid when the shapes are not
        used.

    Returns
    -------
    lam : ndarray, shape (m,)
        A copy of ``lam`` with the rigid eigenvalues set to 0.
    vec : ndarray, shape (n, m)
        A copy of ``vec``; with ``rigid`` used, its first ``k`` columns are
        ``rigid`` and the others are M-orthogonalised against them and
        re-normalised.
    n_rigid : int
        Number of leading rigid modes.

    Examples
    --------
    >>> K = np.array([[1.0, -1.0], [-1.0, 1.0]])      # free-free: eigenvalues 0 and 2
    >>> lam, vec = dense_modes(K, np.eye(2))
    >>> lam, vec, n_rigid = split_rigid(lam, vec, np.eye(2), np.full((2, 1), 2**-0.5), 1e-8)
    >>> lam.round(12).tolist(), n_rigid
    ([0.0, 2.0], 1)
    """
    lam = lam.copy()
    vec = vec.copy()
    n_rigid = int(np.sum(lam < lam_tol))
    if rigid is not None and rigid.shape[1] and lam.size >= rigid.shape[1]:
        proj = rigid.T @ (M @ vec)
        in_span = np.sum(proj**2, axis=0) > 0.5
        k = rigid.shape[1]
        if in_span.sum() == k and np.all(in_span[:k]):
            n_rigid = k
            vec[:, :k] = rigid
            e = vec[:, k:]
            e -= rigid @ proj[:, k:]
            vec[:, k:] = e / np.sqrt(np.einsum("ij,ij->j", e, M @ e))
    lam[:n_rigid] = 0.0
    return lam, vec, n_rigid


def fix_signs(vec: np.ndarray) -> np.ndarray:
    """Mode shapes with a deterministic sign: each column's largest-magnitude entry positive.

    LAPACK's and ARPACK's signs depend on the BLAS thread count; fixing them
    makes every model built from component modes identical whatever the threads.

    Parameters
    ----------
    vec : ndarray, shape (n, m)
        Mode shapes (columns).

    Returns
    -------
    ndarray, shape (n, m)
        ``vec`` with each column multiplied by the sign of its first
        largest-magnitude entry (a zero column is unchanged).

    Examples
    --------
    >>> fix_signs(np.array([[1.0, 0.5], [-3.0, 0.25]])).tolist()
    [[-1.0, 0.5], [3.0, 0.25]]
    """
    if vec.size == 0:
        return vec
    idx = np.argmax(np.abs(vec), axis=0)
    s = np.sign(vec[idx, np.arange(vec.shape[1])])
    return vec * np.where(s == 0, 1.0, s)


def dense_modes(K, M) -> tuple[np.ndarray, np.ndarray]:
    """All modes of a small pencil, block by block when it decouples exactly.

    A sparse model whose sparsity graph splits (the planar beam's axial and
    transverse motions) is solved one block at a time: the modes are then
    exactly pure, instead of mixing wherever an axial and a bending mode are
    nearly degenerate, and the solve is cheaper.  Unchecked: callers verify
    the modes they keep with :func:`verify_modes` (after :func:`split_rigid`).

    Parameters
    ----------
    K, M : ndarray or sparse matrix, shape (n, n)
        Symmetric stiffness and positive definite mass matrices.  Only a
        sparse pencil is split into blocks.

    Returns
    -------
    lam : ndarray, shape (n,)
        Ascending eigenvalues omega^2 ((rad/s)^2).
    vec : ndarray, shape (n, n)
        M-normalised modes (columns), signs fixed by :func:`fix_signs`.

    Examples
    --------
    >>> K = np.array([[2.0, -1.0], [-1.0, 2.0]])
    >>> lam, vec = dense_modes(K, np.eye(2))
    >>> lam.round(12).tolist()
    [1.0, 3.0]
    """
    if sp.issparse(K):
        from scipy.sparse.csgraph import connected_components
        pattern = (abs(sp.csr_array(K)) + abs(sp.csr_array(M))) != 0
        n_blocks, label = connected_components(pattern, directed=False)
        if n_blocks > 1:
            n = K.shape[0]
            lam_all = np.empty(n)
            vec_all = np.zeros((n, n))
            col = 0
            Kd, Md = _dense(K), _dense(M)
            for b in range(n_blocks):
                idx = np.flatnonzero(label == b)
                lam, vec = sla.eigh(Kd[np.ix_(idx, idx)], Md[np.ix_(idx, idx)])
                lam_all[col:col + idx.size] = lam
                vec_all[np.ix_(idx, np.arange(col, col + idx.size))] = vec
                col += idx.size
            order = np.argsort(lam_all, kind="stable")
            return lam_all[order], fix_signs(vec_all[:, order])
    lam, vec = sla.eigh(_dense(K), _dense(M))
    return lam, fix_signs(vec)


def sparse_lowest_modes(K, M, n_modes: int, n_extra: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Lowest ``n_modes + n_extra`` modes of a large sparse pencil: shift-invert Lanczos, then Rayleigh-Ritz.

    ARPACK (scipy's ``eigsh``) in shift-invert mode finds the subspace; a
    small negative shift (1e-8 of the omega^2 scale) keeps ``K - sigma M``
    non-singular with rigid modes.  On refined meshes the Lanczos eigenvalues
    carry round-off growing as h^-4 (0.3 % on the first mode of the 100x
    refined vehicle), while Rayleigh quotients of the same vectors do not, so
    the eigenvalues are re-solved on the subspace (``V^T K V``, ``V^T M V``):
    3e-6 there.  At least :data:`MIN_LANCZOS_MODES` are computed.  ``n_extra`` more modes are returned for the Sturm shift of
    :func:`verify_modes` (placed between mode ``n_modes`` and the next).
    Unchecked: callers verify with :func:`verify_modes`.

    Parameters
    ----------
    K, M : ndarray or sparse matrix, shape (n, n)
        Symmetric stiffness and positive definite mass matrices.
    n_modes : int
        Number of lowest modes wanted.
    n_extra : int
        Extra modes above them to return (for the Sturm shift).

    Returns
    -------
    lam : ndarray, shape (n_out,)
        Ascending Rayleigh-Ritz eigenvalues omega^2 ((rad/s)^2), with
        ``n_out = min(n_modes + n_extra, n - 1)``.
    vec : ndarray, shape (n, n_out)
        M-normalised modes (columns), signs fixed by :func:`fix_signs`.

    Raises
    ------
    FlexlvError
        If ARPACK fails or does not converge.

    Examples
    --------
    >>> import scipy.sparse as sp
    >>> n = 60                                        # fixed-free spring chain, unit masses
    >>> K = sp.diags([-np.ones(n - 1), np.r_[2.0 * np.ones(n - 1), 1.0], -np.ones(n - 1)], [-1, 0, 1])
    >>> lam, vec = sparse_lowest_modes(K, sp.eye(n), 2)
    >>> exact = 4 * np.sin((2 * np.arange(1, 3) - 1) * np.pi / (2 * (2 * n + 1)))**2
    >>> bool(np.allclose(lam, exact, rtol=1e-10))
    True
    """
    Kc = sp.csc_matrix(K)
    Mc = sp.csc_matrix(M)
    n_out = min(n_modes + n_extra, Kc.shape[0] - 1)
    k = min(max(n_out, MIN_LANCZOS_MODES), Kc.shape[0] - 1)
    sigma = -1e-8 * omega2_scale(Kc, Mc)
    # a fixed starting vector: ARPACK's random one would make the round-off differ run to run
    v0 = np.random.default_rng(0).standard_normal(Kc.shape[0])
    try:
        _, V = spla.eigsh(Kc, k=k, M=Mc, sigma=sigma, which="LM", v0=v0)
    except (spla.ArpackNoConvergence, spla.ArpackError, RuntimeError) as exc:
        raise FlexlvError(f"the sparse eigen-solver (ARPACK) failed on {Kc.shape[0]} DoFs: {exc}") from None
    Kr = V.T @ (Kc @ V)
    Mr = V.T @ (Mc @ V)
    lam, Y = sla.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T))
    vec = V[:, :] @ Y[:, :n_out]
    vec = vec / np.sqrt(np.einsum("ij,ij->j", vec, Mc @ vec))
    return lam[:n_out], fix_signs(vec)
