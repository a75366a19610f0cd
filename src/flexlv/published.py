"""The paper's published numbers, shipped as data: Table 1.

``data/paper_table1.csv`` holds Table 1 of the paper exactly as printed (30
modes; FEM, free-interface, fixed-interface and double-compatible columns, Hz;
every digit as printed, ten significant figures).  They are the acceptance
data of flexlv: the report and the tests set flexlv's frequencies beside them.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import numpy as np

from .errors import FlexlvError

__all__ = ["PublishedTable1", "paper_table1", "PAPER_CITATION", "TABLE1_COLUMNS"]

#: Where the numbers come from.
PAPER_CITATION = ('"Dynamic Modeling and Active Control of a Strap-on Launch Vehicle", Table 1: '
                  '"The first thirty natural frequencies of the system"')
#: CSV column -> flexlv method name.
TABLE1_COLUMNS = {"fem_hz": "fem", "free_interface_hz": "free-interface",
                  "fixed_interface_hz": "fixed-interface", "double_compatible_hz": "double-compatible"}


@dataclass(frozen=True)
class PublishedTable1:
    """The paper's Table 1.

    Attributes
    ----------
    natural_freq : dict
        Method (``fem``, ``free-interface``, ``fixed-interface``,
        ``double-compatible``) -> the 30 published frequencies (Hz), modes 1-30
        (the first three are the rigid modes, printed as 0).
    printed : dict
        Method -> the same values as the strings printed in the paper.
    source : str
        The citation.
    """

    natural_freq: dict[str, np.ndarray]
    printed: dict[str, tuple[str, ...]]
    source: str

    @property
    def n_modes(self) -> int:
        return int(next(iter(self.natural_freq.values())).size)

    @property
    def methods(self) -> tuple[str, ...]:
        return tuple(self.natural_freq)

    def ratio(self, method: str) -> np.ndarray:
        """Return the published frequency ratios omega'/omega_0 of one method (method / published FEM).

        Parameters
        ----------
        method : str
            ``"fem"``, ``"free-interface"``, ``"fixed-interface"`` or
            ``"double-compatible"`` (another name raises ``FlexlvError`` naming the valid ones).

        Returns
        -------
        ndarray, shape (30,)
            Ratio per mode; NaN for the rigid modes (published FEM value 0).

        Examples
        --------
        >>> r = paper_table1().ratio("fixed-interface")   # 6.260776584 / 6.257547462
        >>> bool(np.isnan(r[0])), round(float(r[3]), 6)
        (True, 1.000516)
        """
        if method not in self.natural_freq:
            raise FlexlvError(f"no frequencies for method {method!r}; have: {', '.join(self.natural_freq)}")
        f0 = self.natural_freq["fem"]
        f = self.natural_freq[method]
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(f0 > 0, f / np.where(f0 > 0, f0, 1.0), np.nan)


@lru_cache(maxsize=1)
def paper_table1() -> PublishedTable1:
    """Table 1 of the paper, as printed (read from the shipped ``data/paper_table1.csv``).

    Returns
    -------
    PublishedTable1

    Examples
    --------
    >>> t = paper_table1()
    >>> t.n_modes, t.printed["fem"][3], float(t.natural_freq["fixed-interface"][29])
    (30, '6.257547462', 600.0447118)
    """
    text = resources.files("flexlv").joinpath("data/paper_table1.csv").read_text()
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    rows = list(csv.DictReader(lines))
    missing = set(TABLE1_COLUMNS) - set(rows[0] if rows else ())
    if missing or [int(r["mode"]) for r in rows] != list(range(1, len(rows) + 1)):
        raise FlexlvError(f"data/paper_table1.csv of the flexlv package is damaged (columns {sorted(missing)} "
                          f"missing or modes not 1..n); reinstall flexlv")
    printed = {m: tuple(r[c] for r in rows) for c, m in TABLE1_COLUMNS.items()}
    freq = {m: np.array([float(s) for s in v]) for m, v in printed.items()}
    for a in freq.values():
        a.setflags(write=False)
    return PublishedTable1(freq, printed, PAPER_CITATION)
