"""Wall time with and without the BLAS thread control (measures and prints; docs/threads.md).

    python benchmarks/threads.py [--repeats N] [--level L] [--skip-fem] [--skip-converge]
                                 [--skip-bie] [--out DIR]

(a) The default FE run (``fem_reference.solve`` through ``comparison.adapters.run_fem``:
    a0 = 5, t_end = 3, the default level) with the control ("on": the software's choice,
    one BLAS thread) and without it ("off": ``threads=0``, BLAS's own default of one thread
    per core), on the machine as it is ("quiet": no load of ours) and with two CPU-bound
    busy-loop processes started here ("loaded").
(b) A two-job ``crosscheck converge`` of the FE alone, ``--quick`` ladders on a short scene
    written here (the ``quick`` scene cut to t_end = 0.5: its level ladder still reaches
    level 3, whose setup dominates; the 21-minute ``paper-a0-5`` study is too long to
    repeat): "on" as shipped (pool workers at one thread), "off" with the worker
    initializer disabled and ``CROSSCHECK_THREADS=0`` (each worker at BLAS's default).
(c) The default BIE run (``bie_solver.solve(5, 3)``, fast scheme, and the paper scheme),
    on and off as in (a), no load of ours.

Every measurement is a fresh Python process whose environment has the thread variables
(``OPENBLAS_NUM_THREADS``, ``OMP_NUM_THREADS``, ``MKL_NUM_THREADS``,
``CROSSCHECK_THREADS``) removed, so "off" is what a user got before this control. "on"
and "off" alternate, and each line gives the 1-minute load average before and after, so
that ambient load from other processes is visible. Timings are printed as ratios
off / on within one condition of one run; nothing is asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "CROSSCHECK_THREADS")
#: the quick scene cut to t_end = 0.5 (the converge case of (b))
SCENE = """[scene]
name = "threads-bench"
description = "benchmarks/threads.py: a0 = 5 to t = 0.5, the quick scene's short FE ladders"

[physics]
a0 = 5.0

[time]
t_end = 0.5

[solvers]
bie = { method = "fast", dt = 0.01 }
fem = { level = 1, dt = 0.01 }
hertz_shape = true

