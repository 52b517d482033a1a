"""FE cost of the a0 = 20 run (two annuli, issue 11): level 2 to t = 15 (k t / a_cr^2).

    python benchmarks/fem_a0_20.py [--a0 20] [--t-end 15] [--level 2]
                                   [--meshes surface tensor] [--baseline REV]
                                   [--scheme bdf2|bdf3|backward_euler] [--repeat N]

Runs ``fem_reference.solve`` on each mesh kind (``fem_reference.model.MESH``), each run in
its own child process (one BLAS thread), and prints unknowns, steps, wall and CPU seconds
and the per-part CPU breakdown from the run's own counters (``stats["cpu_*_s"]``: sparse
back-substitutions, the per-coefficient responses, the per-step history product, the
active-set solves, the condition estimates).  With ``--baseline REV`` the same cases are
also run on the package as committed at git revision ``REV`` (extracted with
``git archive`` into a temporary folder), interleaved with the current runs, and the
new/old ratios of wall and CPU seconds are printed with the largest differences of a(t),
T(0, t) and the region edges between the two.  The machine is shared: the load average is
printed before and after; compare the CPU seconds and the ratios within one run.  With
``--repeat N`` every case runs N times, the code versions interleaved in each round, and
the medians and minima of the CPU seconds are printed with the ratio of the medians: on
this 2-core machine one pair's ratio spread from 0.82 to 0.99 for the same two commits
(docs/fem-mesh.md, "Assembly by contraction"), so a single pair says little about a
change of a few percent.  Measures only; nothing is asserted.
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

from comparison.commands.argtypes import int_in
from fem_reference.heat import TIME_SCHEMES

ROOT = Path(__file__).resolve().parents[1]
PARTS = ("back_substitution", "responses", "history_product", "contact_solve", "condition")


def _child(args) -> None:
    """One run in this process: results to ``args.out`` (.npz) and stats to .json."""
    import fem_reference as fr
    from comparison.mapping import parameters_for_a0
    from fem_reference import model

    model.MESH = args.mesh
    prm = fr.Parameters(**parameters_for_a0(args.a0))
    c0, w0 = time.process_time(), time.perf_counter()
    # without --scheme each revision runs its own default scheme (a --baseline compares defaults)
    scheme = {} if args.scheme is None else {"scheme": args.scheme}
    res = fr.solve(
        prm, args.t_end * prm.time_scale, level=args.level, temperature_radii=(0.0,), **scheme
    )
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    flat = [x for reg in res.regions for iv in reg for x in iv]
    shapes = [len(reg) for reg in res.regions]
    np.savez(args.out, t=res.t, a=res.a, T0=res.temperature[0.0], flat=flat, shapes=shapes)
    st = {k: v.item() if isinstance(v, np.generic) else v for k, v in res.stats.items()}
    st = {k: v for k, v in st.items() if isinstance(v, (int, float, str))}
    st.update(cpu_outer_s=cpu, wall_outer_s=wall, a_cr=prm.a_cr, module=fr.__file__)
    Path(args.out).with_suffix(".json").write_text(json.dumps(st, default=float))


def _run(src: Path, mesh: str, args, out: Path) -> dict:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", PYTHONPATH=str(src))
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", "--mesh", mesh, "--out"]
    cmd += [str(out), "--a0", str(args.a0), "--t-end", str(args.t_end), "--level"]
    cmd += [str(args.level)] + ([] if args.scheme is None else ["--scheme", args.scheme])
    subprocess.run(cmd, check=True, env=env, cwd=src)
    return json.loads(out.with_suffix(".json").read_text())


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def _row(tag: str, mesh: str, st: dict) -> str:
    parts = " ".join(
        f"{st[f'cpu_{p}_s']:7.1f}" if f"cpu_{p}_s" in st else f"{'-':>7s}" for p in PARTS
    )
    return (
        f"{tag:8s} {mesh:8s} {st['unknowns']:9d} {st['contact_nodes']:5d} {st['steps']:6d} "
        f"{st['wall_outer_s']:7.1f} {st['cpu_outer_s']:7.1f} {parts}"
    )


def _differences(new: Path, old: Path) -> str:
    a, b = np.load(new), np.load(old)
    acr = json.loads(new.with_suffix(".json").read_text())["a_cr"]
    if not np.array_equal(a["t"], b["t"]):  # different steps: compare on the shared levels
        t, ia, ib = np.intersect1d(np.round(a["t"], 12), np.round(b["t"], 12), True, True)
        da = np.abs(a["a"][ia] - b["a"][ib]).max() / acr
        dT = np.abs(a["T0"][ia] - b["T0"][ib]).max() / np.abs(b["T0"]).max()
        return (
            f"on the {t.size} shared time levels: max |a_new - a_old| = {da:.2e} a_cr, "
            f"max |T0_new - T0_old| / max T0 = {dT:.2e} (edges not compared: other steps)"
        )
    da = np.abs(a["a"] - b["a"]).max() / acr
    dT = np.abs(a["T0"] - b["T0"]).max() / np.abs(b["T0"]).max()
    same = np.array_equal(a["shapes"], b["shapes"])
    dr = np.abs(a["flat"] - b["flat"]).max() / acr if same else float("nan")
    return (
        f"max |a_new - a_old| = {da:.2e} a_cr, max |T0_new - T0_old| / max T0 = {dT:.2e}, "
        f"region shapes {'equal' if same else 'DIFFER'}, max edge difference {dr:.2e} a_cr"
    )


def _summary(cpu: dict, meshes: list[str], baseline: bool) -> None:
    """Median and minimum CPU seconds per case over the rounds, and new/old of the medians."""
    for mesh in meshes:
        parts = []
        for tag in ("new", "old") if baseline else ("new",):
            v = cpu[tag, mesh]
            parts.append(f"{tag} median {np.median(v):.1f} s, min {min(v):.1f} s")
        line = f"{mesh} over {len(cpu['new', mesh])} rounds: " + "; ".join(parts)
        if baseline:
            ratio = np.median(cpu["new", mesh]) / np.median(cpu["old", mesh])
            line += f"; new/old of the medians {ratio:.3f}"
        print(line)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--a0", type=float, default=20.0)
    ap.add_argument("--t-end", type=float, default=15.0)
    ap.add_argument("--level", type=int, default=2)
    ap.add_argument("--scheme", choices=sorted(TIME_SCHEMES), help="default: the solver's")
    ap.add_argument("--meshes", nargs="+", default=["surface", "tensor"])
    ap.add_argument("--baseline", help="git revision to compare against (e.g. HEAD~3)")
    ap.add_argument(
        "--repeat", type=int_in(1), default=1, help="rounds of interleaved runs (default 1)"
    )
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--mesh", help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        _child(args)
        return
    with tempfile.TemporaryDirectory(prefix="fem_a0_20_") as tmp:
        tmp = Path(tmp)
        srcs = {"new": ROOT}
        if args.baseline:
            old = tmp / "old"
            old.mkdir()
            archive = subprocess.run(
                ["git", "archive", args.baseline], cwd=ROOT, check=True, capture_output=True
            ).stdout
            subprocess.run(["tar", "-x", "-C", str(old)], input=archive, check=True)
            srcs["old"] = old
        print(f"a0 = {args.a0:g}, level {args.level}, t_end = {args.t_end:g}; one BLAS thread")
        print(f"load average at start: {_load()}")
        print(
            f"{'code':8s} {'mesh':8s} {'unknowns':>9s} {'cand':>5s} {'steps':>6s} {'wall s':>7s} "
            f"{'CPU s':>7s} " + " ".join(f"{p[:7]:>7s}" for p in PARTS)
        )
        stats, cpu = {}, {}
        for _ in range(args.repeat):
            for mesh in args.meshes:
                for tag, src in srcs.items():
                    stats[tag, mesh] = _run(src, mesh, args, tmp / f"{tag}_{mesh}.npz")
                    cpu.setdefault((tag, mesh), []).append(stats[tag, mesh]["cpu_outer_s"])
                    print(_row(tag, mesh, stats[tag, mesh]), flush=True)
        print(f"load average at end: {_load()}")
        print("CPU parts: sparse back-substitutions (all), per-coefficient responses (their")
        print("back-substitutions included), per-step history product, active-set solves,")
        print("contact condition estimates")
        if args.repeat > 1:
            _summary(cpu, args.meshes, "old" in srcs)
        if args.baseline:
            for mesh in args.meshes:
                n, o = stats["new", mesh], stats["old", mesh]
                print(
                    f"{mesh}: new/old wall {n['wall_outer_s'] / o['wall_outer_s']:.3f}, "
                    f"CPU {n['cpu_outer_s'] / o['cpu_outer_s']:.3f}; "
                    + _differences(tmp / f"new_{mesh}.npz", tmp / f"old_{mesh}.npz")
                )


if __name__ == "__main__":
    main()
