"""The BIE and FE VTK series of one case in one pyvista scene, rendered to a PNG.

    python benchmarks/render_fields.py [--a0 5] [--t 1] [--level 1] [--segments 48]
                                       [--vtk DIR] [--out FILE.png]

Writes (unless ``DIR`` already holds them) both solvers' series with the commands a user
runs, ``crosscheck bie --vtk DIR --revolve N`` and ``crosscheck fem --vtk DIR --revolve N``
(t_end = ``--t``, so the last snapshot is at ``--t``), then opens the four ``.pvd`` files
with pyvista's reader at the time ``--t`` (in s, the files' unit) and draws:

* left, the (r, z) section: the FE temperature field and, on the surface, the BIE
  pressure as a profile standing on its line (height proportional to p);
* right, the 3-D view: the FE solid revolved and cut open (temperature), with the BIE
  pressure on its revolved disk lifted above the surface (height proportional to p).

Both are cropped to three contact radii around the axis; colours are in the reports'
units (T / T0 from the FE's K with the T0 the BIE files carry; p a_cr^2 / P), and a bar
of one a_cr (with its length in mm) gives the scale. pyvista is optional for the package;
this script needs it. Prints the file names and what it drew; asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from comparison.cli import main as crosscheck  # noqa: E402

#: crop: this many contact radii around the axis, and this many deep
WINDOW, DEPTH = 2.0, 1.0
#: colour maps: light background for low values, so the cropped field reads on white
T_MAP, P_MAP = "YlOrRd", "viridis"
#: shading of the 3-D view: mostly ambient, so the colours keep their values on every face
LIGHT = dict(ambient=0.55, diffuse=0.5, specular=0.0)


def _series(folder: Path, a0: float, t: float, level: int, segments: int) -> None:
    """Write both solvers' series into ``folder`` with the two commands (skipped when there)."""
    common = ["--a0", f"{a0:g}", "--t-end", f"{t:g}", "--vtk", str(folder)]
    common += ["--revolve", str(segments)]
    if not (folder / "surface_revolved.pvd").is_file():
        assert crosscheck(["bie", *common]) == 0
    if not (folder / "fields_revolved.pvd").is_file():
        assert crosscheck(["fem", *common, "--level", str(level)]) == 0


def _read(pv, pvd: Path, t_s: float):
    """The dataset of a ``.pvd`` at the time nearest ``t_s`` [s]."""
    reader = pv.get_reader(str(pvd))
    times = np.asarray(reader.time_values)
    reader.set_active_time_value(float(times[np.argmin(np.abs(times - t_s))]))
    return reader.read()[0]


def _scale_bar(pl, pv, acr: float, at: tuple, font: int) -> None:
    """A bar one a_cr long along x, starting at ``at``, labelled in a_cr and mm."""
    x0, y0, z0 = at
    bar = pv.Line((x0, y0, z0), (x0 + acr, y0, z0))
    pl.add_mesh(bar, color="black", line_width=6, lighting=False)
    pl.add_point_labels(
        np.array([[x0 + 0.5 * acr, y0 + 0.25 * acr, z0]]),
        [f"1 a_cr = {acr * 1e3:.3g} mm"],
        font_size=font,
        shape=None,
        show_points=False,
        always_visible=True,
    )


def _bar(title: str) -> dict:
    """A vertical colour bar at the right edge of its view, its title above the bar."""
    return dict(
        title=title + "\n",  # a blank line between the title and the top label
        vertical=True,
        position_x=0.86,
        position_y=0.18,
        width=0.07,
        height=0.62,
        title_font_size=16,
        label_font_size=14,
        n_labels=5,
        fmt="%.3g",
        color="black",
    )


def _scene(pv, folder: Path, t: float) -> dict:
    """The four datasets at ``t`` [k t / a_cr^2], with the fields in the reports' units."""
    fd = pv.read(folder / "surface_0000.vtu").field_data
    ts, acr, T0 = (float(fd[k][0]) for k in ("time_scale_s", "a_cr_m", "T0_K"))
    d = {
        name: _read(pv, folder / f"{name}.pvd", t * ts)
        for name in ("surface", "surface_revolved", "fields", "fields_revolved")
    }
    for name in ("fields", "fields_revolved"):
        d[name].point_data["T / T0"] = d[name].point_data["T"] / T0
    for name in ("surface", "surface_revolved"):
        d[name].point_data["p a_cr^2 / P"] = d[name].point_data["p_star"]
    line = d["surface"]
    d["a"] = float(line.points[line.point_data["in_contact"] > 0, 0].max())
    d.update(t_s=t * ts, acr=acr, t=float(line.field_data["time_k_t_per_a_cr2"][0]))
    d["a0"] = float(line.field_data["a0"][0])
    d["segments"] = (d["surface_revolved"].n_points - 1) // (line.n_points - 1)
    return d


