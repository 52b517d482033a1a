"""One executor interface for studies and multi-scene runs.

``make_executor()`` returns a context manager with a single method,
``run(fn, items) -> iterator of Outcome`` yielding outcomes *as tasks complete* (so the
caller can store each result the moment it exists). Backends, in the registry
:data:`BACKENDS`:

* ``"pool"`` (default): :class:`concurrent.futures.ProcessPoolExecutor` on this machine.
* ``"serial"``: in the calling process, in order (debugging, timing studies that must not
  share the cores, and tests).
* ``"dask"``: Dask distributed, either an existing scheduler (``scheduler="tcp://host:8786"``)
  or a :class:`distributed.LocalCluster` with ``dask_local=N`` workers. Dask is imported
  only here, inside the backend, so the package works without it.

Every worker process of the ``"pool"`` and ``"dask"`` (processes) backends uses one BLAS
thread (:func:`init_worker`, :data:`WORKER_ENV`): N workers on N cores with several BLAS
threads each would oversubscribe the cores, and the solvers' per-step work is too small to
gain from threads anyway (docs/threads.md). The serial backend leaves the calling process
to the solvers' own policy.

A task that raises does not stop the others: its outcome carries the error text, and the
caller decides (the sweep records it and retries it on the next run).
"""

from __future__ import annotations

import os
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from typing import Any

from threadpoolctl import threadpool_limits

from comparison.errors import SceneError

# no numpy (or any module importing it) at the top of this module: a spawned pool worker
# imports it to unpickle init_worker, which must set WORKER_ENV before numpy loads

__all__ = [
    "BACKENDS",
    "DaskExecutor",
    "Outcome",
    "PoolExecutor",
    "SerialExecutor",
    "WORKER_ENV",
    "add_executor_arguments",
    "executor_from_args",
    "init_worker",
    "make_executor",
]


@dataclass
class Outcome:
    """Result of one task.

    Attributes
    ----------
    index : int
        Position of the task in the submitted sequence.
    ok : bool
        False if the task raised.
    value : Any
        Return value (None on failure).
    error : str
        ``"ExcType: message"`` on failure, else ``""``.
    traceback : str
        Formatted traceback on failure (worker side), else ``""``.
    wall_s : float
        Wall time of the task itself, seconds (measured where it ran).
    """

    index: int
    ok: bool
    value: Any = None
    error: str = ""
    traceback: str = ""
    wall_s: float = 0.0


#: environment of a worker process: the thread counts OpenBLAS, MKL and OpenMP read when
#: they load, and the solvers' own override (``CROSSCHECK_THREADS``, read at every solve)
WORKER_ENV: dict[str, str] = {
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "CROSSCHECK_THREADS": "1",
}


def init_worker() -> None:
    """Make this worker process use one BLAS thread (pool initializer, Dask preload).

    Both halves are needed: the environment governs the libraries loaded after this call
    (all of them in a spawned worker; scipy's own OpenBLAS, loaded at the first
    ``scipy.linalg`` import, in a forked one) and every later ``solve`` of the two
    solvers; ``threadpool_limits`` lowers the libraries a forked worker inherited already
    loaded, which read their environment long ago.
    """
    os.environ.update(WORKER_ENV)
    threadpool_limits(limits=1)


def _call(fn: Callable, item: Any, index: int) -> Outcome:
    """Run one task and turn any exception into a failed Outcome (runs on the worker)."""
    t0 = time.perf_counter()
    try:
        value = fn(item)
    except Exception as exc:  # noqa: BLE001 - a failing task must not kill the sweep
        return Outcome(
            index,
            False,
            None,
            f"{type(exc).__name__}: {exc}",
            traceback.format_exc(),
            time.perf_counter() - t0,
        )
    return Outcome(index, True, value, "", "", time.perf_counter() - t0)


def _result_or_failure(fut, index: int) -> Outcome:
    """The task's Outcome, or a failed one if the worker itself died (killed, OOM, lost)."""
    try:
        return fut.result()
    except Exception as exc:  # noqa: BLE001 - BrokenProcessPool, KilledWorker, ...
        return Outcome(
            index,
            False,
            None,
            f"worker lost: {type(exc).__name__}: {exc}",
            traceback.format_exc(),
            0.0,
        )


class SerialExecutor:
    """Runs the tasks one after the other in this process."""

    name = "serial"
    active = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def run(self, fn: Callable, items: Iterable) -> Iterator[Outcome]:
        for i, item in enumerate(items):
            yield _call(fn, item, i)

    def describe(self) -> str:
        return "serial (this process)"


class PoolExecutor:
    """Local process pool (``concurrent.futures``); ``workers=None``: one per core."""

    name = "pool"

    def __init__(self, workers: int | None = None):
        if workers is not None and workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        self.workers = workers or os.cpu_count() or 1
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self):
        self._pool = ProcessPoolExecutor(max_workers=self.workers, initializer=init_worker)
        return self

    def __exit__(self, *exc):
        if self._pool is not None:
            # cancel queued tasks on an interrupt so that Ctrl-C returns promptly
            self._pool.shutdown(wait=True, cancel_futures=exc[0] is not None)
            self._pool = None
        return False

    def run(self, fn: Callable, items: Iterable) -> Iterator[Outcome]:
        if self._pool is None:
            raise RuntimeError("PoolExecutor.run outside its 'with' block")
        index = {self._pool.submit(_call, fn, item, i): i for i, item in enumerate(items)}
        pending = set(index)
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                yield _result_or_failure(fut, index[fut])

    @property
    def active(self) -> bool:
        return self._pool is not None

    def describe(self) -> str:
        return f"process pool, {self.workers} workers"


