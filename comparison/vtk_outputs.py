"""The VTK files the harness writes for either solver, in one unit system.

``crosscheck bie --vtk``, ``crosscheck fem --vtk`` and scenes with ``[outputs] vtk = true``
write their series through here, so that the BIE surface series and the FE section series
of the same physics share the time axis (seconds), the length unit (metres) and, by
default, the snapshot times (:func:`field_times`); with ``revolve`` each series also gets
its revolved 3-D copy (:func:`comparison.revolve.revolve_series`).

The BIE is dimensionless: its SI scales are those of the FE run of the same case,
:func:`comparison.mapping.scales` of the SI inputs (the scene's ``[material]`` and
``[loading]``, or :func:`comparison.mapping.parameters_for_a0` for ``a0`` alone, the
material that ``crosscheck fem --a0`` uses).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from bie_solver.fields import SurfaceFields
from bie_solver.vtk import write_series as write_bie_series
from comparison import mapping
from comparison.errors import SceneError
from comparison.revolve import revolve_series

#: number of snapshots the commands keep (t = 0, ..., t_end, evenly spaced)
COMMAND_SNAPSHOTS = 5


def field_times(t_end: float, n: int = COMMAND_SNAPSHOTS) -> list[float]:
    """Snapshot times [k t / a_cr^2] of the ``bie`` and ``fem`` commands: ``n`` from 0 to
    ``t_end``, the same for both so that their series can be viewed side by side."""
    return [float(x) for x in np.linspace(0.0, float(t_end), n)]


def check_revolve(vtk_dir, revolve: int | None) -> None:
    """``--revolve`` writes beside the ``--vtk`` files: refuse it alone, before any run."""
    if revolve is not None and vtk_dir is None:
        raise SceneError("--revolve needs --vtk DIR (the revolved files go beside the series)")


def si_scales(a0: float | None = None, si: Mapping[str, float] | None = None) -> dict:
    """:func:`comparison.mapping.scales` of the SI inputs (``si``, else those for ``a0``)."""
    return mapping.scales(dict(si) if si is not None else mapping.parameters_for_a0(a0))


def write_bie(
    fields: SurfaceFields, folder: Path, scales: Mapping[str, float], revolve: int = 0
) -> list[Path]:
    """The BIE surface series (``surface.pvd``) in SI and, with ``revolve``, its disk.

    Returns
    -------
    list of Path
        The ``.pvd`` files written.
    """
    pvd = write_bie_series(fields, folder, stem="surface", scales=scales)
    return [pvd] + ([revolve_series(pvd, revolve)] if revolve else [])


def write_fem(result, folder: Path, revolve: int = 0) -> list[Path]:
    """The FE section series (``fields.pvd``, ``result.write_vtk``) and its revolved solid."""
    pvd = result.write_vtk(folder)
    if pvd is None:  # a writer that does not say where the index went: nothing to revolve
        return []
    pvd = Path(pvd)
    return [pvd] + ([revolve_series(pvd, revolve)] if revolve else [])
