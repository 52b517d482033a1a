"""Revolve the axisymmetric VTK series of either solver into 3-D.

Both solvers write planar files with ``x = r`` and the axis of symmetry along ``y``: the
FE its (r, z) section (quads, ``y = -z``), the BIE its surface line (``y = 0``).
:func:`revolve_series` turns a ``.pvd`` series of either into ``<stem>_revolved.pvd``
with ``n`` angular segments over the full turn: a line becomes a surface (quads, and
triangles at the axis: the BIE disk), a quad a volume cell (hexahedra; at the axis wedges,
or a wedge and a pyramid for a quad touching it at one corner: the FE solid). Points on
the axis are kept once, so an array has one value there, as in the section.

Point data are carried over: a scalar keeps its value at every angle (``T``, ``p``, the
cylindrical stress components ``sigma_rr`` ...), a 3-vector is rotated with its point
(the FE's ``u``). Field data (the times in both units, the scales) are copied from each
section file unchanged, so the revolved series has the time axis of the section's.

This is pyvista's ``extrude_rotate`` (which sweeps a surface, not a volume) done with
numpy and meshio for cells of any dimension; pyvista is not needed to write the files.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import meshio
import numpy as np

from bie_solver.vtk import insert_field_data_xml, write_collection
from comparison.errors import SceneError
from fem_reference.vtk import read_pvd

#: allowed number of angular segments (3: the coarsest closed solid; 360: one per degree)
SEGMENTS_RANGE = (3, 360)


def check_segments(n, name: str = "--revolve") -> int:
    """``n`` as an int in :data:`SEGMENTS_RANGE`, else a one-line SceneError naming it."""
    lo, hi = SEGMENTS_RANGE
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not lo <= n <= hi:
        raise SceneError(f"{name} must be an integer in [{lo}, {hi}], got {n!r}")
    return int(n)


class _Nodes:
    """Indices of the revolved points: axis nodes once, the others once per angle."""

    def __init__(self, x: np.ndarray, n: int):
        tol = 1e-12 * max(float(np.max(np.abs(x), initial=0.0)), 1e-300)
        if np.any(x < -tol):
            raise ValueError("revolve: the section must lie in x = r >= 0")
        self.on_axis = np.abs(x) <= tol
        self.n = n
        self.xy = None
        self.n_axis = int(self.on_axis.sum())
        self.axis_id = np.cumsum(self.on_axis) - 1
        self.off_id = np.cumsum(~self.on_axis) - 1

    def __call__(self, i: int, k: int) -> int:
        if self.on_axis[i]:
            return int(self.axis_id[i])
        return self.n_axis + int(self.off_id[i]) * self.n + k % self.n

    def rings(self, ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Indices of off-axis nodes ``ids`` (any shape) at every angle k and at k + 1:
        two arrays of shape ``ids.shape + (n,)``."""
        base = self.n_axis + self.off_id[ids] * self.n
        k = np.arange(self.n)
        return base[..., None] + k, base[..., None] + (k + 1) % self.n

    def count(self) -> int:
        return self.n_axis + int((~self.on_axis).sum()) * self.n

    def spread(self, values: np.ndarray) -> np.ndarray:
        """Per-point rows of the revolved mesh: axis rows once, the others n times."""
        return np.concatenate(
            [values[self.on_axis], np.repeat(values[~self.on_axis], self.n, axis=0)]
        )


def _line_cells(seg: np.ndarray, P: _Nodes) -> dict[str, list]:
    ax = P.on_axis[seg].sum(axis=1)
    now, nxt = P.rings(seg[ax == 0])  # (m, 2, n): the bulk, as whole arrays
    quads = np.stack([now[:, 0], now[:, 1], nxt[:, 1], nxt[:, 0]], axis=-1).reshape(-1, 4)
    out: dict[str, list] = {"quad": [quads], "triangle": []}
    for a, b in seg[ax > 0]:
        if P.on_axis[a] and P.on_axis[b]:
            continue  # a segment on the axis sweeps no area
        if P.on_axis[b]:
            a, b = b, a
        for k in range(P.n):
            out["triangle"].append([[P(a, 0), P(b, k), P(b, k + 1)]])
    return out


def _counterclockwise(quads: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """The quads with their nodes counter-clockwise in the (x, y) plane, so that every
    revolved cell below has the node order of a positive volume."""
    x, y = xy[quads, 0], xy[quads, 1]
    area2 = np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1)
    return np.where((area2 < 0)[:, None], quads[:, ::-1], quads)


