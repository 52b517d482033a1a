"""The keyword options of the paper scheme (``method="paper"``) and their validation."""

from __future__ import annotations

from dataclasses import dataclass

from .errors import InputError

DEFAULT_RINGS = 40
_OPTIONS = ("check", "extra_rings", "intervals", "max_iter", "max_regrid", "thermal_snapshots")


@dataclass(frozen=True)
class PaperOptions:
    """Validated settings of the paper scheme (see :func:`solve_paper` for their meaning).

    Attributes
    ----------
    rings : int
        Rings inside the contact circle, ``n``.
    extra_rings : int
        Candidate rings outside it.
    max_iter : int
        Active-set solves per variant of the contact rule.
    max_regrid : int
        Grid rebuilds per step.
    check : bool
        Keep per-step equilibrium, pressure and gap records.
    intervals : {"end", "centred"}
        Time interval heated by ``p_l``.
    thermal_snapshots : bool
        Keep the thermal displacement term at every pressure time (only when thermal).
    """

    rings: int
    extra_rings: int
    max_iter: int = 60
    max_regrid: int = 8
    check: bool = False
    intervals: str = "end"
    thermal_snapshots: bool = False

    @property
    def n_total(self) -> int:
        """Rings of every grid: ``rings + extra_rings``."""
        return self.rings + self.extra_rings


def check_options(options: dict) -> None:
    unknown = set(options) - set(_OPTIONS)
    if unknown:
        raise InputError(
            f"unknown option(s) for method 'paper': {sorted(unknown)}; allowed: {sorted(_OPTIONS)}"
        )


def paper_options(rings: int | None, thermal: bool, options: dict) -> PaperOptions:
    """Validate the keyword options of :func:`solve_paper`.

    Parameters
    ----------
    rings : int or None
        Rings inside the contact circle; None: :data:`DEFAULT_RINGS`.
    thermal : bool
        Whether the thermal term is on (thermal snapshots need it).
    options : dict
        The ``**options`` of :func:`solve_paper`.

    Returns
    -------
    PaperOptions

    Raises
    ------
    InputError
        For an unknown option or an ``intervals`` other than ``"end"``/``"centred"``.
    """
    check_options(options)
    n = DEFAULT_RINGS if rings is None else int(rings)
    intervals = options.get("intervals", "end")
    if intervals not in ("end", "centred"):
        raise InputError(f"intervals must be 'end' or 'centred', got {intervals!r}")
    return PaperOptions(
        rings=n,
        extra_rings=int(options.get("extra_rings", max(3, n // 10))),
        max_iter=int(options.get("max_iter", 60)),
        max_regrid=int(options.get("max_regrid", 8)),
        check=bool(options.get("check", False)),
        intervals=intervals,
        thermal_snapshots=bool(options.get("thermal_snapshots", False)) and thermal,
    )
