"""A textbook Craig-Bampton assembly written here, as a second route for the fixed-interface method.

Independent of flexlv's synthesis code: only the element matrices (``flexlv.fem.element.frame_element``)
come from flexlv.  The vehicle is rebuilt from DESIGN.md section 1 with rho = 2710 kg/m^3 exactly, so these
tests do not depend on the shipped vehicle file.  Per part: assemble K, M; split the DoFs into boundary (b)
and internal (i); fixed-interface normal modes from ``eigh(K_ii, M_ii)``; static constraint modes
Psi = -K_ii^-1 K_ib; u = [Phi Psi; 0 I] [q; u_b].  Parts are joined by a Boolean localisation of their
boundary DoFs onto the global interface coordinates: at a hinge the translations w, u of the joint node are
one global coordinate shared by the three parts; a rotation that is a boundary DoF stays that part's own
global coordinate (a hinge transmits no moment), so it is never shared.
"""

import numpy as np
import pytest
import scipy.linalg as sla

import flexlv
from flexlv.fem.element import frame_element

E_PA, RHO = 72.0e9, 2710.0  # DESIGN.md section 1: rho = 2710 exactly
#: name -> (length m, elements, A m^2, I m^4, paper's retained count), in the paper's synthesis order
PAPER_PARTS = {
    "booster1": (15.0, 15, 0.5454, 0.3215, 10),
    "core": (55.0, 55, 1.2177, 1.5902, 56),
    "booster3": (15.0, 15, 0.5454, 0.3215, 10),
}
JOINT_NODES = (1, 14)  # z = 1 m and z = 14 m on every part (1 m elements)
W, U, TH = 0, 1, 2  # node DoF order of the paper: w, u, theta
PAPER_KEEP = {name: v[4] for name, v in PAPER_PARTS.items()}
KEEP_8_10 = {"booster1": 8, "core": 10, "booster3": 8}
ALL_COMPONENTS = {name: (W, U, TH) for name in PAPER_PARTS}
HINGE_COMPONENTS = {name: (W, U) for name in PAPER_PARTS}

# Table 1 of the paper, fixed-interface and FEM columns, modes 1-30, exactly as printed (Hz)
PUBLISHED_FIXED_HZ = np.array([
    0.0, 0.0, 0.0, 6.260776584, 17.00618790, 33.73066942, 35.89663154, 40.92238948, 42.23786273,
    57.11353444, 83.78225889, 94.50047629, 112.5485003, 134.0356723, 139.9611158, 146.1733369,
    149.4971315, 196.7897002, 198.8312922, 243.7940999, 252.9299302, 272.7681816, 275.3014763,
    393.1529713, 400.5682085, 432.2365507, 432.2377464, 450.7238274, 597.0855424, 600.0447118])
PUBLISHED_FEM_HZ = np.array([
    0.0, 0.0, 0.0, 6.257547462, 16.99514124, 33.70499731, 35.87814297, 40.89685357, 42.06611251,
    57.06375905, 83.51310303, 93.99667682, 111.8030430, 133.9019266, 139.6003092, 144.6580930,
    147.5340332, 184.7522475, 187.1890999, 198.7304932, 198.7304932, 225.5192127, 229.7160809,
    263.9473163, 271.5858569, 274.3502620, 283.2090256, 311.2561249, 332.6624587, 359.9277858])
ELASTIC = slice(3, 30)  # modes 4-30: the first three are the rigid modes


def part_matrices(length_m, n_elements, A_m2, I_m4):
    """Assembled K (N/m) and M (kg) of one uniform part, DoF 3*node + (w, u, theta)."""
    Ke, Me = frame_element(E_PA, A_m2, I_m4, RHO, length_m / n_elements)
    n = 3 * (n_elements + 1)
    K, M = np.zeros((n, n)), np.zeros((n, n))
    for e in range(n_elements):
        s = slice(3 * e, 3 * e + 6)
        K[s, s] += Ke
        M[s, s] += Me
    return K, M


PART_KM = {name: part_matrices(*v[:4]) for name, v in PAPER_PARTS.items()}


