"""Regime map of the contact topology over a0 (prints the tables; never asserts a time).

    python benchmarks/regime_map.py [--out DIR] [--points N] [--a0-min X] [--a0-max Y]
                                    [--t-max T] [--no-fem] [--refine N] [--jobs N|--serial]

Same as ``crosscheck map`` (which prints the thresholds, the FE spot-checks and the wall
time), then the event table of every a0 (``DIR/events.md``). Each pool worker uses one
BLAS thread by itself (``comparison.executor.init_worker``, docs/threads.md).
"""

import sys
from pathlib import Path

from comparison.cli import build_parser, main

if __name__ == "__main__":
    argv = ["map", *sys.argv[1:]]
    out = Path(build_parser().parse_args(argv).out)  # bad options exit 2 here
    code = main(argv)
    if (out / "events.md").is_file():
        print((out / "events.md").read_text(encoding="utf-8"))
    sys.exit(code)
