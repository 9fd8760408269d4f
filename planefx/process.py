"""The command line's process: every way out of a command ends in an exit code that says what
happened, and a standard stream that cannot be written fails nothing.

:func:`run_command` runs one command (``planefx render``, ``reference``, ``bench``,
``batch``, ``edit``, every one alike):

- Ctrl-C (a ``KeyboardInterrupt``, also one a plugin raises) is exit 130 and one line;
- a ``SystemExit`` reaching the command's top (no planefx code raises one; a plugin's
  ``sys.exit`` is stopped at its boundary, so this is code run behind the chain's back, a
  trace hook say) is exit 1 and one line;
- ``os._exit``, ``os.abort`` and ``os.exec*`` (``posix``'s too) called outside a contained
  plugin call while the command runs, from a thread a plugin started for instance, are one
  line and exit 1 (:func:`passes.containment.guard_process`); after the command returned,
  they end the process with the command's own exit code;
- the interpreter exiting while the command runs (an ``atexit`` check) is one line and
  exit 1;
- an exception in another thread, or one Python cannot raise (in a ``__del__``, a weakref
  callback), is one line (``threading.excepthook``, ``sys.unraisablehook``), not a traceback.

Writes to stdout and stderr go through :class:`LenientStream`: a stream that fails (closed
by a plugin, a closed pipe) is pointed at /dev/null and the text dropped, so the exit code is
the command's, never a write error of a progress line. What cannot be caught: native exits
(``ctypes`` calling libc), signals that kill (SIGKILL, SIGSEGV in a driver), ``os.fork``.
"""
from __future__ import annotations

import atexit
import os
import sys
import threading
from typing import Callable

from planefx.passes.containment import guard_process, hard_exit, reopen_std_fds
from planefx.passes.failures import describe

__all__ = ["EXIT_INTERRUPTED", "LenientStream", "run_command"]

EXIT_FAILED = 1
EXIT_INTERRUPTED = 130

_running = False  # a command is running (its outputs may not be written yet)
_result: int | None = None  # the exit code of the last command that returned
_say: Callable[[str], None] = print


class LenientStream:
    """A text stream whose ``write`` and ``flush`` never raise: once the stream fails
    (EBADF, EPIPE, closed), its descriptor is pointed at /dev/null (so the interpreter's
    own flush at exit fails on nothing either) and later text is dropped."""

    def __init__(self, stream):
        self.stream = stream
        self.lost = False

    def write(self, text: str) -> int:
        if not self.lost:
            try:
                return self.stream.write(text)
            except (OSError, ValueError):
                self._lose()
        return len(text)

    def flush(self) -> None:
        if not self.lost:
            try:
                self.stream.flush()
            except (OSError, ValueError):
                self._lose()

    def _lose(self) -> None:
        self.lost = True
        try:
            fd = self.stream.fileno()
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, fd)
            os.close(null)
        except (OSError, ValueError, AttributeError):  # not a descriptor's (a StringIO)
            pass

    def __getattr__(self, name):
        return getattr(self.stream, name)


def _outside_exit(call: str) -> None:
    """The guard's hook: ``call`` (``os._exit(0)``) is about to end the process from code
    outside any contained plugin call."""
    if _running:
        _say(f"{call} from thread {threading.current_thread().name!r}, outside any plugin "
             f"call, ended the command before it finished (exit 1; outputs not yet written "
             f"are not written)")
        sys.stderr.flush()
        hard_exit(EXIT_FAILED)
    if _result is not None:
        hard_exit(_result)


def _at_exit() -> None:
    if _running:
        _say("the interpreter exited before the command finished (exit 1; outputs not yet "
             "written are not written)")
        sys.stderr.flush()
        hard_exit(EXIT_FAILED)


def _thread_failed(args) -> None:
    if args.exc_type is SystemExit:
        return
    name = args.thread.name if args.thread is not None else "?"
    _say(f"thread {name!r} failed: {describe(args.exc_value)[:300]}")


def _unraisable(args) -> None:
    where = f" in {args.object!r}"[:120] if args.object is not None else ""
    _say(f"ignored: {describe(args.exc_value)[:300]}{where}")


_armed = False


def _arm(say: Callable[[str], None]) -> None:
    global _armed, _say
    _say = say
    guard_process(_outside_exit)
    threading.excepthook = _thread_failed
    sys.unraisablehook = _unraisable
    if not _armed:
        atexit.register(_at_exit)
        _armed = True


def run_command(fn: Callable[[], int], say: Callable[[str], None]) -> int:
    """``fn()``'s exit code, with the process guarded as the module says; ``say(line)``
    prints one line on stderr."""
    global _running, _result
    reopen_std_fds()  # started with a stream closed: no later file takes its number
    saved = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = (None if s is None else LenientStream(s) for s in saved)
    _arm(say)
    _running, code = True, EXIT_FAILED
    try:
        code = fn()
    except KeyboardInterrupt:
        say("interrupted (Ctrl-C); outputs not yet written are not written")
        code = EXIT_INTERRUPTED
    except SystemExit as e:
        say(f"failed: SystemExit({e.code!r}) raised outside a plugin's contained call "
            f"(exit 1)")
        code = EXIT_FAILED
    finally:
        _running, _result = False, code
        for s in (sys.stdout, sys.stderr):
            if s is not None:
                s.flush()
        sys.stdout, sys.stderr = saved
    return code
