"""Mutation kills for ``flexlv.coefficient_plant`` (issue 16, item 5): each test checks an independent reference.

* coefficients of a tiny uniform beam against their closed forms (m = rho A L, I = m L^2/12 + rho I L, the
  thrust-weighted gimbal station written out by hand), every physical field against the argument it records;
* the documented mode-keeping rule against the symmetry of a uniform beam (engines placed symmetrically
  excite only the symmetric bending modes; a sensor at the middle sees no rotation of them), its relative
  threshold against a thrust scaled by 1e-10, and the rigid-only Ritz model (no elastic mode at all);
* the markdown report parsed back: every value equals the dataclass field, every formula evaluates to the
  coefficient it names from the physical inputs printed beside it, every unit is the field's unit;
* the documented bad-input contract (the message names the field) and the documented defaults.
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

import flexlv
from flexlv.coefficient_plant import (
    BendingModeCoefficients,
    PitchCoefficients,
    coefficient_pitch_plant,
    pitch_coefficients,
)
from flexlv.errors import FlexlvError
from flexlv.model import StructuralModel

# A 10 m uniform aluminium-like beam in 4 elements (nodes every 2.5 m), 270 kg: every coefficient is a hand formula.
L, RHO, AREA, I_SEC = 10.0, 2700.0, 0.01, 1e-5
MASS = RHO * AREA * L
INERTIA = MASS * L**2 / 12 + RHO * I_SEC * L              # slender-beam pitch inertia plus the rotary inertia
# speed, area and thrust below 1 (m/s, m^2, N) are valid: the checks are > 0, not > 1
AERO = dict(speed_m_s=0.5, q_bar_Pa=2.0, cn_alpha_per_rad=1.5, centre_of_pressure_z_m=7.0, reference_area_m2=0.5,
            sensor_z_m=5.0)
RIGID = dict(A6=3.1, K1=2.3, a1=-0.021, a3=26.0, a4=-24.5, V=430.0)
MODE = dict(freq_rad=39.3, damping=0.005, gimbal_force=1.7e-3, sensor_slope=2.1e-4, sensor_disp=-1.1e-3)


def _beam(*engines):
    part = flexlv.Part("beam", L, 4, 70e9, AREA, I_SEC, RHO)
    return flexlv.Vehicle("beam", (part,), engines=tuple(flexlv.Engine(n, "beam", z, t) for n, z, t in engines))


@pytest.fixture(scope="module")
def asym():
    # 0.3 N at 2.5 m and 0.2 N at 7.5 m: x_g = (0.3 * 2.5 + 0.2 * 7.5) / 0.5 = 4.5 m, l_c = 5 - 4.5 = 0.5 m
    return flexlv.fem_model(_beam(("e1", 2.5, 0.3), ("e2", 7.5, 0.2)))


@pytest.fixture(scope="module")
def sym():
    # equal engines at 2.5 m and 7.5 m: a load symmetric about the middle (x_g = x_cg = 5 m)
    return flexlv.fem_model(_beam(("e1", 2.5, 0.25), ("e2", 7.5, 0.25)))


def _symmetric_bending_labels(model):
    """Elastic modes the symmetric gimbal load excites: the work of the two point loads, w(2.5) + w(7.5)."""
    basis = model.modal_analysis()
    phi = basis.shapes[:, 3:]
    work = (model.output_matrix("w", 2.5) + model.output_matrix("w", 7.5)) @ phi
    return [basis.labels[3 + j] for j in np.flatnonzero(np.abs(work) > 1e-6 * np.abs(work).max())]


# ------------------------------------------------------------------ coefficients from a model
def test_tiny_beam_coefficients_are_the_closed_forms(asym):
    c = pitch_coefficients(asym, **AERO, axial_force_N=0.1)
    T, A, x_cg, x_g = 0.5, 0.1, L / 2, 4.5
    n_a = AERO["q_bar_Pa"] * AERO["reference_area_m2"] * AERO["cn_alpha_per_rad"]
    tol = 2e-15                                                  # observed <= 2.2e-16 (1 ulp)
    assert c.mass_kg == pytest.approx(MASS, rel=tol)
    assert c.mass_centre_z_m == pytest.approx(x_cg, rel=tol)
    assert c.pitch_inertia_kg_m2 == pytest.approx(INERTIA, rel=tol)
    assert c.gimbal_z_m == pytest.approx(x_g, rel=tol)
    assert c.gimbal_arm_m == pytest.approx(x_cg - x_g, rel=tol)
    assert c.K1 == pytest.approx(T * (x_cg - x_g) / INERTIA, rel=tol)
    assert c.a3 == pytest.approx(T / MASS, rel=tol)
    assert c.a4 == pytest.approx(-(T - A) / MASS, rel=tol)
    assert c.A6 == pytest.approx(n_a * (AERO["centre_of_pressure_z_m"] - x_cg) / INERTIA, rel=tol)
    assert c.a1 == pytest.approx(-n_a / (MASS * AERO["speed_m_s"]), rel=tol)
    assert c.V == AERO["speed_m_s"]
    # every physical field records the argument (or the vehicle's number) it came from
    assert (c.cn_alpha_per_rad, c.centre_of_pressure_z_m, c.q_bar_Pa, c.reference_area_m2, c.sensor_z_m) == \
        (AERO["cn_alpha_per_rad"], AERO["centre_of_pressure_z_m"], AERO["q_bar_Pa"], AERO["reference_area_m2"],
         AERO["sensor_z_m"])
    assert c.thrust_N == pytest.approx(T, rel=tol) and c.axial_force_N == A and c.method == "fem"
    # an explicit thrust below 1 N is valid too (and scales the thrust terms)
    low = pitch_coefficients(asym, **AERO, thrust_N=0.4)
    assert low.thrust_N == 0.4 and low.a3 == pytest.approx(0.4 / MASS, rel=tol)


def test_kept_modes_follow_the_documented_rule_on_a_symmetric_beam(sym):
    # gimbal and sensor at symmetric places: the symmetric load excites only the symmetric bending modes
    # (antisymmetric: g = 0 to round-off; axial: exactly 0); at the middle the sensor sees their w, not their slope
    want = _symmetric_bending_labels(sym)
    assert len(want) == 4                                        # 4 of the 12 elastic modes of 15 DoFs
    c = pitch_coefficients(sym, **AERO)
    assert [m.label for m in c.modes] == want
    assert c.K1 == 0.0 and c.gimbal_arm_m == 0.0                 # x_g = x_cg: no gimbal moment
    slopes = np.array([m.sensor_slope for m in c.modes])
    disps = np.array([m.sensor_disp for m in c.modes])
    assert np.abs(slopes).max() < 1e-12 * np.abs(disps).max()    # observed 1.5e-14
    # n_modes: all of them, none, the lowest two
    assert [m.label for m in pitch_coefficients(sym, **AERO, n_modes=len(want)).modes] == want
    none = pitch_coefficients(sym, **AERO, n_modes=0)
    assert none.modes == () and none.plant().nstates == 4
    assert [m.label for m in pitch_coefficients(sym, **AERO, n_modes=2).modes] == want[:2]
    with pytest.raises(FlexlvError, match="n_modes = 5 but"):
        pitch_coefficients(sym, **AERO, n_modes=len(want) + 1)
    # an undamped mode is valid (damping >= 0)
    assert [m.damping for m in pitch_coefficients(sym, **AERO, damping=0.0).modes] == [0.0] * 4


def test_the_coupling_threshold_is_relative(sym):
    # thrust x 1e-10: every g_i x 1e-10 and the same modes (the threshold is a fraction of the largest g_i)
    base = pitch_coefficients(sym, **AERO)
    tiny = pitch_coefficients(sym, **AERO, thrust_N=0.5e-10)
    assert [m.label for m in tiny.modes] == [m.label for m in base.modes]
    np.testing.assert_allclose([m.gimbal_force for m in tiny.modes],
                               [1e-10 * m.gimbal_force for m in base.modes], rtol=2e-15)   # observed 2.2e-16


def test_a_rigid_only_model_has_no_bending_modes(asym):
    # Ritz model on the three rigid shapes alone (M = I, K = 0): the same rigid coefficients, no elastic mode
    q = asym.rigid_body_modes()
    R = asym.recovery.toarray() if hasattr(asym.recovery, "toarray") else np.asarray(asym.recovery)
    rigid = StructuralModel(M=np.eye(3), K=np.zeros((3, 3)), recovery=R @ q, parts=asym.parts, method="rigid",
                            coordinate_labels=("axial", "transverse", "pitch"))
    c = pitch_coefficients(rigid, **AERO)
    full = pitch_coefficients(asym, **AERO)
    assert c.modes == () and c.method == "rigid"
    for name in ("A6", "K1", "a1", "a3", "a4"):
        assert getattr(c, name) == pytest.approx(getattr(full, name), rel=2e-15)   # observed: identical


def test_a_model_without_the_vehicles_rigid_modes_is_refused():
    # documented: the model must carry the vehicle's three rigid modes (labelled by model.py only when the
    # geometric rigid shapes are represented); here the eigen-solution still finds 3 zero modes
    model = flexlv.fem_model(_beam(("e1", 0.0, 1.0)))
    object.__setattr__(model, "rigid_body_modes", lambda: None)
    assert model.modal_analysis().n_rigid == 3
    with pytest.raises(FlexlvError, match="three rigid modes"):
        pitch_coefficients(model, **AERO)


@pytest.mark.parametrize("name", ["speed_m_s", "q_bar_Pa", "reference_area_m2", "cn_alpha_per_rad",
                                  "centre_of_pressure_z_m", "axial_force_N", "sensor_z_m", "thrust_N"])
@pytest.mark.parametrize("bad", [float("nan"), True])
def test_non_finite_or_boolean_arguments_name_the_field(asym, name, bad):
    with pytest.raises(FlexlvError) as exc:
        pitch_coefficients(asym, **dict(AERO, **{name: bad}))
    assert str(exc.value).startswith(f"{name} must be a finite number")


def test_zero_speed_is_refused_as_speed_m_s(asym):
    with pytest.raises(FlexlvError, match="^speed_m_s must be > 0"):
        pitch_coefficients(asym, **dict(AERO, speed_m_s=0.0))


# ------------------------------------------------------------------ the dataclasses
@pytest.mark.parametrize("field", ["mass_kg", "pitch_inertia_kg_m2", "q_bar_Pa", "sensor_z_m"])
@pytest.mark.parametrize("bad", [float("nan"), True])
def test_physical_fields_are_checked_and_named(field, bad):
    with pytest.raises(FlexlvError) as exc:
        PitchCoefficients(**RIGID, **{field: bad})
    assert str(exc.value).startswith(f"{field} must be a finite number")
    assert PitchCoefficients(**RIGID, **{field: "2.5"}).to_json()[field] == 2.5   # converted to float


@pytest.mark.parametrize("modes", [5, {1, 2}, (m for m in [MODE])])
def test_modes_that_are_not_a_list_are_refused(modes):
    with pytest.raises(FlexlvError, match="modes must be a list of modes"):
        PitchCoefficients(**RIGID, modes=modes)


def test_values_below_one_and_zero_damping_are_valid():
    c = PitchCoefficients(**dict(RIGID, V=0.5), modes=[dict(MODE, freq_rad=0.5, damping=0.0)])
    assert c.V == 0.5 and (c.modes[0].freq_rad, c.modes[0].damping) == (0.5, 0.0)
    with pytest.raises(FlexlvError) as exc:
        BendingModeCoefficients(**dict(MODE, damping=True))
    assert str(exc.value).startswith("damping must be a finite number")


def test_labels_may_contain_underscores_and_default_names():
    sys = coefficient_pitch_plant(**RIGID, modes=[dict(MODE, label="first_bending")])
    assert sys.state_labels[4:] == ["eta_first_bending", "etadot_first_bending"]
    # the rule as coded: '_' is allowed between letters and digits, but a label needs at least one of them
    with pytest.raises(FlexlvError, match=r"modes\[0\]\.label must be letters"):
        coefficient_pitch_plant(**RIGID, modes=[dict(MODE, label="__")])
    # the documented default system name, both routes
    assert sys.name == "coefficient_pitch_plant"
    assert PitchCoefficients(**RIGID).plant().name == "coefficient_pitch_plant"


def test_json_instability_root_is_the_cubics_largest_root():
    c = PitchCoefficients(**RIGID, modes=[MODE])
    d = json.loads(json.dumps(c.to_json()))
    roots = np.roots([1.0, -RIGID["a1"], -RIGID["A6"], -RIGID["a4"] * RIGID["A6"] / RIGID["V"]])
    assert d["instability_root_rad_s"] == pytest.approx(roots.real.max(), rel=1e-12)
    assert d["modes"] == [dict(MODE, label="bending1")]


# ------------------------------------------------------------------ the markdown report
def _tables(md):
    """Parse the report: blank-line-separated markdown tables -> list of (header cells, rows of cells)."""
    tables = []
    for block in md.split("\n\n"):
        lines = block.split("\n")
        assert all(ln.startswith("| ") and ln.endswith(" |") or ln.startswith("|---") for ln in lines), block
        cells = [[c.strip() for c in ln[1:-1].split("|")] for ln in lines]
        assert lines[1] == "|" + "---|" * len(cells[0]), lines[1]
        assert all(len(r) == len(cells[0]) for r in cells[2:])
        tables.append((cells[0], cells[2:]))
    return tables


def _evaluate(formula, symbols):
    """A report formula in math notation (juxtaposition is a product: ``T l_c / I``) evaluated on ``symbols``."""
    out = []
    for tok in re.findall(r"[A-Za-z_]\w*|\d+(?:\.\d*)?|\S", formula):
        after_operand = out and (out[-1][-1].isalnum() or out[-1] == ")") and out[-1] != "sqrt"
        if after_operand and (tok[0].isalnum() or tok[0] == "_" or tok == "("):
            out.append("*")
        out.append(tok)
    return eval(" ".join(out), {"__builtins__": {}, "sqrt": math.sqrt}, symbols)


# the unit each physical field's name states (the naming convention: _kg, _kg_m2, _m, _m2, _Pa, _N, _per_rad)
_SUFFIX_UNITS = [("_kg_m2", "kg m^2"), ("_kg", "kg"), ("_m2", "m^2"), ("_m", "m"), ("_Pa", "Pa"), ("_N", "N"),
                 ("_per_rad", "1/rad")]
# the symbol each physical row gives, in the notation of the docstrings and docs/coefficient-plant.md
_PHYSICAL = {"m": "mass_kg", "I (about x_cg)": "pitch_inertia_kg_m2", "x_cg": "mass_centre_z_m",
             "C_N_alpha": "cn_alpha_per_rad", "x_cp": "centre_of_pressure_z_m", "q_bar": "q_bar_Pa",
             "S": "reference_area_m2", "T": "thrust_N", "A": "axial_force_N", "x_g": "gimbal_z_m",
             "l_c = x_cg - x_g": "gimbal_arm_m", "sensor station": "sensor_z_m"}
# docs/coefficient-plant.md's coefficient table: name, field, unit
_COEFFICIENTS = [("A6 = mu_alpha", "A6", "1/s^2"), ("K1 = mu_c", "K1", "1/s^2/rad"), ("a1", "a1", "1/s"),
                 ("a3", "a3", "m/s^2/rad"), ("a4", "a4", "m/s^2"), ("V", "V", "m/s"),
                 ("instability root", "instability_root_rad_s", "1/s")]


def test_markdown_report_reads_back_as_the_coefficients(asym):
    c = pitch_coefficients(asym, **AERO, axial_force_N=0.1, n_modes=2)
    tables = _tables(c.to_markdown())
    assert [t[0] for t in tables] == [["coefficient", "value", "unit", "formula"], ["physical input", "value", "unit"],
                                      ["mode", "freq (Hz)", "zeta", "g_i", "sigma_i", "phi_i"]]
    (_, coef), (_, phys), (_, modes) = tables
    # physical inputs: each value is its field (6 significant digits), each unit the one its field name states
    assert [r[0] for r in phys] == list(_PHYSICAL)
    symbols = {}
    for label, value, unit in phys:
        field = _PHYSICAL[label]
        assert float(value) == pytest.approx(getattr(c, field), rel=5e-6, abs=1e-12)
        assert unit == next(u for s, u in _SUFFIX_UNITS if field.endswith(s)), label
        if label != "sensor station":
            symbols[label.split(" ")[0]] = float(value)
    assert symbols["l_c"] == pytest.approx(_evaluate("x_cg - x_g", symbols), abs=1e-5)   # the row's own formula
    # coefficients: each value is its field, and each formula evaluates to it from the physical rows
    assert [(r[0], r[2]) for r in coef] == [(n, u) for n, _, u in _COEFFICIENTS]
    symbols.update(q=symbols["q_bar"], C_Na=symbols["C_N_alpha"])   # the formulas' short names
    for (name, field, _), (_, value, _, formula) in zip(_COEFFICIENTS, coef):
        want = getattr(c, field)
        assert float(value) == pytest.approx(want, rel=5e-6), name
        symbols[name.split(" ")[0]] = want
        if field == "V":
            assert formula == "speed"
        elif field == "instability_root_rad_s":
            # "largest real rigid pole (~ sqrt(A6))": the approximation holds to the drift coupling's order
            approx = re.fullmatch(r"largest real rigid pole \(~ (.+)\)", formula).group(1)
            eps1 = c.a1 / 2 + c.a4 / (2 * c.V)
            assert abs(_evaluate(approx, symbols) - want) <= 1.2 * abs(eps1)   # observed 0.99 |eps1|
        else:
            assert _evaluate(formula, dict(symbols, V=c.V)) == pytest.approx(want, rel=2e-5), name
    # modes: label, frequency in Hz (freq_rad / 2 pi), damping, g_i, sigma_i, phi_i
    assert [r[0] for r in modes] == [m.label for m in c.modes] == ["mode4", "mode5"]
    for row, m in zip(modes, c.modes):
        assert float(row[1]) == pytest.approx(m.freq_rad / (2 * math.pi), abs=5e-5)
        assert float(row[2]) == pytest.approx(m.damping, rel=5e-4)
        for cell, want in zip(row[3:], (m.gimbal_force, m.sensor_slope, m.sensor_disp)):
            assert float(cell) == pytest.approx(want, rel=5e-6)
