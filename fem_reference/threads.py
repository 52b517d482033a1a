"""BLAS thread count of a run: the policy, its override, and the context that applies it.

Policy: a run uses :data:`DEFAULT_THREADS` = 1 BLAS thread, whatever the machine. The
per-step work of :func:`fem_reference.solve` is sparse back-substitutions with CHOLMOD's
Cholesky factors (``linalg.Factorised``; its bundled BLAS is single-threaded and outside this
control), a dense product for the heat history and a dense contact system of a few hundred
unknowns: too
little work per BLAS call for threads to pay for their start and synchronisation, and a
BLAS thread that loses its core to another process stalls the call it belongs to.
Measured on 2 shared cores (``benchmarks/threads.py``, ``docs/threads.md``), the default
run took 4.2 to 8.7 times longer with the library's default of two threads than with one
(2.3 to 3.1 on the former tensor-product mesh). A fixed count also makes the round-off
independent of the machine's core count.

Override, strongest first: the ``threads`` argument of :func:`fem_reference.solve`, then
the environment variable :data:`ENV_VAR` (``CROSSCHECK_THREADS``, shared with
``bie_solver``, which has its own copy of this module: the two packages never import each
other). ``0`` leaves the BLAS libraries' own setting untouched (no control); ``1`` to
the number of usable cores sets that many threads for the run. The limit holds only
inside the run (``threadpoolctl.threadpool_limits`` restores the previous one on exit).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager

from threadpoolctl import threadpool_limits

from .errors import InputError

__all__ = ["DEFAULT_THREADS", "ENV_VAR", "limited", "max_threads", "resolve"]

#: environment variable read when ``solve`` gets no ``threads`` argument
ENV_VAR = "CROSSCHECK_THREADS"
#: BLAS threads of a run when neither the argument nor the environment says otherwise
DEFAULT_THREADS = 1


def max_threads() -> int:
    """Cores this process may run on (its CPU affinity where the OS reports it)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # macOS, Windows: no affinity call
        return max(1, os.cpu_count() or 1)


def resolve(threads: int | None = None) -> int:
    """The thread count a run uses: ``threads``, else :data:`ENV_VAR`, else the default.

    Parameters
    ----------
    threads : int or None
        0 (no control) or 1 .. :func:`max_threads`; None: the environment or the policy.

    Returns
    -------
    int
        0 (leave the libraries alone) or the number of BLAS threads.

    Raises
    ------
    InputError
        The value (argument or environment) is not an integer in that range.
    """
    field, value = "threads", threads
    if threads is None:
        raw = os.environ.get(ENV_VAR, "").strip()
        if not raw:
            return DEFAULT_THREADS
        field, value = f"{ENV_VAR} (environment)", raw
        try:
            value = int(raw)
        except ValueError:
            value = raw
    hi = max_threads()
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= hi:
        raise InputError(
            f"{field} must be an integer in 0..{hi} (0: leave the BLAS libraries' own "
            f"setting; {hi} cores usable), got {value!r}"
        )
    return value


@contextmanager
def limited(threads: int | None = None) -> Iterator[int]:
    """Run the ``with`` body with the BLAS (and OpenMP) thread count of :func:`resolve`.

    Yields the resolved count (0: no limit applied). Validation happens on entry, before
    the body's work.
    """
    n = resolve(threads)
    if n == 0:
        yield 0
        return
    with threadpool_limits(limits=n):
        yield n
