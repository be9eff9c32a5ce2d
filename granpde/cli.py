"""The ``granpde`` command: solve scene files, compare the model families, benchmark.

:func:`main` runs a command of :mod:`granpde._commands` and turns every way it can end into
an exit status and at most one line on stderr (:data:`~granpde._commands.EXIT_TEXT`): bad
input 2, solver failure 3, Ctrl-C 130, SIGTERM 143, a closed output pipe a quiet 1. The
commands are imported inside that guard, so an interrupt during the imports ends the same
way.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading

EXIT_PIPE = 1
EXIT_BAD_INPUT = 2
EXIT_SOLVER = 3
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143


class Terminated(BaseException):
    """SIGTERM, raised where the program is so that files are cleaned up as on Ctrl-C."""


@contextlib.contextmanager
def _terminate_as_exception():
    """SIGTERM raises :class:`Terminated` (main thread only), restored afterwards."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise Terminated

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv: list[str] | None = None) -> int:
    try:
        with _terminate_as_exception():
            from ._commands import SolverFailure, build_parser

            args = build_parser().parse_args(argv)
            try:
                status = args.func(args)
            except SolverFailure as err:
                print(f"granpde: solver failed: {_one_line(err)}", file=sys.stderr)
                return EXIT_SOLVER
            sys.stdout.flush()
            return status
    except BrokenPipeError:
        # the reader went away (| head): quiet exit; stdout to devnull so that the
        # interpreter's final flush does not fail again (Python's signal documentation)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_PIPE
    except KeyboardInterrupt:
        print("granpde: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Terminated:
        print("granpde: terminated", file=sys.stderr)
        return EXIT_TERMINATED
    except (ValueError, OSError) as err:
        print(f"granpde: {_one_line(err)}", file=sys.stderr)
        return EXIT_BAD_INPUT


def _one_line(err: Exception) -> str:
    return " ".join(str(err).split())


if __name__ == "__main__":
    sys.exit(main())
