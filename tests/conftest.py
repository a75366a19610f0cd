import pytest

import flexlv


@pytest.fixture(scope="session")
def vehicle():
    return flexlv.paper_vehicle()


@pytest.fixture(scope="session")
def fem(vehicle):
    return flexlv.fem_model(vehicle)


@pytest.fixture(scope="session")
def reduced(vehicle):
    from flexlv.cms import method_names, reduce
    return {m: reduce(vehicle, m) for m in method_names()}


@pytest.fixture
def write_vehicle(tmp_path):
    """Write a modified copy of the paper's vehicle file; returns its path."""
    base = flexlv.PAPER_VEHICLE_FILE.read_text()

    def _write(replace_from=None, replace_to=None, text=None, name="v.toml"):
        t = text if text is not None else base
        if replace_from is not None:
            assert replace_from in t, replace_from
            t = t.replace(replace_from, replace_to, 1)
        p = tmp_path / name
        p.write_text(t)
        return p

    return _write


def single_beam_vehicle(n_elements=10, length=10.0, E=70e9, A=0.01, I=1e-5, rho=2700.0):
    part = flexlv.Part("beam", length, n_elements, E, A, I, rho)
    return flexlv.Vehicle("beam", (part,))
