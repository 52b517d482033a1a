"""Text of values and errors in the tables and pages."""

from __future__ import annotations

import math
import re


def _f(v, fmt: str = ".4g") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return format(v, fmt) if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)


def _short(error: str) -> str:
    """The error without its lists of tried regions, ``(kind: pressure ...; ...)`` (the full
    text is in 'Failed runs'); a parenthesis without a colon, ``(gap -7e-05)``, stays."""

    head = re.sub(r" \([^()]*:[^()]*\)", "", error)
    return head if len(head) <= 160 else head[:157] + "..."
