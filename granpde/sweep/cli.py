"""``granpde sweep`` and ``granpde map``: registered on the main parser by
:func:`add_sweep_parsers`."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

#: exit status of an interrupted sweep (the shell's for SIGINT)
EXIT_INTERRUPTED = 130


def cmd_sweep(args) -> int:
    from .run import sweep

    try:
        ds = sweep(args.sweep, args.out, resume=args.resume, scheduler=args.scheduler,
                   executor=args.executor, workers=args.workers,
                   progress=not args.no_progress)
    except KeyboardInterrupt:
        print(f"granpde: sweep interrupted; finish it with granpde sweep {args.sweep} "
              f"--out {args.out} --resume", file=sys.stderr)
        return EXIT_INTERRUPTED
    a = ds.attrs
    print(f"{args.out}: {a['solved_points']} solved, {a['failed_points']} failed, "
          f"{a['refused_points']} refused of {ds.status.size} points")
    return 0


def cmd_map(args) -> int:
    from .maps import regime_map

    path = regime_map(args.store, x=args.x, y=args.y, out=args.out, select=dict(args.at))
    print(f"wrote {path}")
    return 0


def _assignment(text: str) -> tuple[str, float | str]:
    key, sep, value = text.partition("=")
    if not sep:
        msg = f"--at takes KEY=VALUE, got {text!r}"
        raise argparse.ArgumentTypeError(msg)
    try:
        return key.strip(), float(value)
    except ValueError:
        return key.strip(), value.strip()


def add_sweep_parsers(sub) -> None:
    """Register ``sweep`` and ``map`` on an argparse subparsers object."""
    sweep = sub.add_parser("sweep", help="run a sweep file into a store (resumable, "
                           "local processes or a Dask cluster)")
    sweep.add_argument("sweep", type=Path, help="TOML sweep file")
    sweep.add_argument("--out", type=Path, required=True, help="the store (a folder)")
    sweep.add_argument("--resume", action="store_true",
                       help="finish the store's sweep, solving only unrecorded points")
    sweep.add_argument("--scheduler", help="Dask scheduler address (tcp://host:8786)")
    sweep.add_argument("--executor", choices=("local", "dask", "serial"),
                       help="override the file's executor")
    sweep.add_argument("--workers", type=int, help="worker processes (default: the cores)")
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar")
    sweep.set_defaults(func=cmd_sweep)
    regime = sub.add_parser("map", help="regime map of a sweep store over two axes (PNG)")
    regime.add_argument("store", type=Path, help="a sweep store")
    regime.add_argument("--x", help="axis key across (default: the chain axis)")
    regime.add_argument("--y", help="axis key up (default: the other axis)")
    regime.add_argument("--at", type=_assignment, action="append", default=[],
                        metavar="KEY=VALUE", help="fix a further axis at its nearest value")
    regime.add_argument("--out", type=Path, help="PNG (default: STORE.png beside the store)")
    regime.set_defaults(func=cmd_map)
