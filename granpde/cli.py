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


#: delay before an interrupt swallowed by a callback from C is delivered again [s]
REDELIVER_DELAY = 0.05


@contextlib.contextmanager
def _signals_as_exceptions():
    """SIGTERM raises :class:`Terminated` (main thread only); an interrupt that lands in a
    callback from C (numba's compiler calls Python back through ctypes), where Python would
    print it and carry on, is delivered again once the callback has returned. Both are
    restored afterwards."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    timers: list[threading.Timer] = []
    main = threading.main_thread().ident

    def handler(signum, frame):
        raise Terminated

    def unraisable(info):
        if isinstance(info.exc_value, KeyboardInterrupt | Terminated):
            sig = signal.SIGINT if isinstance(info.exc_value, KeyboardInterrupt) else \
                signal.SIGTERM
            timer = threading.Timer(REDELIVER_DELAY, signal.pthread_kill, (main, sig))
            timer.daemon = True
            timers.append(timer)
            timer.start()
        else:
            hook(info)

    previous, hook = signal.signal(signal.SIGTERM, handler), sys.unraisablehook
    sys.unraisablehook = unraisable
    try:
        yield
    finally:
        for timer in timers:
            timer.cancel()
        sys.unraisablehook = hook
        signal.signal(signal.SIGTERM, previous)


def main(argv: list[str] | None = None) -> int:
    try:
        with _signals_as_exceptions():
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