def render(folder: Path, t: float, out: Path) -> Path:
    """Draw the two views of the case in ``folder`` at time ``t`` [k t / a_cr^2]."""
    try:
        import pyvista as pv
    except ImportError:
        sys.exit("render_fields: needs pyvista (pip install 'crosscheck[viz]')")
    pv.OFF_SCREEN = True
    d = _scene(pv, folder, t)
    a, acr = d["a"], d["acr"]
    R, D = WINDOW * a, DEPTH * a  # crop: radius and depth [m]
    line, sec = d["surface"], d["fields"]
    lift = 0.35 * D / max(float(np.max(line.point_data["p_star"])), 1e-300)
    t_range = (0.0, float(np.max(sec.clip_box((0, R, -D, 0, -1, 1), invert=False)["T / T0"])))
    p_range = (0.0, float(np.max(line.point_data["p_star"])))
    pl = pv.Plotter(shape=(1, 2), window_size=(1800, 800), off_screen=True, border=False)
    pl.set_background("white")
    head = (
        f"a0 = {d['a0']:g}   k t / a_cr^2 = {d['t']:.3g}  (t = {d['t_s']:.4g} s)   "
        f"contact radius a = {a / acr:.3g} a_cr\n"
        "FE temperature T / T0 (colour), BIE pressure p a_cr^2 / P (colour and height)"
    )
    # ---- left: the (r, z) section, x = r, y = -z
    pl.subplot(0, 0)
    crop = sec.clip_box((0.0, R, -D, 0.0, -1.0, 1.0), invert=False)
    pl.add_mesh(
        crop,
        scalars="T / T0",
        cmap=T_MAP,
        clim=t_range,
        lighting=False,
        scalar_bar_args=_bar("T / T0 (FE)"),
    )
    prof = line.clip_box((0.0, R, -1.0, 1.0, -1.0, 1.0), invert=False)
    prof.points[:, 1] += lift * prof.point_data["p_star"]
    pl.add_mesh(
        prof, scalars="p a_cr^2 / P", cmap=P_MAP, clim=p_range, line_width=7, show_scalar_bar=False
    )
    _scale_bar(pl, pv, acr, (0.55 * R, -0.85 * D, 0.0), 15)
    pl.add_text(
        head + "\n\nsection r-z (depth down), BIE profile on the surface",
        position="upper_left",
        font_size=11,
        color="black",
    )
    pl.view_xy()
    pl.reset_camera()
    pl.camera.zoom(0.9)
    # ---- right: the revolved solid with a quarter cut away, the BIE pressure dome on top
    pl.subplot(0, 1)
    body = d["fields_revolved"].clip_box((-R, R, -D, 0.0, -R, R), invert=False)
    body = body.clip_box((0.0, R, -D, 0.0, 0.0, R), invert=True)
    pl.add_mesh(body, scalars="T / T0", cmap=T_MAP, clim=t_range, show_scalar_bar=False, **LIGHT)
    dome = d["surface_revolved"].threshold(0.5, scalars="in_contact")
    dome = dome.warp_by_scalar("p_star", normal=(0, 1, 0), factor=lift)
    # the same quarter cut away: the section faces under the contact stay in view, and the
    # dome's own cut shows the profile of the left panel
    dome = dome.clip_box((0.0, R, -1.0, 1.0, 0.0, R), invert=True)
    pl.add_mesh(
        dome,
        scalars="p a_cr^2 / P",
        cmap=P_MAP,
        clim=p_range,
        scalar_bar_args=_bar("p a_cr^2 / P (BIE)"),
        **LIGHT,
    )
    _scale_bar(pl, pv, acr, (-0.95 * R, 0.0, R), 15)
    pl.add_text(
        f"revolved ({d['segments']} segments): FE solid, a quarter cut away; BIE disk",
        position="upper_left",
        font_size=11,
        color="black",
    )
    pl.camera_position = [(2.2 * R, 1.5 * R, 2.6 * R), (0.0, -0.3 * D, 0.0), (0, 1, 0)]
    pl.reset_camera()
    pl.camera.zoom(1.05)
    out.parent.mkdir(parents=True, exist_ok=True)
    pl.screenshot(str(out))
    pl.close()
    print(
        f"wrote {out}: t = {d['t_s']:.4g} s (k t/a_cr^2 = {d['t']:.3g}), a = {a / acr:.4g} "
        f"a_cr, crop r <= {R / acr:.3g} a_cr, depth {D / acr:.3g} a_cr, "
        f"max T/T0 = {t_range[1]:.4g}, max p a_cr^2/P = {p_range[1]:.4g}"
    )
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--a0", type=float, default=5.0)
    ap.add_argument("--t", type=float, default=1.0, help="time, k t / a_cr^2 (default 1)")
    ap.add_argument("--level", type=int, default=1, help="FE mesh level (default 1)")
    ap.add_argument("--segments", type=int, default=48, help="angular segments (default 48)")
    ap.add_argument("--vtk", type=Path, default=Path("/tmp/render_fields/vtk"))
    ap.add_argument("--out", type=Path, default=Path("/tmp/render_fields/fields.png"))
    args = ap.parse_args(argv)
    _series(args.vtk, args.a0, args.t, args.level, args.segments)
    render(args.vtk, args.t, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
