"""Run dossier cases in parallel through the executor, storing each result once.

Every case is one run of :func:`comparison.sweep.run_sweep` (one sweep for all cases, so
they share one executor): the record ``<dossier>/store/runs/<key>.json`` is written when
the case finishes, and a rerun of the dossier loads it instead of running the case again.
The key holds the case's name, the dossier folder and the code the case depends on (the
solver packages and :attr:`Case.code`), so editing a solver or a case reruns what it
touches and nothing else. A scene case whose folder was removed is run again.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from pathlib import Path

from comparison.sweep import SOLVER_PACKAGES, Store, code_version, run_key, run_sweep
from comparison.verify.case import Case, CaseRun
from comparison.verify.catalogue import all_cases

__all__ = ["TASK", "case_code", "code_files", "run_cases"]

#: task name in the store keys
TASK = "verify:case"
_SOURCE_ROOT = Path(__file__).resolve().parents[2]


def code_files(patterns: tuple[str, ...], root: Path | None = None) -> list[Path]:
    """The files ``patterns`` name, in order: a pattern adds its matches, a pattern
    starting with ``!`` removes them (``("comparison/**/*.py", "!comparison/verify/*")``)."""
    root = _SOURCE_ROOT if root is None else root
    files: set[Path] = set()
    for pat in patterns:
        drop = pat.startswith("!")
        hits = {
            p for p in root.glob(pat.lstrip("!")) if p.is_file() and "__pycache__" not in p.parts
        }
        files = files - hits if drop else files | hits
    return sorted(files)


@functools.cache
def case_code(patterns: tuple[str, ...]) -> str:
    """Code version of a case: the solver packages plus the files ``patterns`` name."""
    return code_version(SOLVER_PACKAGES, extra_files=code_files(patterns))


def _spec(case: Case, root: Path) -> dict:
    return {"case": case.key, "root": str(root), "code": case_code(case.code)}


def run_spec(spec: dict) -> dict:
    """Worker side: run the case ``spec["case"]`` (looked up in the catalogue)."""
    case = {c.key: c for c in all_cases()}[spec["case"]]
    return case.run(Path(spec["root"]))


def _forget_missing_scene_runs(store: Store, cases: Sequence[Case], specs: list, code: str):
    """A scene's stored record is only good while its folder holds its results."""
    for case, spec in zip(cases, specs):
        rec = store.load(run_key(TASK, spec, code))
        if rec is None or case.group != "scene":
            continue
        folder = Path(spec["root"]) / rec["result"]["scene"]["folder"]
        if not (folder / "results.json").is_file():
            store.path(run_key(TASK, spec, code)).unlink(missing_ok=True)


def run_cases(
    cases: Sequence[Case],
    root: Path,
    executor=None,
    progress: Callable[[int, int, str], None] | None = None,
) -> list[CaseRun]:
    """Run (or load) ``cases`` for the dossier in ``root``; the longest are started first.

    Returns
    -------
    list of CaseRun
        In the order of ``cases``.
    """
    root = Path(root).resolve()
    store = Store(root / "store")
    order = sorted(range(len(cases)), key=lambda i: -cases[i].cost_s)
    ordered = [cases[i] for i in order]
    specs = [_spec(c, root) for c in ordered]
    code = code_version(())  # the package version; each spec holds its own code hash
    _forget_missing_scene_runs(store, ordered, specs, code)
    keys = {run_key(TASK, spec, code): c.key for c, spec in zip(ordered, specs)}
    announced = {k for k in keys if store.path(k).is_file()}

    def named(done: int, total: int, msg: str) -> None:
        # the sweep says how many are done, not which: name the records that appeared
        new = [keys[k] for k in keys if k not in announced and store.path(k).is_file()]
        announced.update(k for k in keys if store.path(k).is_file())
        progress(done, total, ", ".join(new) + ("" if msg == "ok" else f" failed: {msg}"))

    rep = run_sweep(
        run_spec,
        specs,
        store,
        executor,
        code=code,
        task=TASK,
        progress=None if progress is None else named,
    )
    runs: list[CaseRun | None] = [None] * len(cases)
    for j, i in enumerate(order):
        rec = rep.records[j]
        runs[i] = CaseRun(
            case=cases[i],
            result=rep.results[j],
            error=rep.errors.get(j, ""),
            wall_s=None if rec is None else rec.get("wall_s"),
            reused=j in rep.skipped,
        )
    return runs