class DaskExecutor:
    """Dask distributed: an existing scheduler or a LocalCluster of ``dask_local`` workers.

    Parameters
    ----------
    scheduler : str or None
        Address of a running scheduler (``tcp://host:8786``).
    dask_local : int or None
        Number of workers of a LocalCluster started (and stopped) here.
    processes : bool
        LocalCluster with worker processes (True) or threads in this process (False,
        light; used by the tests).
    threads_per_worker : int
        Threads per LocalCluster worker (1: the solvers are not thread-parallel).
    """

    name = "dask"

    def __init__(
        self,
        scheduler: str | None = None,
        dask_local: int | None = None,
        processes: bool = True,
        threads_per_worker: int = 1,
    ):
        if (scheduler is None) == (dask_local is None):
            raise ValueError("dask executor needs exactly one of scheduler=ADDRESS or dask_local=N")
        if dask_local is not None and dask_local < 1:
            raise ValueError(f"dask_local must be >= 1, got {dask_local}")
        self.scheduler, self.dask_local = scheduler, dask_local
        self.processes, self.threads_per_worker = processes, threads_per_worker
        self._client = self._cluster = None

    def __enter__(self):
        try:
            from distributed import Client, LocalCluster
        except ImportError as exc:  # pragma: no cover - depends on the installation
            raise RuntimeError(
                "the dask executor needs 'dask[distributed]' "
                "(pip install thermocontact-crosscheck[dask])"
            ) from exc
        if self.scheduler is not None:
            self._client = Client(self.scheduler)
            # the cluster's workers run already: lower them in place (workers that join
            # later keep their own setting; start them with WORKER_ENV in their environment)
            self._client.run(init_worker)
        else:
            # worker processes get WORKER_ENV before they start (the nanny's env); thread
            # workers share this process and its setting, which is left alone
            env = {"env": dict(WORKER_ENV)} if self.processes else {}
            self._cluster = LocalCluster(
                n_workers=self.dask_local,
                threads_per_worker=self.threads_per_worker,
                processes=self.processes,
                dashboard_address=None,
                **env,
            )
            self._client = Client(self._cluster)
        return self

    def __exit__(self, *exc):
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None
        return False

    def run(self, fn: Callable, items: Iterable) -> Iterator[Outcome]:
        if self._client is None:
            raise RuntimeError("DaskExecutor.run outside its 'with' block")
        from distributed import as_completed

        # pure=False: two equal specs are still two runs (timings, retries)
        futures = [
            self._client.submit(_call, fn, item, i, pure=False) for i, item in enumerate(items)
        ]
        index = {fut.key: i for i, fut in enumerate(futures)}
        try:
            for fut in as_completed(futures):
                yield _result_or_failure(fut, index[fut.key])
        finally:
            for fut in futures:
                if not fut.done():
                    fut.cancel()

    @property
    def active(self) -> bool:
        return self._client is not None

    def describe(self) -> str:
        if self.scheduler is not None:
            return f"dask scheduler {self.scheduler}"
        kind = "processes" if self.processes else "threads"
        return f"dask LocalCluster, {self.dask_local} workers ({kind})"


#: backend name -> class
BACKENDS: dict[str, type] = {"serial": SerialExecutor, "pool": PoolExecutor, "dask": DaskExecutor}


def make_executor(
    kind: str | None = None,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    dask_local: int | None = None,
    processes: bool = True,
):
    """Build an executor (use it as a context manager).

    Parameters
    ----------
    kind : {"pool", "serial", "dask"} or None
        None: ``"dask"`` if ``scheduler`` or ``dask_local`` is given, else ``"pool"``.
    workers : int or None
        Pool size of the ``"pool"`` backend (None: one per core).
    scheduler : str or None
        Dask scheduler address.
    dask_local : int or None
        Workers of a Dask LocalCluster.
    processes : bool
        LocalCluster with processes (True) or threads (False).
    """
    if kind is None:
        kind = "dask" if (scheduler is not None or dask_local is not None) else "pool"
    if kind not in BACKENDS:
        raise ValueError(f"executor must be one of {sorted(BACKENDS)}, got {kind!r}")
    if kind == "serial":
        return SerialExecutor()
    if kind == "pool":
        return PoolExecutor(workers)
    return DaskExecutor(scheduler=scheduler, dask_local=dask_local, processes=processes)


def add_executor_arguments(parser) -> None:
    """Add ``--jobs N``, ``--serial``, ``--scheduler ADDRESS``, ``--dask-local N``."""
    g = parser.add_argument_group("parallel execution")
    g.add_argument(
        "--jobs",
        "-j",
        type=int,
        default=None,
        metavar="N",
        help="local process pool size (default: one per core)",
    )
    g.add_argument(
        "--serial", action="store_true", help="run the tasks one after the other in this process"
    )
    g.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="Dask distributed scheduler address, e.g. tcp://host:8786",
    )
    g.add_argument(
        "--dask-local",
        type=int,
        default=None,
        metavar="N",
        help="start a Dask LocalCluster with N workers",
    )


def executor_from_args(args, default: str = "pool"):
    """Executor chosen by the options of :func:`add_executor_arguments`."""
    scheduler = getattr(args, "scheduler", None)
    dask_local = getattr(args, "dask_local", None)
    if scheduler is not None or dask_local is not None:
        return make_executor("dask", scheduler=scheduler, dask_local=dask_local)
    if getattr(args, "serial", False):
        return make_executor("serial")
    jobs = getattr(args, "jobs", None)
    if jobs is not None:
        if jobs < 1:
            raise SceneError(f"--jobs must be >= 1, got {jobs}")
        return make_executor("pool", workers=jobs)
    return make_executor(default)
