"""VTK time-series output of the FE fields (meshio ``.vtu`` files plus a ``.pvd`` index).

The axisymmetric (r, z) section is written as a planar mesh with ``x = r`` and
``y = -z`` (depth drawn downwards, so the contact surface is the top edge), in metres.
ParaView and pyvista open the ``.pvd`` as a time series; each ``.vtu`` holds the nodal
point data ``T`` [K], ``u`` (vector, [m], components (u_r, -u_z, 0) in the drawing frame),
``u_r``, ``u_z`` [m], ``sigma_rr``, ``sigma_zz``, ``sigma_theta``, ``sigma_rz``,
``von_mises`` [Pa].

Time is in seconds (SI), as everywhere in this package, while the harness's reports use
``k t / a_cr^2``; so the files state both: the ``.pvd`` timesteps are seconds and its
header comment gives the time scale ``a_cr^2 / k`` [s]; each ``.vtu`` carries field data
``TimeValue`` and ``time_s`` [s] (ParaView reads ``TimeValue``), and, when the result
knows its parameters, ``time_k_t_per_a_cr2`` and ``time_scale_s``.
"""

from __future__ import annotations

import os
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

FIELD_NAMES = ("T", "u_r", "u_z", "sigma_rr", "sigma_zz", "sigma_theta", "sigma_rz", "von_mises")


def _points3(points_rz: np.ndarray) -> np.ndarray:
    pts = np.zeros((len(points_rz), 3))
    pts[:, 0] = points_rz[:, 0]
    pts[:, 1] = -points_rz[:, 1]
    return pts


def write_series(res, folder: str | os.PathLike, stem: str = "fields") -> Path:
    """Write ``res.fields`` as ``<stem>_NNNN.vtu`` files and a ``<stem>.pvd`` index.

    Parameters
    ----------
    res : fem_reference Result
        Needs ``mesh_points`` (N x 2, (r, z) [m]), ``mesh_cells`` (M x 4 quad vertex
        indices) and ``fields`` ({t [s]: {name: nodal array}}).
    folder : path
        Output folder (created).

    Returns
    -------
    Path
        The ``.pvd`` file.
    """
    import meshio

    fields = getattr(res, "fields", None) or {}
    if not fields:
        raise ValueError("no fields stored: solve with fields_at=[...] to request VTK output")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    pts = _points3(np.asarray(res.mesh_points, dtype=float))
    cells = [("quad", np.asarray(res.mesh_cells, dtype=np.int64))]
    time_scale = _time_scale(res)
    entries = []
    for i, (t, snap) in enumerate(sorted(fields.items())):
        data = {}
        for name in FIELD_NAMES:
            if name in snap:
                arr = np.asarray(snap[name], dtype=float)
                if arr.shape != (len(pts),):
                    raise ValueError(
                        f"field {name!r} at t={t} has shape {arr.shape}, "
                        f"expected ({len(pts)},) nodal values"
                    )
                data[name] = arr
        if "u_r" in data and "u_z" in data:
            data["u"] = np.column_stack([data["u_r"], -data["u_z"], np.zeros(len(pts))])
        fname = f"{stem}_{i:04d}.vtu"
        tmp = folder / (fname + ".tmp.vtu")
        meshio.write(tmp, meshio.Mesh(pts, cells, point_data=data), file_format="vtu")
        _add_time_fields(tmp, float(t), time_scale)
        os.replace(tmp, folder / fname)
        entries.append((float(t), fname))
    pvd = folder / f"{stem}.pvd"
    lines = [
        '<?xml version="1.0"?>',
        f"<!-- {_time_note(time_scale)} -->",
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
        "  <Collection>",
    ]
    lines += [
        f'    <DataSet timestep="{t!r}" group="" part="0" file={quoteattr(f)}/>' for t, f in entries
    ]
    lines += ["  </Collection>", "</VTKFile>", ""]
    tmp = folder / (pvd.name + ".tmp")
    tmp.write_text("\n".join(lines))
    os.replace(tmp, pvd)
    return pvd


def _time_scale(res) -> float | None:
    """a_cr^2 / k [s] of the run, or None (no parameters, or no heating: infinite)."""
    ts = getattr(getattr(res, "params", None), "time_scale", None)
    return float(ts) if ts is not None and np.isfinite(ts) and ts > 0 else None


def _time_note(time_scale: float | None) -> str:
    note = "timestep: time t in s (SI); lengths in m, x = r, y = -z (depth down)"
    if time_scale is None:
        return note
    return (
        f"{note}; dimensionless time k t / a_cr^2 = t / {time_scale:.6g} s "
        "(a_cr^2 / k, fem_reference.Parameters.time_scale)"
    )


def _add_time_fields(vtu: Path, t: float, time_scale: float | None) -> None:
    """Put the time as VTK field data into a ``.vtu`` (meshio 5 does not write field
    data to VTU): ``TimeValue``, ``time_s`` [s] and, with a time scale, ``time_scale_s``
    [s] and ``time_k_t_per_a_cr2`` [-]."""
    values = {"TimeValue": t, "time_s": t}
    if time_scale is not None:
        values.update(time_k_t_per_a_cr2=t / time_scale, time_scale_s=time_scale)
    arrays = "".join(
        f'<DataArray type="Float64" Name="{name}" NumberOfTuples="1" '
        f'format="ascii">{v!r}</DataArray>\n'
        for name, v in values.items()
    )
    text = vtu.read_text(encoding="ascii")
    head, sep, rest = text.partition("<UnstructuredGrid>\n")
    if not sep:
        raise ValueError(f"{vtu}: no <UnstructuredGrid> element to put the time into")
    vtu.write_text(f"{head}{sep}<FieldData>\n{arrays}</FieldData>\n{rest}", encoding="ascii")


def read_pvd(pvd: str | os.PathLike) -> list[tuple[float, Path]]:
    """List ``(time, vtu path)`` of a ``.pvd`` written by :func:`write_series`."""
    import xml.etree.ElementTree as ET

    pvd = Path(pvd)
    root = ET.parse(pvd).getroot()
    return [(float(ds.get("timestep")), pvd.parent / ds.get("file")) for ds in root.iter("DataSet")]
