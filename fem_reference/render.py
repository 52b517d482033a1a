"""Off-screen renderings of the FE fields near the contact, for reports.

pyvista draws the mirrored r-z section (flat colours, parallel projection, the camera
fitted to the drawn window exactly); matplotlib then frames that picture with length
axes in ``a_cr`` and in metres (mm or um as they read best), a colour bar whose title
sits clear of its ticks, and the contact region marked above the surface. The framing
is matplotlib's so that its text never overlaps: VTK's scalar-bar title collides with
its labels at report sizes.

The title gives the time in seconds (this package's unit) and, when the result knows its
parameters, in ``k t / a_cr^2`` too (the unit of the harness's reports). Numbers follow
the reports' rounding rule: computed values with 4 significant digits.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

#: field name -> (title, unit scale, unit label, colour map, colour of the contact bar)
VIEWS = {
    "T": ("Temperature", 1.0, "K", "inferno", "deepskyblue"),
    "von_mises": ("von Mises stress", 1e-6, "MPa", "viridis", "red"),
}
#: the bar colours as the caption names them
BAR_NAMES = {"deepskyblue": "blue", "red": "red"}

#: the default drawn half-width, in contact radii at the drawn time
CONTACT_RADII = 3.0

#: pixels of the pyvista picture (width = 2 x height: the section is 2 w wide, w deep)
RASTER_HEIGHT = 520


def _nearest_time(fields: dict, t: float) -> float:
    times = np.array(sorted(fields))
    return float(times[np.argmin(np.abs(times - t))])


def time_label(t: float, time_scale: float | None) -> str:
    """``"t = 0.7394 s (k t/a_cr^2 = 3)"``; seconds only without a finite time scale [s]."""
    text = f"t = {t:.4g} s"
    if time_scale is not None and np.isfinite(time_scale) and time_scale > 0:
        text += f" (k t/a_cr^2 = {t / time_scale:.4g})"
    return text


def _a_cr(res) -> float | None:
    """The critical radius [m] of the result's parameters; None without heating."""
    a = getattr(getattr(res, "params", None), "a_cr", None)
    return float(a) if a is not None and np.isfinite(a) and a > 0 else None


def _contact_at(res, tk: float) -> list[tuple[float, float]]:
    """Contact intervals ``[(r_in, r_out)]`` [m] at the stored level nearest to ``tk``."""
    t, regions = getattr(res, "t", None), getattr(res, "regions", None)
    if t is None or not regions:
        a = getattr(res, "a", None)
        if t is None or a is None or not len(a):
            return []
        return [(0.0, float(np.interp(tk, t, a)))]
    k = int(np.argmin(np.abs(np.asarray(t, float) - tk)))
    return [(float(lo), float(hi)) for lo, hi in regions[k]]


def metric_unit(length: float) -> tuple[float, str]:
    """``(factor, name)`` of the metric unit in which ``length`` [m] reads best."""
    for factor, name in ((1.0, "m"), (1e3, "mm"), (1e6, "µm")):
        if length * factor >= 0.5:
            return factor, name
    return 1e9, "nm"


def _section(res, snap: dict, name: str, scale: float, window: float):
    """The mirrored r-z section clipped to ``[-window, window] x [-window, 0]`` [m]."""
    import pyvista as pv

    pts = np.zeros((len(res.mesh_points), 3))
    pts[:, 0] = res.mesh_points[:, 0]
    pts[:, 1] = -res.mesh_points[:, 1]  # depth down
    cells = np.asarray(res.mesh_cells, dtype=np.int64)
    grid = pv.PolyData(pts, np.hstack([np.full((len(cells), 1), 4), cells]).ravel())
    grid.point_data[name] = np.asarray(snap[name], dtype=float) * scale
    mirrored = grid.copy()
    mirrored.points[:, 0] *= -1  # the section read as a cut through the whole body
    both = grid.merge(mirrored)
    return both.clip_box([-window, window, -window, 0.0, -1.0, 1.0], invert=False)


def _raster(section, name: str, cmap: str, clim: tuple[float, float], window: float):
    """RGB picture of the section whose pixels span exactly 2 window x window [m]."""
    import pyvista as pv

    h = RASTER_HEIGHT
    p = pv.Plotter(off_screen=True, window_size=(2 * h, h))
    p.set_background("white")
    p.add_mesh(section, scalars=name, cmap=cmap, clim=clim, show_scalar_bar=False, lighting=False)
    p.enable_parallel_projection()
    # the view height is 2 parallel_scale: w deep, so the width 2 w fills the 2:1 window
    p.camera.focal_point = (0.0, -0.5 * window, 0.0)
    p.camera.position = (0.0, -0.5 * window, 10.0 * window)
    p.camera.up = (0.0, 1.0, 0.0)
    p.camera.parallel_scale = 0.5 * window
    p.reset_camera_clipping_range()
    img = p.screenshot(return_img=True)
    p.close()
    return img


