"""Published-number cases: the GCI procedure against Celik et al. (2008), Table 1
(``tests/test_gci.py`` asserts the same quantities)."""

from __future__ import annotations

import math
from pathlib import Path

from comparison.gci import celik_gci
from comparison.verify.case import result
from comparison.verify.quantity import q_abs, q_match
from comparison.verify.references import CELIK_TABLE1

__all__ = ["celik_h", "run_celik"]


def celik_h(area: float = CELIK_TABLE1["area"]) -> list[float]:
    """Representative cell sizes h = (A/N)^(1/2) of the three grids (only ratios matter)."""
    return [math.sqrt(area / n) for n in CELIK_TABLE1["N"]]


def run_celik(out_dir: Path | None = None) -> dict:
    """celik_gci on Table 1's first column against its published results."""
    res = celik_gci(celik_h(), CELIK_TABLE1["phi"])
    computed = {
        "r21": res.r21,
        "r32": res.r32,
        "p": res.p,
        "phi_ext21": res.phi_ext21,
        "e_a21 [%]": 100 * res.e_a21,
        "e_ext21 [%]": 100 * res.e_ext21,
        "GCI_fine21 [%]": 100 * res.gci_fine21,
        "GCI_fine21 [%] (pyGCS)": 100 * res.gci_fine21,
        "GCI_fine32 [%] (pyGCS)": 100 * res.gci_fine32,
        "asymptotic ratio (pyGCS)": res.asymptotic_ratio,
    }
    qs = [
        q_abs(name, ref, computed[name], tol, given=True)
        for name, (ref, tol) in CELIK_TABLE1["published"].items()
    ]
    qs.append(
        q_match(
            "convergence behaviour",
            res.behaviour == "monotone" and res.s == 1.0,
            "monotone (s = 1)",
            f"{res.behaviour} (s = {res.s:g})",
        )
    )
    return result(
        qs,
        {"h": celik_h(), "phi": list(CELIK_TABLE1["phi"]), "phi_ext21": res.phi_ext21},
        iterations=res.iterations,
    )
