"""The look shared by every report figure: solver styles, units, legends outside the data.

Each solver has a colour, a dash pattern, a width and a drawing order chosen so that two
curves that coincide both stay visible: the BIE is the wide solid line underneath, the FE
a narrower dashed line on top of it (the BIE shows between the dashes), the Hertz-shape
model dash-dotted. Lines that are not a solver's (the paper's law, Hertz references) are
grey or black and carry markers where they may run on top of a solver's curve.
"""

from __future__ import annotations

from pathlib import Path

#: the paper's linear law converted to k t / a_cr^2 (0.425 per 4 k t / a_cr^2, erratum 5)
PAPER_SLOPE = -0.425 * 4.0

#: solver label -> line keywords and display name
STYLE = {
    "bie": ({"color": "C0", "ls": "-", "lw": 2.6, "zorder": 2}, "BIE"),
    "fem": ({"color": "C3", "ls": (0, (5, 3)), "lw": 1.5, "zorder": 3}, "FE"),
    "hertz_shape": ({"color": "C2", "ls": "-.", "lw": 1.6, "zorder": 2}, "Hertz-shape model"),
}

#: colours of the requested radii (temperature) and times (pressure shapes), in order;
#: none of them is a solver's colour, so "colour = radius, dash = solver" reads at once
SERIES_COLOURS = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#a6761d")

T_LABEL = r"time  $k\,t/a_{cr}^2$"

#: keyword arguments of a legend placed to the right of its axes, off the data
LEGEND_RIGHT = {"loc": "upper left", "bbox_to_anchor": (1.02, 1.0), "borderaxespad": 0.0}


def style(label: str, colour: str | None = None, layer: int = 0) -> tuple[dict, str]:
    """``(line keywords, display name)`` of a solver label (unknown labels: black dotted).

    With ``colour`` (a radius's or a time's), the line takes that colour and the FE a
    darker shade of it, so that its dashes stay visible on top of the BIE's line.
    ``layer`` (the radius's or time's index) narrows each later solid line and shifts each
    later dash pattern, so that series that coincide (T at r = 0 and r = 0.5 under a
    wide contact) all stay visible: every line shows beside or between the next.
    """
    kw, name = STYLE.get(label, ({"color": "k", "ls": ":", "lw": 1.2, "zorder": 2}, label))
    kw = dict(kw)
    if colour is not None:
        kw["color"] = darker(colour) if label == "fem" else colour
    if layer:
        kw["zorder"] = kw["zorder"] + 0.1 * layer
        if isinstance(kw["ls"], tuple):  # (offset, (on, off)): shift by half a period
            on_off = kw["ls"][1]
            kw["ls"] = (0.5 * layer * sum(on_off), on_off)
        elif kw["ls"] == "-":
            kw["lw"] = layered_width(kw["lw"], layer)
    return kw, name


def layered_width(base: float, layer: int) -> float:
    """Line width of the ``layer``-th of several solid lines drawn on top of each other."""
    return max(base - 0.8 * layer, 1.0)


def darker(colour: str, keep: float = 0.5) -> tuple[float, float, float]:
    """``colour`` mixed with black (``keep`` of its brightness kept)."""
    from matplotlib.colors import to_rgb

    return tuple(keep * c for c in to_rgb(colour))


def series_colour(i: int) -> str:
    """The colour of the i-th requested radius or time."""
    return SERIES_COLOURS[i % len(SERIES_COLOURS)]


def plt():
    """matplotlib.pyplot on the Agg backend (reports are written without a display)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as pyplot

    return pyplot


def save(fig, path: Path) -> Path:
    """Write ``fig`` to ``path`` (PNG, 110 dpi, legends outside included) and close it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt().close(fig)
    return path
