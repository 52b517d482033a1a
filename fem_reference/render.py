"""Off-screen pyvista renderings of the FE fields near the contact, for reports.

The title gives the time in seconds (this package's unit) and, when the result knows its
parameters, in ``k t / a_cr^2`` too (the unit of the harness's reports): a reader of a
report sees the picture's time in the report's unit.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

#: field name -> (title, unit scale, unit label)
VIEWS = {"T": ("Temperature", 1.0, "K"), "von_mises": ("von Mises stress", 1e-6, "MPa")}


def _nearest_time(fields: dict, t: float) -> float:
    times = np.array(sorted(fields))
    return float(times[np.argmin(np.abs(times - t))])


def time_label(t: float, time_scale: float | None) -> str:
    """``"t = 0.7394 s (k t/a_cr^2 = 3)"``; seconds only without a finite time scale [s]."""
    text = f"t = {t:.4g} s"
    if time_scale is not None and np.isfinite(time_scale) and time_scale > 0:
        text += f" (k t/a_cr^2 = {t / time_scale:.4g})"
    return text


def render_views(
    res,
    t: float,
    folder: str | os.PathLike,
    window: float | None = None,
    names=("T", "von_mises"),
    size=(900, 560),
) -> list[Path]:
    """Render PNG views of ``T`` and von Mises stress near the contact.

    Parameters
    ----------
    res : fem_reference Result
        With ``mesh_points``, ``mesh_cells`` and ``fields`` (solve with ``fields_at``).
    t : float
        Time [s]; the stored snapshot nearest to it is drawn.
    folder : path
        Where the PNGs go (created).
    window : float or None
        Half-width of the drawn region [m] (depth = the same); default 3 Hertz radii.
    names : sequence of str
        Fields to draw (keys of :data:`VIEWS`).

    Returns
    -------
    list of Path
        One PNG per field.
    """
    import pyvista as pv

    fields = getattr(res, "fields", None) or {}
    if not fields:
        raise ValueError("no fields stored: solve with fields_at=[...] to render views")
    tk = _nearest_time(fields, t)
    snap = fields[tk]
    time_scale = getattr(getattr(res, "params", None), "time_scale", None)
    pts = np.zeros((len(res.mesh_points), 3))
    pts[:, 0] = res.mesh_points[:, 0]
    pts[:, 1] = -res.mesh_points[:, 1]
    cells = np.asarray(res.mesh_cells, dtype=np.int64)
    faces = np.hstack([np.full((len(cells), 1), 4), cells]).ravel()
    grid = pv.PolyData(pts, faces)
    if window is None:
        a_h = getattr(getattr(res, "params", None), "hertz_radius", None)
        window = 3.0 * (a_h if a_h else float(np.max(res.mesh_points[:, 0])) / 20)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for name in names:
        title, scale, unit = VIEWS[name]
        grid.point_data[name] = np.asarray(snap[name], dtype=float) * scale
        # Mirror the section about the axis so the view reads as a cut through the body.
        mirrored = grid.copy()
        mirrored.points[:, 0] *= -1
        both = grid.merge(mirrored)
        clip = both.clip_box([-window, window, -window, 0.0, -1.0, 1.0], invert=False)
        p = pv.Plotter(off_screen=True, window_size=size)
        p.set_background("white")
        p.add_mesh(
            clip,
            scalars=name,
            cmap="inferno" if name == "T" else "viridis",
            scalar_bar_args={
                "title": f"{title} [{unit}]",
                "vertical": False,
                "color": "black",
                "fmt": "%.3g",
                "position_x": 0.2,
                "position_y": 0.03,
                "width": 0.6,
            },
        )
        p.view_xy()
        p.camera.tight(padding=0.08)
        # Lift the section above the colour bar so the labels sit on white.
        shift = 0.07 * 2 * window
        fx, fy, fz = p.camera.focal_point
        px, py, pz = p.camera.position
        p.camera.focal_point = (fx, fy - shift, fz)
        p.camera.position = (px, py - shift, pz)
        p.camera.zoom(0.72)
        p.add_text(
            f"{title}, {time_label(tk, time_scale)} (section r-z, depth down)",
            font_size=10,
            color="black",
        )
        path = folder / f"{name}_t{tk:.4g}.png"
        p.screenshot(str(path))
        p.close()
        out.append(path)
    return out
