"""Work-precision benchmark (prints; never asserts a time).

    python benchmarks/work_precision.py [--out DIR] [--quick] [--cases a0=5,a0=2] [--profile]

Same as ``crosscheck bench``: BIE paper, BIE fast and FE against the extrapolated BIE fast
reference, ratios at equal error, accuracy targets and scaling exponents.
"""

import sys

from comparison.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
