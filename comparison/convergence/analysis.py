"""Analysis of ladders: observed orders, Celik GCI and BIE-vs-FE agreement.

Part of :mod:`comparison.convergence`. :func:`analyse` turns one ladder's values of one
quantity into a table row; :func:`agreement` compares the BIE and FE rows.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from comparison.gci import ROY_SAFETY, GCIError, celik_gci, roy_gci
from comparison.order_fit import least_squares_order
from fem_reference.heat import FORMAL_ORDER as FE_SCHEME_ORDER

__all__ = [
    "RANGE_SAFETY",
    "P_BOUNDS",
    "FORMAL_ORDER",
    "analyse",
    "agreement",
    "formal_order",
]


# ---------------------------------------------------------------------------- analysis
#: safety factor of the data-range band of a non-monotone ladder (as Celik's three-grid Fs)
RANGE_SAFETY = 1.25
#: least-squares order search interval; an order on its bound is reported as such
P_BOUNDS = (0.05, 12.0)
#: formal order of each (solver, vary) ladder, for Roy's bounded-order GCI
#: (:func:`comparison.gci.roy_gci`); ladders not listed keep Celik's band.  FE in dt: the
#: order of the runs' time scheme (:func:`formal_order`, ``fem_reference.heat.FORMAL_ORDER``;
#: BDF2's 2 where the runs do not name it); the contact radius is first order in the radial
#: spacing (docs/fem-mesh.md) and bounds the level and together ladders (a faster quantity,
#: T, then gets a wider, safe band).  BIE fast: second order in dt (trapezoidal product
#: integration; tests/test_convergence.py)
FORMAL_ORDER = {
    ("fem", "dt"): 2.0,
    ("fem", "level"): 1.0,
    ("fem", "dt+level"): 1.0,
    ("bie-fast", "dt"): 2.0,
}


def formal_order(solver: str, vary: str, scheme: str | None = None) -> float | None:
    """Formal order of a ladder: :data:`FORMAL_ORDER`, the FE dt ladder's from the time
    scheme its runs report (``stats["scheme"]``), if any."""
    if (solver, vary) == ("fem", "dt") and scheme in FE_SCHEME_ORDER:
        return float(FE_SCHEME_ORDER[scheme])
    return FORMAL_ORDER.get((solver, vary))


def analyse(
    h: Sequence[float],
    phi: Sequence[float],
    n_fit: int | None = None,
    p_formal: float | None = None,
) -> dict:
    """Order by least squares on the finest ``n_fit`` levels + Celik GCI of the 3 finest.

    ``n_fit`` None: all levels up to 4 (the finest four). Returns a flat dict (a table row)
    that also carries the ``value`` and ``band`` used for cross-solver statements:

    * monotone ladder: ``value = phi_ext21`` (Richardson), ``band = GCI21 |phi1|``;
    * monotone, but with ``p_formal`` given and Celik's order more than 10% away from it
      (Roy 2010, :func:`comparison.gci.roy_gci`): not asymptotic, so no extrapolation,
      ``value = phi1`` and ``band = 3 e_a21 |phi1| / (r21^q - 1)``, ``q`` the observed order
      bounded to ``[0.5, p_formal]``;
    * monotone on the three finest, but the least-squares order of the finest four on its
      search bound (no power law): as non-monotone, below;
    * otherwise (oscillatory, divergent, unchanged): no extrapolation, ``value = phi1`` and
      ``band = max(GCI21 |phi1|, 1.25 (max - min) of the three finest values)`` -- the
      power law behind the GCI does not hold there, the data range does.
    """
    h = np.asarray(h, float)
    phi = np.asarray(phi, float)
    order = np.argsort(h)
    h, phi = h[order], phi[order]
    row: dict[str, Any] = {
        "levels": int(h.size),
        "h_fine": float(h[0]),
        "phi_fine": float(phi[0]),
        "h": h.tolist(),
        "phi": phi.tolist(),
        "note": "",
    }
    n_fit = min(h.size, 4) if n_fit is None else n_fit
    try:
        ls = least_squares_order(h, phi, n=n_fit, p_bounds=P_BOUNDS)
        row.update(p_ls=ls.p, phi_ext_ls=ls.phi_ext, C_ls=ls.C, rms_ls=ls.rms, n_fit=ls.n)
        if math.isfinite(ls.p) and (ls.p <= P_BOUNDS[0] * 1.001 or ls.p >= P_BOUNDS[1] * 0.999):
            row["note"] = f"p_ls on its search bound {P_BOUNDS}: no power law"
    except GCIError as exc:
        row.update(
            p_ls=math.nan,
            phi_ext_ls=math.nan,
            C_ls=math.nan,
            rms_ls=math.nan,
            n_fit=0,
            note=str(exc),
        )
    try:
        g = celik_gci(h[:3], phi[:3])
        band_celik = g.band if math.isfinite(g.gci_fine21) else math.nan
        row.update(
            p_celik=g.p,
            behaviour=g.behaviour,
            phi_ext21=g.phi_ext21,
            e_a21=g.e_a21,
            e_ext21=g.e_ext21,
            gci21=g.gci_fine21,
            asymptotic=g.asymptotic_ratio,
            band_celik=band_celik,
        )
    except GCIError as exc:
        row.update(
            p_celik=math.nan,
            behaviour="error",
            phi_ext21=math.nan,
            e_a21=math.nan,
            e_ext21=math.nan,
            gci21=math.nan,
            asymptotic=math.nan,
            band_celik=math.nan,
            note=str(exc),
        )
    # a least-squares order on its search bound over the finest four levels: the ladder is
    # no power law even where its three finest values look monotone (an FE radius a(t = X)
    # read off a nodal active set: 10.2 from three levels, 12 from four), so the GCI's
    # premise fails and the data range is the band, as for a non-monotone ladder
    power_law = not row["note"].startswith("p_ls on its search bound")
    if row["behaviour"] == "monotone" and power_law:
        row.update(value=row["phi_ext21"], band=row["band_celik"], band_rule="GCI")
        if p_formal is not None:
            gci, fs, q = roy_gci(g, p_formal)
            if fs == ROY_SAFETY:
                row.update(value=float(phi[0]), band=gci * abs(phi[0]), band_rule="GCI-Roy")
            row.update(p_formal=p_formal, p_gci=q)
    elif row["behaviour"] == "error":
        row.update(value=math.nan, band=math.nan, band_rule="-")
    else:
        spread = RANGE_SAFETY * float(np.ptp(phi[:3]))
        bc = row["band_celik"]
        row.update(
            value=float(phi[0]),
            band=max(spread, bc) if math.isfinite(bc) else spread,
            band_rule="range",
        )
    return row


_TOGETHER = ("dt+rings", "dt+level")


def agreement(rows: list[dict]) -> list[dict]:
    """BIE vs FE: do their values agree within the sum of their bands?

    Uses, per solver family, the ladder refining everything together (it carries every
    error source). Without one, the error sources of the single-parameter ladders add:
    band = the sum of their bands, value = that of the ladder with the widest band.
    Value and band per :func:`analyse` (Richardson value and Celik GCI band on a monotone
    ladder, finest value and data-range band otherwise).
    """
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        if not math.isfinite(r.get("band", math.nan)):
            continue
        fam = (
            "fem"
            if r["solver"] == "fem"
            else ("bie" if r["solver"].startswith("bie") else r["solver"])
        )
        groups.setdefault((fam, r["quantity"]), []).append(r)
    by: dict[tuple, dict] = {}
    for key, rs in groups.items():
        together = [r for r in rs if r["vary"] in _TOGETHER]
        if together:
            r = max(together, key=lambda x: x["band"])
            by[key] = {
                "value": r["value"],
                "band": r["band"],
                "rule": r["band_rule"],
                "ladder": f"{r['solver']}:{r['vary']}",
            }
        else:
            r = max(rs, key=lambda x: x["band"])
            by[key] = {
                "value": r["value"],
                "band": float(sum(x["band"] for x in rs)),
                "rule": "sum of " + "+".join(x["band_rule"] for x in rs),
                "ladder": "+".join(f"{x['solver']}:{x['vary']}" for x in rs),
            }
    out = []
    for (fam, q), rb in sorted(by.items()):
        if fam != "bie" or ("fem", q) not in by:
            continue
        rf = by[("fem", q)]
        diff = abs(rb["value"] - rf["value"])
        allowed = rb["band"] + rf["band"]
        out.append(
            {
                "quantity": q,
                "bie": rb["value"],
                "bie_band": rb["band"],
                "bie_rule": rb["rule"],
                "bie_ladder": rb["ladder"],
                "fem": rf["value"],
                "fem_band": rf["band"],
                "fem_rule": rf["rule"],
                "fem_ladder": rf["ladder"],
                "difference": diff,
                "allowed": allowed,
                "agree": bool(diff <= allowed),
            }
        )
    return out
