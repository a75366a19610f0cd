"""flexlv's Table 1 against the paper's published Table 1 (the acceptance data)."""

import json

import numpy as np
import pytest

from flexlv.cli import main
from flexlv.published import paper_table1


def test_table1_is_shipped_as_printed():
    t = paper_table1()
    assert t.n_modes == 30 and t.methods == ("fem", "free-interface", "fixed-interface", "double-compatible")
    assert t.printed["fem"][3] == "6.257547462" and t.printed["fixed-interface"][4] == "17.00618790"
    assert all(np.all(t.natural_freq[m][:3] == 0) for m in t.methods)
    # the two antisymmetric booster modes are exactly degenerate in the published FEM (printed so)
    assert t.printed["fem"][19] == t.printed["fem"][20] == "198.7304932"


@pytest.mark.parametrize("method", ["fem", "free-interface", "double-compatible"])
def test_modes_command_agrees_with_published_table1(capsys, method):
    assert main(["modes", "--method", method, "-n", "30", "--format", "json"]) == 0
    got = np.array(json.loads(capsys.readouterr().out)["frequencies_hz"])
    pub = paper_table1().natural_freq[method]
    assert got.shape == (30,)
    assert np.all(np.abs(got[:3]) < 1e-3)  # rigid modes
    # observed max relative difference (rho = 2710): fem 2.6e-10, free-interface 2.2e-10,
    # double-compatible 2.5e-10 -- the printed ten significant figures
    assert np.abs(got[3:] / pub[3:] - 1).max() <= 1e-9


def test_our_fixed_interface_is_more_accurate_than_the_published_one(capsys):
    """The documented disagreement: at the paper's counts (56/10/10 fixed-interface modes + 4 interface
    DoFs) flexlv's Craig-Bampton model is far closer to the FEM than the published column is."""
    assert main(["modes", "--method", "all", "-n", "30", "--format", "json"]) == 0
    got = {d["method"]: np.array(d["frequencies_hz"]) for d in json.loads(capsys.readouterr().out)}
    pub = paper_table1().natural_freq
    ours = np.abs(got["fixed-interface"][3:] / got["fem"][3:] - 1)
    published = np.abs(pub["fixed-interface"][3:] / pub["fem"][3:] - 1)
    # observed: ours max 1.8e-3, median 4.5e-5; published max 0.667 (mode 30), median 1.3e-2
    assert ours.max() < 2e-3 and published.max() > 0.6
    assert np.all(ours < published)  # mode by mode
    # and the two columns are far apart: observed max 0.44, median 1.3e-2
    diff = np.abs(got["fixed-interface"][3:] / pub["fixed-interface"][3:] - 1)
    assert diff.max() > 0.4 and np.median(diff) > 1e-2
