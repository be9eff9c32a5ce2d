"""Run granpde's benchmark report: ``python benchmarks/run.py [--quick] [--out DIR]``.

A thin wrapper around :func:`granpde.bench.run` (the same as ``granpde bench``).
"""

import argparse
from pathlib import Path

from granpde.bench import run

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the quick configuration")
    parser.add_argument("--out", type=Path, default=None,
                        help="output folder (default benchmarks/results, with --quick "
                        "benchmarks/results-quick)")
    parser.add_argument("--suite", action=argparse.BooleanOptionalAction, default=None,
                        help="run the hard-case suite (default: only in the full report)")
    args = parser.parse_args()
    out = args.out or Path(__file__).parent / ("results-quick" if args.quick else "results")
    for kind, path in run(quick=args.quick, out_dir=out, suite=args.suite).items():
        print(f"wrote {path} ({kind})")