def _quad_cells(quads: np.ndarray, P: _Nodes) -> dict[str, list]:
    quads = _counterclockwise(quads, P.xy)
    n_ax = P.on_axis[quads].sum(axis=1)
    now, nxt = P.rings(quads[n_ax == 0])  # (m, 4, n): the bulk, as whole arrays
    hexes = np.concatenate([now, nxt], axis=1).transpose(0, 2, 1).reshape(-1, 8)
    out: dict[str, list] = {"hexahedron": [hexes], "wedge": [], "pyramid": []}
    for q in quads[n_ax > 0]:
        ax = P.on_axis[q]
        if ax.sum() == 2:
            i = next(j for j in range(4) if ax[j] and ax[(j + 1) % 4])
            a, b, c, d = np.roll(q, -i)
            for k in range(P.n):
                out["wedge"].append(
                    [[P(a, 0), P(d, k + 1), P(d, k), P(b, 0), P(c, k + 1), P(c, k)]]
                )
        elif ax.sum() == 1:
            a, b, c, d = np.roll(q, -int(np.argmax(ax)))
            for k in range(P.n):
                out["wedge"].append(
                    [[P(b, k + 1), P(c, k + 1), P(d, k + 1), P(b, k), P(c, k), P(d, k)]]
                )
                out["pyramid"].append([[P(b, k), P(b, k + 1), P(d, k + 1), P(d, k), P(a, 0)]])
        else:
            raise ValueError(f"revolve: quad {q.tolist()} has {int(ax.sum())} nodes on the axis")
    return out


def revolve_mesh(mesh: meshio.Mesh, n: int) -> meshio.Mesh:
    """The mesh revolved about the y axis in ``n`` segments (see the module docstring).

    Parameters
    ----------
    mesh : meshio.Mesh
        Planar section, ``x = r >= 0``, ``z = 0``; cells ``line`` and/or ``quad``.
    n : int
        Angular segments over 360 degrees.

    Returns
    -------
    meshio.Mesh
        Points ``(r cos th, y, r sin th)``, ``th = 2 pi k / n``; point data as described.
    """
    n = check_segments(n, "segments")
    x, y = mesh.points[:, 0], mesh.points[:, 1]
    P = _Nodes(x, n)
    P.xy = mesh.points[:, :2]
    th = 2.0 * np.pi * np.arange(n) / n
    # every angle of an off-axis point, in the order of _Nodes
    ang = np.concatenate([np.zeros(P.n_axis), np.tile(th, int((~P.on_axis).sum()))])
    r, yy = P.spread(x), P.spread(y)
    pts = np.column_stack([r * np.cos(ang), yy, r * np.sin(ang)])
    cells: dict[str, list] = {}
    for block in mesh.cells:
        if block.type == "line":
            made = _line_cells(block.data, P)
        elif block.type == "quad":
            made = _quad_cells(block.data, P)
        else:
            raise ValueError(f"revolve: cells of type {block.type!r} are not supported")
        for kind, rows in made.items():
            cells.setdefault(kind, []).extend(rows)
    data = {}
    for name, v in mesh.point_data.items():
        v = P.spread(np.asarray(v, float))
        if v.ndim == 2 and v.shape[1] == 3:  # a vector turns with its point
            c, s = np.cos(ang), np.sin(ang)
            v = np.column_stack([v[:, 0] * c - v[:, 2] * s, v[:, 1], v[:, 0] * s + v[:, 2] * c])
        data[name] = v
    blocks = [
        (k, np.concatenate([np.asarray(b, np.int64).reshape(len(b), -1) for b in v]))
        for k, v in cells.items()
        if sum(len(b) for b in v)
    ]
    return meshio.Mesh(pts, blocks, point_data=data)


def _field_data_block(vtu: Path) -> str:
    m = re.search(r"<FieldData>.*?</FieldData>\n?", vtu.read_text(encoding="ascii"), re.S)
    return "" if m is None else m.group(0).rstrip("\n") + "\n"


def revolve_series(pvd: str | os.PathLike, n: int, stem: str | None = None) -> Path:
    """Revolve every file of a ``.pvd`` series; write ``<stem>_revolved.pvd`` beside it.

    Parameters
    ----------
    pvd : path
        A series of ``fem_reference.vtk.write_series`` or ``bie_solver.vtk.write_series``.
    n : int
        Angular segments, in :data:`SEGMENTS_RANGE`.
    stem : str, optional
        Output stem; default ``<pvd stem>_revolved``.

    Returns
    -------
    Path
        The revolved ``.pvd`` (same timesteps as ``pvd``).
    """
    n = check_segments(n, "segments")
    pvd = Path(pvd)
    stem = stem or f"{pvd.stem}_revolved"
    entries = []
    for i, (t, vtu) in enumerate(read_pvd(pvd)):
        out = revolve_mesh(meshio.read(vtu), n)
        fname = f"{stem}_{i:04d}.vtu"
        tmp = pvd.parent / (fname + ".tmp.vtu")
        meshio.write(tmp, out, file_format="vtu")
        block = _field_data_block(vtu)
        if block:
            insert_field_data_xml(tmp, block)
        os.replace(tmp, pvd.parent / fname)
        entries.append((t, fname))
    note = re.search(r"<!--(.*?)-->", pvd.read_text(), re.S)
    text = (note.group(1).strip() + "; " if note else "") + (
        f"revolved about the axis (x = 0, along y) in {n} segments"
    )
    return write_collection(pvd.parent / f"{stem}.pvd", entries, text)