def craig_bampton(keep, boundary, rotations="own", return_matrices=False):
    """Textbook Craig-Bampton model of the three-part vehicle.

    Parameters
    ----------
    keep : dict
        Part -> number of fixed-interface normal modes kept.
    boundary : dict
        Part -> node components (W, U, TH) of each joint node that are boundary DoFs.
    rotations : {"own", "shared", "fixed"}
        What a boundary rotation becomes in the reduced model: each part's own coordinate (a hinge), one
        coordinate shared by the parts at that node (a rigid joint), or no coordinate at all (held at zero).

    Returns
    -------
    omega : ndarray
        Natural circular frequencies (rad/s), ascending, rigid modes clipped to >= 0.
    n_dofs : int
        Size of the reduced model.
    """
    def coordinate(name, node, c):  # global interface coordinate of a part's boundary DoF (None: held at 0)
        if c != TH or rotations == "shared":
            return ("shared", node, c)
        return (name, node, c) if rotations == "own" else None

    coords = []
    for name, comps in boundary.items():
        for node in JOINT_NODES:
            for c in comps:
                key = coordinate(name, node, c)
                if key is not None and key not in coords:
                    coords.append(key)
    n_q, n_b = sum(keep.values()), len(coords)
    Mr, Kr = np.zeros((n_q + n_b, n_q + n_b)), np.zeros((n_q + n_b, n_q + n_b))
    blocks, offset = {}, 0
    for name, (K, M) in PART_KM.items():
        local = [(node, c) for node in JOINT_NODES for c in boundary[name]]
        b = np.array([3 * node + c for node, c in local])
        i = np.setdiff1d(np.arange(K.shape[0]), b)
        Kii, Mii = K[np.ix_(i, i)], M[np.ix_(i, i)]
        lam, Phi = sla.eigh(Kii, Mii, subset_by_index=[0, keep[name] - 1])
        Psi = -np.linalg.solve(Kii, K[np.ix_(i, b)])
        L = np.zeros((b.size, n_b))  # Boolean localisation: part boundary DoF <- global coordinate
        for j, (node, c) in enumerate(local):
            key = coordinate(name, node, c)
            if key is not None:
                L[j, coords.index(key)] = 1.0
        T = np.zeros((K.shape[0], n_q + n_b))
        T[np.ix_(i, np.arange(offset, offset + keep[name]))] = Phi
        T[i, n_q:] = Psi @ L
        T[b, n_q:] = L
        Mr += T.T @ M @ T
        Kr += T.T @ K @ T
        blocks[name] = (T, lam, slice(offset, offset + keep[name]))
        offset += keep[name]
    lam = sla.eigvalsh(Kr, Mr)
    omega = np.sqrt(np.clip(lam, 0.0, None))
    if return_matrices:
        return omega, Kr.shape[0], Kr, Mr, blocks, lam
    return omega, Kr.shape[0]


def paper_vehicle_2710():
    """The paper's vehicle as flexlv objects, built from DESIGN.md section 1 (not from the shipped file)."""
    parts = tuple(flexlv.Part(name, L, n, E_PA, A, I, RHO, 0.0, k) for name, (L, n, A, I, k) in PAPER_PARTS.items())
    joints = tuple(flexlv.Joint(b, "core", float(z), "hinge") for b in ("booster1", "booster3") for z in JOINT_NODES)
    return flexlv.Vehicle("paper vehicle, rho = 2710", parts, joints, main_part="core")


def test_every_fixed_interface_mode_kept_gives_the_published_fem_column():
    # all internal modes kept: the CB transformation is square and invertible, so this is the hinged FEM
    # (264 - 8 = 256 DoFs); it checks the data of DESIGN.md and this assembly against the paper's FEM column
    keep = {name: 3 * (v[1] + 1) - 2 * len(JOINT_NODES) for name, v in PAPER_PARTS.items()}
    omega, n = craig_bampton(keep, HINGE_COMPONENTS)
    assert n == 256
    f = omega[:30] / (2 * np.pi)
    assert np.abs(f[ELASTIC] / PUBLISHED_FEM_HZ[ELASTIC] - 1).max() < 1e-9  # observed 2.6e-10 (printed digits)
    assert f[:3].max() < 1e-4 and f[3] > 6.0  # exactly three rigid modes (observed rigid f <= 4.7e-5 Hz)


