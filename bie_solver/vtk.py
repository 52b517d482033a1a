"""VTK time series of the BIE surface fields (meshio ``.vtu`` polylines plus a ``.pvd``).

Each level of a :class:`~bie_solver.fields.SurfaceFields` becomes one ``.vtu``: a polyline
along the surface ``z = 0``, drawn as ``x = r``, ``y = 0``, ``z = 0`` -- the top edge of
the FE's (r, z) section, which ``fem_reference.vtk`` draws with ``x = r``, ``y = -z`` --
with the fields as point data. The package is dimensionless; given the physical scales of
a run (``comparison.mapping.scales``: ``a_cr`` [m], ``time_scale`` = a_cr^2 / k [s],
``pressure_scale`` = P / a_cr^2 [Pa], ``T0`` [K], ``delta_hertz`` = Delta(0) [m]) the
files are in the FE files' units, so both series open together in ParaView on one time
axis and one length scale:

============  =====================  ==================================================
array         with scales            without scales
============  =====================  ==================================================
points        x = r [m]              x = r [a_cr]
``.pvd`` t    seconds                k t / a_cr^2
p, T          [Pa], [K]              (not written)
u_z, gap      [m]                    (not written)
p_star ...    always: p [P/a_cr^2], T [T0], u_z and gap [Delta(0)], r_star [a_cr]
in_contact    1 inside the contact region, 0 outside
============  =====================  ==================================================

Every ``.vtu`` carries field data with both time units: ``TimeValue`` (the ``.pvd`` unit,
which ParaView reads), ``time_k_t_per_a_cr2`` and, with scales, ``time_s`` and
``time_scale_s`` (the names of ``fem_reference.vtk``), the scales themselves, and string
arrays naming the unit of each array (``unit_time``, ``unit_length``, ``unit_p`` ...).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

if TYPE_CHECKING:
    from .fields import SurfaceFields

#: point arrays in SI with their unit, and the scale key of comparison.mapping.scales
SI_ARRAYS = {"p": ("Pa", "pressure_scale"), "T": ("K", "T0"), "u_z": ("m", "delta_hertz")}
SI_ARRAYS["gap"] = ("m", "delta_hertz")
#: the scales a physical write needs
SCALE_KEYS = ("a_cr", "time_scale", "pressure_scale", "T0", "delta_hertz")


def write_series(
    fields: SurfaceFields,
    folder: str | os.PathLike,
    stem: str = "surface",
    scales: Mapping[str, float] | None = None,
) -> Path:
    """Write the surface fields as ``<stem>_NNNN.vtu`` files and a ``<stem>.pvd`` index.

    Parameters
    ----------
    fields : SurfaceFields
        From :func:`bie_solver.fields.solve_with_fields` (dimensionless).
    folder : path
        Output folder (created).
    stem : str
        File name stem.
    scales : mapping, optional
        ``a_cr`` [m], ``time_scale`` [s], ``pressure_scale`` [Pa], ``T0`` [K],
        ``delta_hertz`` [m]: write lengths in m, times in s and the SI arrays too.

    Returns
    -------
    Path
        The ``.pvd`` file.
    """
    sc = _check_scales(scales)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    r = np.asarray(fields.r, float)
    pts = np.zeros((r.size, 3))
    pts[:, 0] = r * (sc["a_cr"] if sc else 1.0)
    seg = np.column_stack([np.arange(r.size - 1), np.arange(1, r.size)])
    entries = []
    for i, t in enumerate(np.asarray(fields.t, float)):
        data = _point_data(fields, i, sc)
        fname = f"{stem}_{i:04d}.vtu"
        tmp = folder / (fname + ".tmp.vtu")
        meshio.write(tmp, meshio.Mesh(pts, [("line", seg)], point_data=data), file_format="vtu")
        t_file = t * sc["time_scale"] if sc else t
        add_field_data(tmp, _field_values(fields, t, t_file, sc), units_text(sc))
        os.replace(tmp, folder / fname)
        entries.append((float(t_file), fname))
    return _write_pvd(folder / f"{stem}.pvd", entries, sc)


def _check_scales(scales) -> dict[str, float] | None:
    if scales is None:
        return None
    missing = [k for k in SCALE_KEYS if k not in scales]
    if missing:
        raise ValueError(f"scales is missing {', '.join(missing)}")
    sc = {k: float(scales[k]) for k in SCALE_KEYS}
    bad = [k for k, v in sc.items() if not (np.isfinite(v) and v > 0)]
    if bad:
        raise ValueError(f"scales must be positive and finite: {', '.join(bad)}")
    return sc


def _point_data(fields: SurfaceFields, i: int, sc) -> dict[str, np.ndarray]:
    r = np.asarray(fields.r, float)
    data = {f"{k}_star": np.asarray(v, float) for k, v in fields.at(i).items()}
    data["r_star"] = r
    region = fields.regions[i] if fields.regions else ()
    inside = np.zeros(r.size)
    for lo, hi in region:
        inside[(r >= lo) & (r <= hi)] = 1.0
    data["in_contact"] = inside
    if sc:
        for name, (_, key) in SI_ARRAYS.items():
            data[name] = data[f"{name}_star"] * sc[key]
    return data


def _field_values(fields: SurfaceFields, t: float, t_file: float, sc) -> dict[str, float]:
    values = {"TimeValue": t_file, "time_k_t_per_a_cr2": float(t), "a0": float(fields.a0)}
    if sc:
        values.update(
            time_s=t_file,
            time_scale_s=sc["time_scale"],
            a_cr_m=sc["a_cr"],
            pressure_scale_Pa=sc["pressure_scale"],
            T0_K=sc["T0"],
            delta_hertz_m=sc["delta_hertz"],
        )
    return values


def units_text(sc) -> str:
    """The units of the time, the points and every point array, as one line."""
    head = (
        "time: s; length: m; p: Pa; T: K; u_z: m; gap: m; "
        if sc
        else ("time: k t / a_cr^2; length: a_cr; ")
    )
    return head + (
        "p_star: P / a_cr^2; T_star: T0; u_z_star, gap_star: Delta(0) (Hertz approach); "
        "r_star: a_cr; u_z into the body; in_contact: 1 in the contact region"
    )


def add_field_data(vtu: Path, values: Mapping[str, float], text: str) -> None:
    """Put numbers and one text into a ``.vtu`` as VTK field data (meshio 5 writes none
    to VTU). The text is stored as the UInt8 array ``units`` of its ASCII codes: VTK's
    String arrays would be nicer in ParaView, but meshio cannot read a file holding one."""
    arrays = [
        f'<DataArray type="Float64" Name={quoteattr(k)} NumberOfTuples="1" '
        f'format="ascii">{float(v)!r}</DataArray>'
        for k, v in values.items()
    ]
    codes = " ".join(str(b) for b in text.encode("ascii"))
    arrays.append(
        f'<DataArray type="UInt8" Name="units" NumberOfTuples="{len(text)}" '
        f'format="ascii">{codes}</DataArray>'
    )
    insert_field_data_xml(vtu, "<FieldData>\n" + "\n".join(arrays) + "\n</FieldData>\n")


def insert_field_data_xml(vtu: Path, block: str) -> None:
    """Insert a ``<FieldData>`` XML block right after ``<UnstructuredGrid>``."""
    text = Path(vtu).read_text(encoding="ascii")
    head, sep, rest = text.partition("<UnstructuredGrid>\n")
    if not sep:
        raise ValueError(f"{vtu}: no <UnstructuredGrid> element to put the field data into")
    Path(vtu).write_text(f"{head}{sep}{block}{rest}", encoding="ascii")


def read_field_data(vtu: str | os.PathLike) -> dict[str, float | str]:
    """The field data of a ``.vtu`` read from its XML: numbers, and ``units`` as text."""
    out: dict[str, float | str] = {}
    fd = ET.parse(vtu).getroot().find(".//FieldData")
    for arr in [] if fd is None else list(fd):
        name, words = arr.get("Name"), (arr.text or "").split()
        if arr.get("type") == "UInt8":
            out[name] = bytes(int(c) for c in words).decode("ascii")
        else:
            out[name] = float(words[0])
    return out


def write_collection(pvd: Path, entries: list[tuple[float, str]], comment: str) -> Path:
    """Write a ParaView collection ``pvd`` of ``(timestep, file)`` entries atomically, with
    ``comment`` (the units) in its header; ``--`` is not allowed inside an XML comment."""
    lines = [
        '<?xml version="1.0"?>',
        f"<!-- {comment.replace('--', '-')} -->",
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
        "  <Collection>",
        *(
            f'    <DataSet timestep="{t!r}" group="" part="0" file={quoteattr(f)}/>'
            for t, f in entries
        ),
        "  </Collection>",
        "</VTKFile>",
        "",
    ]
    tmp = pvd.parent / (pvd.name + ".tmp")
    tmp.write_text("\n".join(lines))
    os.replace(tmp, pvd)
    return pvd


def _write_pvd(pvd: Path, entries: list[tuple[float, str]], sc) -> Path:
    note = (
        "timestep: time t in s; lengths in m (x = r on the surface z = 0); "
        f"k t / a_cr^2 = t / {sc['time_scale']:.6g} s"
        if sc
        else "timestep: time k t / a_cr^2; lengths in a_cr (x = r on the surface z = 0)"
    )
    write_collection(pvd, entries, f"BIE surface fields. {note}")
    return pvd