def _frame(img, field: str, clim, contact, window: float, a_cr, title: str, path: Path):
    """Axes in a_cr (or metres) and metres, colour bar, the contact marked; saved."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.transforms import offset_copy

    label, _, unit, cmap, bar = VIEWS[field]
    factor, mname = metric_unit(window)
    # primary axes in a_cr when known, else in the metric unit; the other scale beside it
    ref, rname = (a_cr, "a_cr") if a_cr else (1.0 / factor, mname)
    w = window / ref
    fig, ax = plt.subplots(figsize=(9.0, 6.0))
    ax.imshow(img, extent=(-w, w, w, 0.0), aspect="equal", interpolation="bilinear")
    ax.set_xlim(-w, w)
    ax.set_ylim(w, 0.0)
    ax.set_xlabel(f"radius  r / {rname}" if a_cr else f"radius  r [{mname}]")
    ax.set_ylabel(f"depth  z / {rname}" if a_cr else f"depth  z [{mname}]")
    if a_cr:
        k = a_cr * factor  # a_cr -> metric unit

        def fwd(x):
            return x * k

        def inv(x):
            return x / k

        ax.secondary_xaxis("top", functions=(fwd, inv)).set_xlabel(f"r [{mname}]")
        ax.secondary_yaxis("right", functions=(fwd, inv)).set_ylabel(f"z [{mname}]")
    for lo, hi in contact:  # the contact marked just above the surface line (top spine)
        for sgn in (1, -1):
            ax.plot(
                [sgn * lo / ref, sgn * hi / ref],
                [0.0, 0.0],
                color=bar,
                lw=4,
                # 3 points above the surface line: the bar covers no pixel of the field
                transform=offset_copy(ax.transData, fig=fig, y=3, units="points"),
                solid_capstyle="butt",
                clip_on=False,
            )
    sm = ScalarMappable(norm=Normalize(*clim), cmap=cmap)
    cb = fig.colorbar(sm, ax=ax, orientation="horizontal", fraction=0.05, pad=0.14, aspect=45)
    cb.set_label(f"{label} [{unit}]")
    ax.set_title(title, fontsize=10, pad=34 if a_cr else 14)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def _contact_text(contact, a_cr, field: str) -> str:
    if not contact:
        return ""
    a = max(hi for _, hi in contact)
    factor, mname = metric_unit(a)
    rel = f"{a / a_cr:.4g} a_cr = " if a_cr else ""
    n = len(contact)
    return (
        f"contact ({BAR_NAMES[VIEWS[field][4]]} bar above the surface): "
        f"a = {rel}{a * factor:.4g} {mname}" + ("" if n == 1 else f", {n} intervals")
    )


def render_views(
    res,
    t: float,
    folder: str | os.PathLike,
    window: float | None = None,
    names=("T", "von_mises"),
    size=None,
) -> list[Path]:
    """Render PNG views of ``T`` and von Mises stress near the contact.

    Parameters
    ----------
    res : fem_reference Result
        With ``mesh_points``, ``mesh_cells`` and ``fields`` (solve with ``fields_at``);
        ``params``, ``t``, ``a`` and ``regions`` give the length scale and the contact.
    t : float
        Time [s]; the stored snapshot nearest to it is drawn.
    folder : path
        Where the PNGs go (created).
    window : float or None
        Half-width of the drawn region [m] (depth = the same); default
        :data:`CONTACT_RADII` contact radii at the drawn time (3 Hertz radii, or a
        twentieth of the mesh, when the result has no contact radius).
    names : sequence of str
        Fields to draw (keys of :data:`VIEWS`).
    size : None
        Ignored (kept for callers of the former signature; the picture's size is fixed).

    Returns
    -------
    list of Path
        One PNG per field, ``<field>_t<time [s], 4 significant digits>.png``.
    """
    fields = getattr(res, "fields", None) or {}
    if not fields:
        raise ValueError("no fields stored: solve with fields_at=[...] to render views")
    tk = _nearest_time(fields, t)
    params = getattr(res, "params", None)
    time_scale = getattr(params, "time_scale", None)
    a_cr = _a_cr(res)
    contact = _contact_at(res, tk)
    if window is None:
        a_now = max((hi for _, hi in contact), default=0.0)
        a_h = getattr(params, "hertz_radius", None)
        window = CONTACT_RADII * (
            a_now or a_h or float(np.max(res.mesh_points[:, 0])) / (3 * CONTACT_RADII)
        )
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for name in names:
        label, scale, _, cmap, _ = VIEWS[name]
        section = _section(res, fields[tk], name, scale, window)
        vals = np.asarray(section.point_data[name])
        clim = (float(vals.min()), float(vals.max()))
        if clim[1] <= clim[0]:  # a uniform field still needs a colour range
            clim = (clim[0] - 0.5, clim[0] + 0.5)
        img = _raster(section, name, cmap, clim, window)
        title = f"{label}, {time_label(tk, time_scale)}; section r-z, depth down"
        text = _contact_text(contact, a_cr, name)
        path = folder / f"{name}_t{tk:.4g}.png"
        out.append(
            _frame(
                img, name, clim, contact, window, a_cr, title + ("\n" + text if text else ""), path
            )
        )
    return out