def test_hinge_boundaries_at_the_papers_counts_equal_flexlv_fixed_interface():
    omega, n, Kr, Mr, blocks, _ = craig_bampton(PAPER_KEEP, HINGE_COMPONENTS, return_matrices=True)
    assert n == 80  # 56 + 10 + 10 fixed-interface modes + 4 shared interface translations
    # textbook structure: mass-normalised fixed-interface modes, K block-diagonal between modes and boundary
    nq = sum(PAPER_KEEP.values())
    assert np.allclose(Mr[:nq, :nq], np.eye(nq), rtol=0, atol=5e-14)  # observed 4.3e-15
    k_modal = np.concatenate([blocks[name][1] for name in PAPER_PARTS])
    assert np.abs(Kr[:nq, :nq] - np.diag(k_modal)).max() < 5e-14 * k_modal.max()  # observed 5.0e-15
    assert np.abs(Kr[:nq, nq:]).max() < 2e-14 * np.abs(Kr).max()  # constraint modes K-orthogonal: obs. 2.2e-15
    r = flexlv.reduce(paper_vehicle_2710(), "fixed-interface")
    assert r.n_dofs == n
    f_flexlv = r.frequencies(30)
    f = omega[:30] / (2 * np.pi)
    assert np.abs(f[ELASTIC] / f_flexlv[ELASTIC] - 1).max() < 5e-10  # observed 5.1e-11
    assert f[:3].max() < 1e-4 and np.all(f_flexlv[:3] == 0.0)  # observed rigid f <= 1.4e-5 Hz


def test_rotations_clamped_8_10_with_pi_3_14_reproduce_the_published_fixed_interface_column():
    """The claim of flexlv.comparison.craig_bampton_scan, checked independently.

    Every DoF (w, u, theta) of each joint node is a boundary DoF: the fixed-interface modes have the joint
    rotations clamped too.  The hinge still transmits no moment, so each part's two boundary rotations are its
    own coordinates of the reduced model: 8 + 10 + 8 modes + 4 shared translations + 3 x 2 rotations = 36.
    """
    omega, n = craig_bampton(KEEP_8_10, ALL_COMPONENTS)
    assert n == 36
    f_314 = omega[:30] / (2 * 3.14)
    rel = np.abs(f_314[ELASTIC] / PUBLISHED_FIXED_HZ[ELASTIC] - 1)
    assert rel.max() < 1e-9  # observed 5.5e-10 (mode 24, 2.2 units of its last printed digit)
    assert np.median(rel) < 3e-10  # observed 1.0e-10: the other modes sit at the printed rounding
    # the exact conversion is off by exactly 1 - 3.14/pi = 5.07e-4 at every mode
    f_exact = omega[:30] / (2 * np.pi)
    off = f_exact[ELASTIC] / PUBLISHED_FIXED_HZ[ELASTIC] - 1
    assert np.abs(off - (3.14 / np.pi - 1)).max() < 1e-9  # observed 5.5e-10
    assert np.all(np.abs(off) > 5.0e-4)
    assert f_exact[:3].max() < 1e-4


@pytest.mark.parametrize("keep,boundary,rotations,observed", [
    (KEEP_8_10, ALL_COMPONENTS, "shared", 0.910),  # rotations shared (a rigid joint), 32 DoFs
    (KEEP_8_10, ALL_COMPONENTS, "fixed", 1.103),  # joint rotations held at zero in the model too, 30 DoFs
    (KEEP_8_10, HINGE_COMPONENTS, "own", 0.455),  # rotations free in the fixed-interface modes, 30 DoFs
    (KEEP_8_10, {"booster1": (W, U, TH), "core": (W, U), "booster3": (W, U, TH)}, "own", 0.455),  # boosters only
    (KEEP_8_10, {"booster1": (W, U), "core": (W, U, TH), "booster3": (W, U)}, "own", 0.0429),  # core only
    (PAPER_KEEP, ALL_COMPONENTS, "own", 0.442),  # rotations clamped at the paper's 10/56/10 counts
    (PAPER_KEEP, HINGE_COMPONENTS, "own", 0.442),  # the textbook model at the paper's counts
])
def test_other_readings_do_not_give_the_published_column(keep, boundary, rotations, observed):
    # the match above is specific: the neighbouring readings miss the published column by 4 % or more
    omega, _ = craig_bampton(keep, boundary, rotations=rotations)
    rel = np.abs(omega[:30][ELASTIC] / (2 * 3.14) / PUBLISHED_FIXED_HZ[ELASTIC] - 1).max()
    assert rel == pytest.approx(observed, rel=0.01)  # regression pin of these variants' misses (observed values)
    assert rel > 0.04
