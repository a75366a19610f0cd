"""The Craig-Bampton scan against the published fixed-interface column: its own logic, and its result."""

import json

import numpy as np
import pytest

import flexlv
from flexlv.comparison import CB_VARIANTS, craig_bampton_scan
from flexlv.published import paper_table1


@pytest.fixture(scope="module")
def vehicle():
    return flexlv.paper_vehicle()


@pytest.fixture(scope="module")
def scan(vehicle):
    return craig_bampton_scan(vehicle)  # the default grid, every variant: ~2.5 s on one core


def test_textbook_rows_equal_direct_reductions(vehicle):
    # second route: flexlv.reduce's fixed-interface model at the same counts, against its own FEM column
    fem = flexlv.fem_model(vehicle).frequencies(30)
    s = craig_bampton_scan(vehicle, reference_hz=fem, booster_grid=(8, 10), core_grid=(12, 56),
                           variants=["textbook"])
    for k1, k2 in ((8, 12), (10, 56), (10, 12)):
        cb = flexlv.reduce(vehicle, "fixed-interface", keep={"booster1": k1, "core": k2, "booster3": k1})
        e = np.abs(cb.frequencies(30)[3:] / fem[3:] - 1)
        row = s.row("textbook", k1, k2)
        assert row.n_dofs == cb.n_dofs == 2 * k1 + k2 + 4
        assert row.max_rel_diff == pytest.approx(e.max(), rel=1e-8, abs=1e-12)  # observed 5.5e-12 apart
        assert row.median_rel_diff == pytest.approx(np.median(e), rel=1e-6, abs=1e-12)


def test_paper_counts_row_is_the_direct_comparison(vehicle, scan):
    cb = flexlv.reduce(vehicle, "fixed-interface")  # the paper's 56/10/10
    pub = paper_table1().natural_freq["fixed-interface"]
    e = np.abs(cb.frequencies(30)[3:] / pub[3:] - 1)
    row = scan.row("textbook", 10, 56)
    assert row.max_rel_diff == pytest.approx(e.max(), rel=1e-9)  # observed 0.4418
    assert row.median_rel_diff == pytest.approx(np.median(e), rel=1e-6)


def test_best_row_is_the_minimum(scan):
    for key in ("max_rel_diff", "median_rel_diff"):
        for variant in CB_VARIANTS:
            rows = [r for r in scan.rows if r.variant == variant]
            best = scan.best(1, key=key, variant=variant)[0]
            assert getattr(best, key) == min(getattr(r, key) for r in rows)
    assert scan.best(3) == sorted(scan.rows, key=lambda r: (r.max_rel_diff, r.n_dofs))[:3]
    assert len({(r.variant, r.hz_conversion, r.booster_modes, r.core_modes) for r in scan.rows}) == len(scan.rows)
    d = json.loads(scan.to_json())
    assert len(d["rows"]) == len(scan.rows) and d["modes"] == [4, 30]


def test_no_textbook_count_gives_the_published_column(scan):
    # evidence, not a fit: the best textbook Craig-Bampton model of the grid is 21 % off somewhere
    best = scan.best(1, variant="textbook", hz_conversion="2 pi")[0]
    assert best.max_rel_diff > 0.2  # observed 0.214 (boosters 44, core 12)
    assert scan.best(1, variant="no-rotary-inertia")[0].max_rel_diff > 0.18  # observed 0.185
    assert scan.best(1, variant="rigid-joints")[0].max_rel_diff > 0.9  # observed 0.904


def test_published_column_is_rotations_clamped_8_10_with_pi_3_14(scan):
    """The one model of the scan that reproduces the published column to its printed digits: interface
    rotations clamped too, 8 fixed-interface modes per booster and 10 of the core (36 DoFs), and the
    rad/s -> Hz conversion with pi = 3.14.  With the exact 2 pi every mode is off by the same 5.07e-4
    (= 1 - 3.14/pi), which is what singles out the conversion."""
    best = scan.best(1)[0]
    assert (best.variant, best.booster_modes, best.core_modes, best.hz_conversion, best.n_dofs) == \
        ("rotations-clamped", 8, 10, "2 x 3.14", 36)
    assert best.max_rel_diff < 1e-9  # observed 5.5e-10
    exact = scan.row("rotations-clamped", 8, 10, "2 pi")
    assert exact.max_rel_diff == pytest.approx(1 - 3.14 / np.pi, rel=1e-5)
    assert exact.median_rel_diff == pytest.approx(1 - 3.14 / np.pi, rel=1e-5)
    # the runner-up of any other model is 2.7e-3 away (9/10 with pi = 3.14)
    second = [r for r in scan.best(5) if (r.booster_modes, r.core_modes) != (8, 10)][0]
    assert second.max_rel_diff > 1e-3


def test_bad_scan_input(vehicle):
    with pytest.raises(flexlv.FlexlvError, match="unknown Craig-Bampton variant 'guyan'"):
        craig_bampton_scan(vehicle, variants=["guyan"])
    with pytest.raises(flexlv.FlexlvError, match="start `modes` after the rigid modes"):
        craig_bampton_scan(vehicle, modes=(1, 30))
