"""The paper's claims beside our numbers, each marked "agrees" or "differs, see note".

A claim is not a check: a number that differs from the paper's is a finding (the paper's
time unit, a finite a0, a run that ends before the radius settles), which the row's note
explains. So the mark is neutral text, never a pass/fail colour.

Rule: a claim agrees when the measured number lies within :data:`CLAIM_REL` (relative) of
the paper's; for the iteration counts, whose claim is "five suffice", when the measured
number is at most the paper's.
"""

from __future__ import annotations

from typing import Any

from comparison.report.numbers import fmt

#: relative band within which a measured number agrees with the paper's quoted one
CLAIM_REL = 0.05

#: claims whose paper number is an upper bound ("five iterations suffice")
AT_MOST = ("active-set iterations",)

AGREES, DIFFERS, NOT_MEASURED = "agrees", "differs, see note", "not measured"

#: the rule in words, printed under the table
CLAIM_RULE = (
    f"A claim agrees when the measured number is within {fmt(100 * CLAIM_REL, 'given')}% "
    "of the paper's (the iteration counts: at most the paper's five). 'differs' is a "
    "finding, not a failed check: the note says why (a finite a0, the run's t_end, the "
    "paper's time unit)."
)


def claim_mark(c: dict[str, Any]) -> str:
    """ "agrees", "differs, see note" or "not measured" for one claim row of the results.

    Parameters
    ----------
    c : dict
        A row of ``results["claims"]``: ``claim``, ``paper``, ``measured`` (numbers in the
        claim's unit, time k t/a_cr^2), ``source``, ``note``.
    """
    paper, measured = c.get("paper"), c.get("measured")
    if measured is None or paper is None:
        return NOT_MEASURED
    if c["claim"].startswith(AT_MOST):
        return AGREES if measured <= paper else DIFFERS
    if paper == 0:
        return AGREES if measured == 0 else DIFFERS
    return AGREES if abs(measured / paper - 1.0) <= CLAIM_REL else DIFFERS


def claims_table(res: dict[str, Any]) -> tuple[str, list[str], list[list[str]]]:
    """``(title, headers, rows)`` of the claims, the mark beside the two numbers."""
    rows = [
        [
            c["claim"],
            fmt(c["paper"], "given"),
            fmt(c["measured"], "value"),
            claim_mark(c),
            c["source"],
            c["note"],
        ]
        for c in res.get("claims", [])
    ]
    return (
        "The paper's claims beside our numbers (time unit k t/a_cr^2)",
        ["claim", "paper", "measured", "paper vs measured", "source", "note"],
        rows,
    )
