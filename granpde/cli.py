"""The ``granpde`` command: solve scene files, compare the model families, benchmark.

:func:`main` runs a command of :mod:`granpde._commands` and turns every way it can end into
an exit status and at most one line on stderr (:data:`~granpde._commands.EXIT_TEXT`): bad
input 2, solver failure 3, Ctrl-C 130, SIGTERM 143, a closed output pipe a quiet 1. The
commands are imported inside that guard, so an interrupt during the imports ends the same
way.
"""

from __future__ import annotations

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


class _SignalGuard:
    """SIGTERM raises :class:`Terminated` (main thread only). An interrupt that lands in a
    callback from C (numba's compiler calls Python back through ctypes) is printed and
    swallowed there by Python, and may leave the caller broken: the guard records it
    (``pending``) and delivers it again once the callback has returned, so the run ends
    as interrupted whatever the caller raises next. Both are restored on exit."""

    def __init__(self):
        self.pending: type[BaseException] | None = None
        self._timers: list[threading.Timer] = []
        self._active = threading.current_thread() is threading.main_thread()

    def __enter__(self):
        if self._active:
            self._previous = signal.signal(signal.SIGTERM, self._terminate)
            self._hook, sys.unraisablehook = sys.unraisablehook, self._unraisable
        return self

    def __exit__(self, *exc):
        if self._active:
            for timer in self._timers:
                timer.cancel()
            sys.unraisablehook = self._hook
            signal.signal(signal.SIGTERM, self._previous)
        return False

    @staticmethod
    def _terminate(signum, frame):
        raise Terminated

    def _unraisable(self, info):
        if not isinstance(info.exc_value, KeyboardInterrupt | Terminated):
            self._hook(info)
            return
        self.pending = type(info.exc_value)
        sig = signal.SIGINT if self.pending is KeyboardInterrupt else signal.SIGTERM
        timer = threading.Timer(REDELIVER_DELAY, signal.pthread_kill,
                                (threading.main_thread().ident, sig))
        timer.daemon = True
        self._timers.append(timer)
        timer.start()


def _stopped(kind: type[BaseException]) -> int:
    if kind is Terminated:
        print("granpde: terminated", file=sys.stderr)
        return EXIT_TERMINATED
    print("granpde: interrupted", file=sys.stderr)
    return EXIT_INTERRUPTED


def main(argv: list[str] | None = None) -> int:
    guard = _SignalGuard()
    try:
        with guard:
            from ._commands import SolverFailure, build_parser

            args = build_parser().parse_args(argv)
            try:
                status = args.func(args)
            except SolverFailure as err:
                if guard.pending:
                    raise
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
    except (KeyboardInterrupt, Terminated) as err:
        return _stopped(type(err))
    except Exception as err:
        if guard.pending:  # whatever an interrupted callback left broken
            return _stopped(guard.pending)
        if not isinstance(err, ValueError | OSError):
            raise
        print(f"granpde: {_one_line(err)}", file=sys.stderr)
        return EXIT_BAD_INPUT


def _one_line(err: Exception) -> str:
    return " ".join(str(err).split())


if __name__ == "__main__":
    sys.exit(main())
