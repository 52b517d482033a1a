"""Fixtures shared by several test modules.

- ``bie_reference_a0_5``: the gold file ``tests/data/bie_reference_a0_5.json`` (read once
  per session): the converged contact radius ``a(t)`` of ``a0 = 5`` on ``t in [0, 3]``.
- ``hertz_pressure``: the Hertz pressure of unit load, the isothermal limit of every scheme.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="session")
def bie_reference_a0_5() -> dict:
    """The gold reference ``tests/data/bie_reference_a0_5.json`` with its series as arrays.

    What it is: ``a(t)`` [a_cr] of ``a0 = 5`` at ``t = 0, 0.025, ..., 3`` [a_cr^2 / k]
    (``"t"``, ``"a"``), with a per-time bound on its own error (``"error_estimate"``,
    absolute [a_cr]; at most 2.4e-5 of ``a``) and the observed time order per output.
    How it was produced: ``python benchmarks/bie_reference.py --out
    tests/data/bie_reference_a0_5.json`` (the fast scheme, Richardson over
    ``dt = 0.025, 0.0125, 0.00625`` at 22 basis functions and over 14 and 22 functions at
    ``dt = 0.0125``; the script's docstring has the details).  The other keys (``"levels"``,
    ``"method"``, ``"wall_s"``, ...) are returned as stored.
    """
    raw = json.loads((DATA / "bie_reference_a0_5.json").read_text(encoding="utf-8"))
    series = ("t", "a", "error_estimate", "observed_dt_order")
    return {k: (np.asarray(v, dtype=float) if k in series else v) for k, v in raw.items()}


@pytest.fixture(scope="session")
def hertz_pressure():
    """``p(r, a) = 3 / (2 pi a^2) sqrt(1 - r^2 / a^2)`` [P / a_cr^2] for ``r`` [a_cr] (zero
    outside the contact radius ``a`` [a_cr]): the Hertz pressure of unit load."""

    def p(r, a):
        r = np.asarray(r, dtype=float)
        return 3.0 / (2.0 * np.pi * a**2) * np.sqrt(np.clip(1.0 - (r / a) ** 2, 0.0, None))

    return p