[outputs]
radius = true
pressure_times = [0.25, 0.5]
temperature_radii = [0.0]
vtk = false
report = true
"""
BUSY = "while True:\n    pass\n"


def load1() -> float:
    """1-minute load average."""
    return os.getloadavg()[0]


def _clean_env() -> dict:
    env = {k: v for k, v in os.environ.items() if k not in THREAD_VARS}
    root = str(Path(__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
    return env


# ----------------------------------------------------------------- child measurements
def _child_fem(mode: str, level: int) -> dict:
    from threadpoolctl import threadpool_info

    from comparison.adapters import run_fem

    seen: set[int] = set()

    def progress(*_):
        seen.update(i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas")

    t0 = time.perf_counter()
    run = run_fem(
        3.0, a0=5.0, level=level, progress=progress, **({"threads": 0} if mode == "off" else {})
    )
    st = run.result.stats
    return {
        "wall_s": time.perf_counter() - t0,
        "setup_s": st["wall_setup_s"],
        "precompute_s": st["wall_precompute_s"],
        "steps_s": st["wall_steps_s"],
        "blas_threads_seen": sorted(seen),
        "a": [float(x) for x in run.data["a"]],
    }


def _child_bie(mode: str, method: str) -> dict:
    import bie_solver

    t0 = time.perf_counter()
    res = bie_solver.solve(5.0, 3.0, method=method, threads=0 if mode == "off" else None)
    return {"wall_s": time.perf_counter() - t0, "a": [float(x) for x in res.a]}


def _no_worker_control() -> None:
    """Stand-in for ``comparison.executor.init_worker`` in the "off" converge."""


def _child_converge(mode: str, scene: str, out: str) -> dict:
    import comparison.executor
    from comparison.cli import main

    if mode == "off":
        os.environ["CROSSCHECK_THREADS"] = "0"  # solves leave BLAS at its default
        comparison.executor.init_worker = _no_worker_control
    argv = ["converge", scene, "--quick", "--solvers", "fem", "--jobs", "2", "--no-plots"]
    t0 = time.perf_counter()
    code = main([*argv, "--out", out])
    return {"wall_s": time.perf_counter() - t0, "exit": code}


# ----------------------------------------------------------------- parent
def _measure(args: list[str]) -> dict:
    """One child measurement with a clean thread environment; load before and after."""
    before = load1()
    proc = subprocess.run(
        [sys.executable, __file__, "--child", *args],
        env=_clean_env(),
        capture_output=True,
        text=True,
        check=False,
    )
    if proc.returncode != 0:
        raise RuntimeError(f"child {args} failed:\n{proc.stderr[-2000:]}")
    res = json.loads(proc.stdout.strip().splitlines()[-1])
    res["load_before"], res["load_after"] = before, load1()
    return res


def _busy(n: int) -> list[subprocess.Popen]:
    return [subprocess.Popen([sys.executable, "-c", BUSY]) for _ in range(n)]


def _stop(procs: list[subprocess.Popen]) -> None:
    for p in procs:
        p.kill()
        p.wait()


def _line(cond: str, mode: str, r: dict, extra: str = "") -> str:
    return (
        f"  {cond:6s} {mode:3s} wall {r['wall_s']:7.1f} s  load {r['load_before']:5.2f} -> "
        f"{r['load_after']:5.2f}{extra}"
    )


def bench_fem(repeats: int, level: int) -> None:
    print(f"(a) default FE run: a0 = 5, t_end = 3, level {level}; {repeats} x (on, off)")
    for cond, n_busy in (("quiet", 0), ("loaded", 2)):
        busy = _busy(n_busy)
        try:
            time.sleep(2.0 if busy else 0.0)  # let the busy loops take their cores
            runs = {"on": [], "off": []}
            for _ in range(repeats):
                for mode in ("on", "off"):
                    r = _measure(["fem", mode, str(level)])
                    runs[mode].append(r)
                    extra = (
                        f"  (setup {r['setup_s']:.1f}, precompute {r['precompute_s']:.1f}, "
                        f"steps {r['steps_s']:.1f} s; BLAS threads seen {r['blas_threads_seen']})"
                    )
                    print(_line(cond, mode, r, extra), flush=True)
        finally:
            _stop(busy)
        on = np.median([r["wall_s"] for r in runs["on"]])
        off = np.median([r["wall_s"] for r in runs["off"]])
        a_on, a_off = np.array(runs["on"][0]["a"]), np.array(runs["off"][0]["a"])
        da = float(np.max(np.abs(a_off - a_on) / np.abs(a_on)))
        print(
            f"  {cond}: off / on = {off / on:.2f} (median wall on {on:.1f} s, off {off:.1f} s); "
            f"max relative difference of a(t) off vs on {da:.1e}",
            flush=True,
        )


def bench_converge(repeats: int, out: Path) -> None:
    scene = out / "threads-bench.toml"
    scene.write_text(SCENE)
    print(
        "(b) crosscheck converge threads-bench --quick --solvers fem --jobs 2 "
        f"(quick scene to t_end = 0.5, 8 FE runs, levels 0..3); {repeats} x (on, off)"
    )
    walls = {"on": [], "off": []}
    for k in range(repeats):
        for mode in ("on", "off"):
            r = _measure(["converge", mode, str(scene), str(out / f"converge-{mode}-{k}")])
            walls[mode].append(r["wall_s"])
            print(_line("2 jobs", mode, r, f"  exit {r['exit']}"), flush=True)
    on, off = np.median(walls["on"]), np.median(walls["off"])
    print(f"  2 jobs: off / on = {off / on:.2f} (median wall on {on:.1f} s, off {off:.1f} s)")


def bench_bie(repeats: int) -> None:
    print(f"(c) default BIE run: a0 = 5, t_end = 3; {repeats} x (on, off)")
    for method in ("fast", "paper"):
        runs = {"on": [], "off": []}
        for _ in range(repeats):
            for mode in ("on", "off"):
                r = _measure(["bie", mode, method])
                runs[mode].append(r)
                print(_line(method, mode, r), flush=True)
        on = np.median([r["wall_s"] for r in runs["on"]])
        off = np.median([r["wall_s"] for r in runs["off"]])
        a_on, a_off = np.array(runs["on"][0]["a"]), np.array(runs["off"][0]["a"])
        da = float(np.max(np.abs(a_off - a_on) / np.abs(a_on)))
        print(
            f"  {method}: off / on = {off / on:.2f} (median wall on {on:.2f} s, off {off:.2f} s);"
            f" max relative difference of a(t) off vs on {da:.1e}",
            flush=True,
        )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=1, help="(on, off) pairs per condition")
    ap.add_argument("--level", type=int, default=2, help="FE level of (a) (default 2)")
    ap.add_argument("--skip-fem", action="store_true", help="skip (a)")
    ap.add_argument("--skip-converge", action="store_true", help="skip (b)")
    ap.add_argument("--skip-bie", action="store_true", help="skip (c)")
    ap.add_argument("--out", default=None, help="folder for the converge stores (default: temp)")
    ap.add_argument("--child", nargs="+", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        kind, mode, *rest = args.child
        if kind == "fem":
            res = _child_fem(mode, int(rest[0]))
        elif kind == "bie":
            res = _child_bie(mode, rest[0])
        else:
            res = _child_converge(mode, *rest)
        print(json.dumps(res))
        return 0
    print(f"{os.cpu_count()} cores; load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    t0 = time.perf_counter()
    if not args.skip_fem:
        bench_fem(args.repeats, args.level)
    if not args.skip_converge:
        with tempfile.TemporaryDirectory(prefix="threads-bench-") as tmp:
            out = Path(args.out) if args.out else Path(tmp)
            out.mkdir(parents=True, exist_ok=True)
            bench_converge(args.repeats, out)
    if not args.skip_bie:
        bench_bie(max(args.repeats, 2))
    print(f"total {time.perf_counter() - t0:.0f} s; load average now {load1():.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
