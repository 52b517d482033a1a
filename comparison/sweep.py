"""Resumable sweeps: many independent runs, each stored once, atomically.

Each run is keyed by a SHA-256 of the canonical JSON of ``{task, params, code}``:

* ``task`` names the function (``module:qualname``),
* ``params`` is the run's specification (a scene echo, solver options, ...), canonicalised
  (keys sorted, tuples as lists, numbers compared by value so ``5`` and ``5.0`` are one key,
  numpy scalars as Python numbers),
* ``code`` is :func:`code_version`: the package version and a hash of the solver sources,
  so editing a solver invalidates its stored runs while editing a report does not.

The result of a run is written by the *calling* process as ``<store>/runs/<key>.json``
by :func:`comparison.io.write_json` (a temporary file in the same folder and
:func:`os.replace`, atomic on POSIX and Windows): a sweep killed at any moment leaves only
complete records (plus at most a stray temporary file that is ignored and cleaned up). Rerunning
the sweep loads what is done,
runs only what is missing or failed, and loses nothing. Because results travel back to the
caller, remote Dask workers need no shared file system.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.metadata
import importlib.util
import json
import math
import os
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from comparison.executor import SerialExecutor
from comparison.io import clean_temporaries, jsonable, write_json

__all__ = [
    "SOLVER_PACKAGES",
    "Store",
    "SweepReport",
    "canonical",
    "code_version",
    "run_key",
    "run_sweep",
]

#: packages whose sources define the "code version" of a solver run
SOLVER_PACKAGES: tuple[str, ...] = ("bie_solver", "fem_reference")
DISTRIBUTION = "thermocontact-crosscheck"


def _canon(obj: Any) -> Any:
    """JSON-ready canonical form used only for hashing (values, not types, matter)."""
    if isinstance(obj, bool) or obj is None or isinstance(obj, str):
        return obj
    if hasattr(obj, "item") and callable(obj.item) and getattr(obj, "ndim", 0) == 0:
        return _canon(obj.item())  # numpy scalar
    if isinstance(obj, (int, float)):
        x = float(obj)
        if not math.isfinite(x):
            return repr(x)
        return 0.0 if x == 0.0 else x  # -0.0 and 0.0 are one run
    if isinstance(obj, dict):
        return {str(k): _canon(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, (list, tuple)) or (hasattr(obj, "tolist") and hasattr(obj, "ndim")):
        seq = obj.tolist() if hasattr(obj, "tolist") else obj
        return [_canon(v) for v in seq]
    if hasattr(obj, "__dataclass_fields__"):
        return _canon(asdict(obj))
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    raise TypeError(f"cannot canonicalise {type(obj).__name__} for a sweep key")


def canonical(obj: Any) -> str:
    """Canonical JSON text of ``obj`` (sorted keys, no whitespace, numbers as floats)."""
    return json.dumps(_canon(obj), sort_keys=True, separators=(",", ":"), allow_nan=False)


def run_key(task: str, params: Any, code: str) -> str:
    """SHA-256 hex key of one run."""
    text = canonical({"task": task, "params": params, "code": code})
    return hashlib.sha256(text.encode()).hexdigest()


def _package_files_in(root: Path) -> list[Path]:
    return sorted(p for p in root.rglob("*.py") if "__pycache__" not in p.parts)


def code_version(
    packages: Sequence[str] = SOLVER_PACKAGES, extra_files: Sequence[os.PathLike | str] = ()
) -> str:
    """Version string of the code a run depends on.

    ``"<distribution version>+<12 hex digits>"``, the digits a SHA-256 over the relative
    path and bytes of every ``.py`` file of ``packages`` and of ``extra_files``.
    """
    try:
        version = importlib.metadata.version(DISTRIBUTION)
    except importlib.metadata.PackageNotFoundError:
        version = "0+unknown"
    h = hashlib.sha256()
    for pkg in packages:
        spec = importlib.util.find_spec(pkg)
        locs = list(spec.submodule_search_locations or []) if spec else []
        for loc in locs:
            for path in _package_files_in(Path(loc)):
                h.update(f"{pkg}/{path.relative_to(loc).as_posix()}\0".encode())
                h.update(path.read_bytes())
    for f in extra_files:
        p = Path(f)
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return f"{version}+{h.hexdigest()[:12]}"


def _record(record: dict, key: str) -> dict:
    """A stored record: strict JSON (NaN and infinities as "nan", "inf" text)."""
    return jsonable(dict(record, key=key), nonfinite="text")


class Store:
    """Folder of run records ``runs/<key>.json`` (done) and ``failed/<key>.json``.

    Parameters
    ----------
    root : path
        Folder of the sweep (created if missing).
    """

    def __init__(self, root: os.PathLike | str):
        self.root = Path(root)
        self.runs = self.root / "runs"
        self.failed = self.root / "failed"
        self.runs.mkdir(parents=True, exist_ok=True)
        self.failed.mkdir(parents=True, exist_ok=True)
        self._clean_temporaries()

    def _clean_temporaries(self) -> None:
        # a killed writer can leave a temporary file; it never counts as a record
        # (".tmp-*.json": the name the stores of earlier versions gave them)
        for d in (self.runs, self.failed):
            clean_temporaries(d)
            for tmp in d.glob(".tmp-*"):
                try:
                    tmp.unlink()
                except OSError:
                    pass

    def path(self, key: str) -> Path:
        return self.runs / f"{key}.json"

    def has(self, key: str) -> bool:
        return self.load(key) is not None

    def load(self, key: str) -> dict | None:
        """The stored record, or None (missing or unreadable: then it is simply rerun)."""
        p = self.path(key)
        try:
            with open(p, encoding="utf-8") as fh:
                rec = json.load(fh)
        except (OSError, ValueError):
            return None
        return rec if rec.get("key") == key else None

    def keys(self) -> list[str]:
        return sorted(p.stem for p in self.runs.glob("*.json"))

    def save(self, key: str, record: dict) -> None:
        """Store a finished run atomically and forget an earlier failure of it."""
        write_json(self.path(key), _record(record, key), indent=None, nonfinite="text")
        try:
            (self.failed / f"{key}.json").unlink()
        except FileNotFoundError:
            pass

    def code_versions(self) -> list[str]:
        """Code versions of the stored runs, newest finished first."""
        newest: dict[str, str] = {}
        for p in self.runs.glob("*.json"):
            try:
                rec = json.loads(p.read_text(encoding="utf-8"))
            except ValueError:
                continue
            c, f = rec.get("code"), rec.get("finished", "")
            if c is not None and f >= newest.get(c, ""):
                newest[c] = f
        return sorted(newest, key=lambda c: newest[c], reverse=True)

    def save_failure(self, key: str, record: dict) -> None:
        write_json(self.failed / f"{key}.json", _record(record, key), indent=None, nonfinite="text")

    def failures(self) -> list[dict]:
        out = []
        for p in sorted(self.failed.glob("*.json")):
            try:
                out.append(json.loads(p.read_text(encoding="utf-8")))
            except ValueError:
                continue
        return out


@dataclass
class SweepReport:
    """What a sweep did.

    Attributes
    ----------
    keys : list of str
        Key of each requested run, aligned with the parameter list.
    results : list
        Stored ``result`` of each run (None where it failed).
    records : list of dict or None
        Full stored records (result, params, code, wall_s, finished).
    ran, skipped, failed : list of int
        Indices run now, found done, failed now.
    errors : dict[int, str]
        Error text of each failed index.
    """

    keys: list
    results: list
    records: list
    ran: list = field(default_factory=list)
    skipped: list = field(default_factory=list)
    failed: list = field(default_factory=list)
    errors: dict = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        return not self.failed and all(r is not None for r in self.records)

    def summary(self) -> str:
        return (
            f"{len(self.keys)} runs: {len(self.skipped)} already done, "
            f"{len(self.ran)} run now, {len(self.failed)} failed"
        )


def task_name(fn: Callable) -> str:
    return f"{fn.__module__}:{fn.__qualname__}"


def run_sweep(
    fn: Callable[[Any], Any],
    params: Iterable[Any],
    store: Store | os.PathLike | str,
    executor=None,
    *,
    code: str | None = None,
    task: str | None = None,
    progress: Callable[[int, int, str], None] | None = None,
    retry_failed: bool = True,
) -> SweepReport:
    """Run ``fn(p)`` for every ``p`` in ``params`` that is not already stored.

    Parameters
    ----------
    fn : callable
        A picklable (module-level) function of one argument returning a JSON-able value
        (dicts, lists, numbers, strings, numpy arrays).
    params : iterable
        Run specifications (canonicalisable: dicts, lists, numbers, strings, dataclasses).
    store : Store or path
        Where records live.
    executor : executor or None
        From :func:`comparison.executor.make_executor`; None: serial. It is entered here if
        it is not yet running.
    code : str or None
        Code version in the key; None: :func:`code_version` of the solver packages.
    task : str or None
        Task name in the key; None: ``fn``'s ``module:qualname``.
    progress : callable or None
        ``progress(done, total, message)`` after each finished run.
    retry_failed : bool
        Rerun runs that failed before (default). False: leave them failed.

    Returns
    -------
    SweepReport
    """
    store = store if isinstance(store, Store) else Store(store)
    params = list(params)
    code = code_version() if code is None else code
    task = task_name(fn) if task is None else task
    keys = [run_key(task, p, code) for p in params]
    records: list[dict | None] = [store.load(k) for k in keys]
    report = SweepReport(keys=keys, results=[None] * len(params), records=records)
    failed_before = {f.get("key") for f in store.failures()}
    todo: list[int] = []
    seen: dict[str, int] = {}
    for i, (k, rec) in enumerate(zip(keys, records)):
        if rec is not None:
            report.skipped.append(i)
        elif k in seen:
            continue  # the same run twice in one sweep: compute once
        elif not retry_failed and k in failed_before:
            report.failed.append(i)
            report.errors[i] = "failed in an earlier sweep (retry_failed=False)"
        else:
            seen[k] = i
            todo.append(i)

    executor = executor if executor is not None else SerialExecutor()
    entered = False
    if not executor.active:
        executor.__enter__()
        entered = True
    done = len(report.skipped)
    try:
        if todo:
            for out in executor.run(fn, [params[i] for i in todo]):
                i = todo[out.index]
                base = {
                    "task": task,
                    "params": _canon(params[i]),
                    "code": code,
                    "wall_s": out.wall_s,
                    "finished": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                }
                if out.ok:
                    rec = dict(base, result=out.value)
                    store.save(keys[i], rec)
                    records[i] = store.load(keys[i])
                    report.ran.append(i)
                else:
                    store.save_failure(
                        keys[i], dict(base, error=out.error, traceback=out.traceback)
                    )
                    report.failed.append(i)
                    report.errors[i] = out.error
                done += 1
                if progress is not None:
                    progress(done, len(params), out.error if not out.ok else "ok")
    finally:
        if entered:
            executor.__exit__(None, None, None)
    # duplicates inside one sweep share the record of their first occurrence
    for i, k in enumerate(keys):
        if records[i] is None and k in seen and records[seen[k]] is not None:
            records[i] = records[seen[k]]
        if records[i] is not None:
            report.results[i] = records[i].get("result")
    return report
