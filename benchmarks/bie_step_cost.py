"""Cost of a fast-scheme step on a K-interval region against a disk step of equal size.

Runs a0 = 20 (disk, disk + ring, two annuli, annulus) at the default step and basis and
reads the CPU time per step of each topology from ``stats["topology_cpu_s"]`` (the
process's CPU time: on a shared machine the wall time of runs made one after the other
varies with the load, the CPU time much less; the wall ratio is printed beside it); then
runs the same a0 and step on the disk phase alone (t <= 6, before the ring separates)
with a basis of as many unknowns as each topology has (the disk basis takes up to
``bie_solver.fast.MAX_M`` = 80 functions), and prints the ratio.  One process, one run
after the other: the ratios come from one run of this script.

    python benchmarks/bie_step_cost.py [--a0 20] [--t-end 15]
"""

from __future__ import annotations

import argparse
import sys

import bie_solver
from bie_solver.fast import MAX_M, default_rings


def unknowns(topology: str, M: int) -> int:
    """Coefficients of a topology's blocks (disk M, every other interval 2M)."""
    if topology == "disk":
        return M
    if topology.startswith("disk+"):
        k = int(topology.split("+")[1].split()[0])
        return M + 2 * M * k
    k = 1 if topology == "annulus" else int(topology.split()[0])
    return 2 * M * k


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--a0", type=float, default=20.0)
    ap.add_argument("--t-end", type=float, default=15.0)
    args = ap.parse_args(argv)
    M = default_rings(args.a0)
    res = bie_solver.solve(args.a0, args.t_end)
    st = res.stats
    print(
        f"a0 = {args.a0:g} to t = {args.t_end:g}: {st['steps']} steps, wall "
        f"{st['wall_s']:.1f} s, CPU {sum(st['topology_cpu_s'].values()):.1f} s, basis {M}"
    )
    print(
        f"{'topology':>14} {'steps':>6} {'unknowns':>9} {'cpu s/st':>8} {'disk cpu':>12} "
        f"{'ratio':>6} {'wall':>6}"
    )
    disk_cost: dict[int, float] = {}
    for topo, n in st["topology_steps"].items():
        per = st["topology_cpu_s"][topo] / n
        per_w = st["topology_wall_s"][topo] / n
        N = unknowns(topo, M)
        Md = min(MAX_M, N)
        if Md not in disk_cost:
            ref = bie_solver.solve(args.a0, 6.0, rings=Md).stats
            nd = ref["topology_steps"]["disk"]
            disk_cost[Md] = (
                ref["topology_cpu_s"]["disk"] / nd,
                ref["topology_wall_s"]["disk"] / nd,
            )
        dc, dw = disk_cost[Md]
        print(
            f"{topo:>14} {n:6d} {N:9d} {per:8.4f} {dc:12.4f} {per / dc:6.2f} {per_w / dw:6.2f}"
            f"   (disk with {Md} functions)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
