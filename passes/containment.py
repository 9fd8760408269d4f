"""Running plugin code contained: a time budget per call, and a boundary nothing gets through.

:meth:`Containment.call` runs one call into plugin code (its ``setup``, ``draw``,
``release``, ``enabled``, ``skip_reason``, a plugin module's import) and turns whatever goes
wrong into a :class:`PluginFailure` whose ``reason`` is one line for ``--stats`` and the
problems list:

- an exception of any kind, ``SystemExit`` (``sys.exit``, ``exit()``) and other
  ``BaseException`` included (only ``KeyboardInterrupt``, the user's own Ctrl-C, and the
  caller's ``passthrough`` exceptions go through);
- ``os._exit()``, ``os.abort()`` and ``os.exec*()`` (``posix``'s too): while plugin code
  runs in a thread, those raise :class:`PluginExit` there instead of ending the process
  (:func:`guard_exits` installs the guard, which calls the real functions from any other
  code, after the hook of :func:`guard_process`: the command line's one line and exit 1 for
  an exit from a thread a plugin started);
- the process's state: a call that changed the working directory (``os.chdir``), the
  umask, ``sys.stdout``/``sys.stderr`` or (in the main thread) the handlers of SIGINT,
  SIGTERM or SIGALRM gets them put back, and a descriptor 0, 1 or 2 it closed reopened on
  /dev/null (:class:`_ProcessState`);
- a call that overruns its budget: a watchdog thread interrupts it, with a
  :class:`PluginTimeout` raised in the plugin's thread (``PyThreadState_SetAsyncExc``: stops
  Python code, loops included), and in the main thread also with a signal (SIGALRM, when no
  one else handles it), which interrupts a blocking ``time.sleep`` or ``select`` too. A call
  still running ``grace`` seconds after that is *stuck*: ``on_stuck(owner, what)`` is called
  from the watchdog's thread (the editor then abandons its render thread and starts another;
  the command line gives up with a message).

What cannot be contained in-process, and is documented as such (docs/plugins.md): code
stuck in C that holds the GIL (no Python thread runs then, the watchdog included); a blocking
call in a thread other than the main one that ignores asynchronous exceptions (only
``on_stuck`` helps: the thread is left behind); ``os.kill``, signals, crashes in native code;
native exits (``ctypes`` calling libc's ``_exit``), ``os.fork``; threads a plugin starts
(beyond the exit hook); a plugin that bound ``os._exit`` before the guard was installed.
Containment is against mistakes, not a sandbox: a plugin is code the user chose to run.
"""
from __future__ import annotations

import ctypes
import heapq
import itertools
import os
import posix
import signal
import sys
import threading
import time
import traceback
from typing import Callable

from .failures import describe

__all__ = ["Containment", "PluginFailure", "PluginTimeout", "PluginExit", "guard_exits",
           "guard_process", "hard_exit", "overrunning", "reopen_std_fds"]


class PluginTimeout(BaseException):
    """Raised in a plugin's thread when its call overran the time budget."""


class PluginExit(BaseException):
    """Raised instead of ending the process when plugin code calls ``os._exit``,
    ``os.abort`` or ``os.exec*``; ``str(e)`` is the call (``os._exit(0)``)."""


class PluginFailure(Exception):
    """A contained plugin call failed; ``reason`` is one line: ``raised Type: message (at
    file:line)``, ``did not return from draw within 10 s``, ``tried to end the process
    (os._exit(0)) in draw``."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


# --- os._exit / os.abort / os.exec* -------------------------------------------------------------

_inside: dict[int, list] = {}  # thread id -> its contained calls running (the watchdog's)
_ENDINGS = ("_exit", "abort", "execv", "execve")  # every os.exec* ends in execv or execve
_REAL = {name: getattr(posix, name) for name in _ENDINGS if hasattr(posix, name)}
#: ends the process at once, whatever the guard (the command line's deliberate exits)
hard_exit = _REAL["_exit"]
_guard_lock = threading.Lock()
_outside: Callable[[str], None] | None = None  # see guard_process


def _ending(name: str, real: Callable) -> Callable:
    def guarded(*args):
        call = f"os.{name}({args[0]!r})" if name == "_exit" else f"os.{name}()"
        if _inside.get(threading.get_ident()):
            raise PluginExit(call)
        if _outside is not None:
            _outside(call)
        return real(*args)
    guarded.__name__ = guarded.__qualname__ = name
    guarded.__doc__ = f"os.{name}, guarded (passes/containment.py: guard_exits)."
    return guarded


_GUARDED = {name: _ending(name, real) for name, real in _REAL.items()}


def guard_exits() -> None:
    """Make ``os._exit``, ``os.abort`` and ``os.execv``/``os.execve`` (every ``os.exec*``),
    in ``os`` and in ``posix``, raise :class:`PluginExit` while plugin code runs in the
    calling thread (from any other code they do what they always do, see
    :func:`guard_process`). Idempotent; call it before plugin modules are imported, so that
    ``from os import _exit`` binds the guarded function too."""
    with _guard_lock:
        for name, fn in _GUARDED.items():
            for module in (os, posix):
                if getattr(module, name) is not fn:
                    setattr(module, name, fn)


def guard_process(on_outside: Callable[[str], None] | None) -> None:
    """``on_outside(call)`` runs before a guarded ``os._exit``/``abort``/``exec*`` made
    outside any contained call (a thread a plugin started, a finalizer) ends the process;
    it may end the process itself (the command line: one line, exit 1). None: no hook.
    A forked child drops the hook."""
    global _outside
    guard_exits()
    _outside = on_outside


def _drop_hook_in_child() -> None:
    global _outside
    _outside = None


os.register_at_fork(after_in_child=_drop_hook_in_child)


# --- what a call must leave as it found it: the process's state ------------------------------

#: signals whose handlers a plugin must not keep changed (Ctrl-C, the watchdog's, SIGTERM)
_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGALRM)


class _ProcessState:
    """What a plugin call must leave as it found it, taken before the call: the working
    directory, the umask (the outputs' mode), ``sys.stdout``/``sys.stderr``, and in the main
    thread the handlers of :data:`_SIGNALS`. :meth:`restore` puts back what changed, and
    reopens descriptors 0, 1 and 2 on /dev/null when the call closed them (so a later write
    fails on nothing, and no file opened later takes their number)."""

    __slots__ = ("cwd", "umask", "streams", "handlers")

    def __init__(self):
        try:
            self.cwd = os.getcwd()
        except OSError:  # the directory is gone: nothing to return to
            self.cwd = None
        self.umask = os.umask(0o022)
        os.umask(self.umask)
        self.streams = (sys.stdout, sys.stderr)
        main = threading.current_thread() is threading.main_thread()
        self.handlers = {s: signal.getsignal(s) for s in _SIGNALS} if main else {}

    def restore(self) -> None:
        if self.cwd is not None:
            try:
                if os.getcwd() != self.cwd:
                    os.chdir(self.cwd)
            except OSError:
                pass
        os.umask(self.umask)
        if (sys.stdout, sys.stderr) != self.streams:
            sys.stdout, sys.stderr = self.streams
        for sig, handler in self.handlers.items():
            if signal.getsignal(sig) is not handler and handler is not None:
                signal.signal(sig, handler)
        reopen_std_fds()


def reopen_std_fds() -> None:
    """Descriptors 0, 1 and 2, when closed, reopened on /dev/null."""
    for fd in (0, 1, 2):
        try:
            os.fstat(fd)
        except OSError:
            null = os.open(os.devnull, os.O_RDWR)
            if null != fd:
                os.dup2(null, fd)
                os.close(null)


# --- the watchdog -------------------------------------------------------------------------------

class _Call:
    """One contained call being watched."""

    __slots__ = ("tid", "deadline", "owner", "what", "seconds", "grace", "on_stuck",
                 "active", "fired", "stuck_reported")

    def __init__(self, tid, seconds, grace, owner, what, on_stuck):
        self.tid, self.seconds, self.grace = tid, seconds, grace
        self.deadline = time.monotonic() + seconds
        self.owner, self.what, self.on_stuck = owner, what, on_stuck
        self.active, self.fired, self.stuck_reported = True, False, False


class _Watchdog:
    """One daemon thread for the process: fires the calls that overrun their deadline."""

    def __init__(self):
        self._cond = threading.Condition()
        self._heap: list = []
        self._seq = itertools.count()
        self._thread: threading.Thread | None = None
        self._signal_ready = False

    def watch(self, call: _Call) -> None:
        """Watch ``call`` (its thread now runs plugin code)."""
        with self._cond:
            _inside.setdefault(call.tid, []).append(call)
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name="planefx-watchdog",
                                                daemon=True)
                self._thread.start()
            heapq.heappush(self._heap, (call.deadline, next(self._seq), call))
            self._cond.notify()

    def done(self, call: _Call) -> None:
        """The call returned (or raised): it is no longer watched, and an interruption still
        pending for it is withdrawn."""
        with self._cond:
            if call.active:  # once per call, however often it is said
                call.active = False
                running = _inside.get(call.tid, [])
                if call in running:
                    running.remove(call)
                if not running:
                    _inside.pop(call.tid, None)
            if call.fired:
                _set_async_exc(call.tid, None)

    def _run(self) -> None:
        with self._cond:
            while True:
                while self._heap and not self._heap[0][2].active:
                    heapq.heappop(self._heap)
                if not self._heap:
                    self._cond.wait()
                    continue
                deadline, _, call = self._heap[0]
                now = time.monotonic()
                if now < deadline:
                    self._cond.wait(deadline - now)
                    continue
                heapq.heappop(self._heap)
                if not call.fired:
                    call.fired = True
                    self._interrupt(call)
                    call.deadline = now + call.grace  # then: is it stuck?
                    heapq.heappush(self._heap, (call.deadline, next(self._seq), call))
                elif not call.stuck_reported:
                    call.stuck_reported = True
                    if call.on_stuck is not None:
                        self._cond.release()
                        try:
                            call.on_stuck(call.owner, call.what)
                        finally:
                            self._cond.acquire()

    def _interrupt(self, call: _Call) -> None:
        main = threading.main_thread().ident
        if call.tid == main and self._signal_ready:
            signal.pthread_kill(main, signal.SIGALRM)  # wakes a blocking call as well
        else:
            _set_async_exc(call.tid, PluginTimeout)

    def prepare_signal(self) -> None:
        """In the main thread: handle SIGALRM (unless someone else does) to interrupt calls
        of the main thread."""
        if self._signal_ready or threading.current_thread() is not threading.main_thread():
            return
        if signal.getsignal(signal.SIGALRM) in (signal.SIG_DFL, signal.SIG_IGN, None):
            signal.signal(signal.SIGALRM, _on_alarm)
            self._signal_ready = True

    def fired_call(self, tid: int) -> _Call | None:
        """A call of thread ``tid`` still running after the watchdog interrupted it."""
        with self._cond:
            return next((c for c in _inside.get(tid, ()) if c.active and c.fired), None)


def overrunning(tid: int | None) -> bool:
    """Is thread ``tid`` in a contained call that overran its budget (and has not stopped)?"""
    return tid is not None and _WATCHDOG.fired_call(tid) is not None


def _on_alarm(signum, frame):
    call = _WATCHDOG.fired_call(threading.get_ident())
    if call is not None:
        raise PluginTimeout


def _set_async_exc(tid: int, exc) -> None:
    ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(tid),
                                               ctypes.py_object(exc) if exc else None)


_WATCHDOG = _Watchdog()


# --- the boundary -------------------------------------------------------------------------------

class Containment:
    """Runs plugin calls under a time budget of ``seconds`` each (``grace`` more before a
    call counts as stuck, then ``on_stuck(owner, what)``), turning every failure into
    :class:`PluginFailure`; exceptions in ``passthrough`` (and KeyboardInterrupt) are
    re-raised as they are."""

    def __init__(self, *, seconds: float = 10.0, grace: float = 2.0,
                 passthrough: tuple[type[BaseException], ...] = (),
                 on_stuck: Callable[[str, str], None] | None = None):
        self.seconds, self.grace = float(seconds), float(grace)
        self.passthrough = (KeyboardInterrupt, *passthrough)
        self.on_stuck = on_stuck
        guard_exits()
        _WATCHDOG.prepare_signal()

    def call(self, owner: str, what: str, fn: Callable, *args, prefer: str | None = None):
        """``fn(*args)``, plugin ``owner``'s ``what`` (e.g. "draw"); its result, or
        :class:`PluginFailure`. ``prefer`` is the plugin's source file (the place named in
        the reason)."""
        watched = _Call(threading.get_ident(), self.seconds, self.grace, owner, what,
                        self.on_stuck)
        before = _ProcessState()
        try:
            try:
                _WATCHDOG.watch(watched)
                return fn(*args)
            finally:
                _WATCHDOG.done(watched)
                before.restore()
        except PluginTimeout:
            _WATCHDOG.done(watched)  # again: the interruption may have cut the first short
            raise PluginFailure(f"did not return from {what} within {self.seconds:g} s "
                                f"(interrupted)") from None
        except self.passthrough:
            raise
        except PluginExit as e:
            raise PluginFailure(f"tried to end the process ({e}) in {what}"
                                + _where(e, prefer)) from None
        except SystemExit as e:
            raise PluginFailure(f"tried to end the process (SystemExit({e.code!r})) in "
                                f"{what}" + _where(e, prefer)) from None
        except BaseException as e:
            raise PluginFailure(f"raised {describe(e, prefer=prefer)}") from None


def _where(e: BaseException, prefer: str | None) -> str:
    """`` (at file:line)`` of the plugin's call that tried to end the process."""
    frames = [f for f in traceback.extract_tb(e.__traceback__) if f.filename != __file__]
    mine = [f for f in frames if prefer is not None and f.filename == prefer] or frames[-1:]
    return f" (at {mine[-1].filename}:{mine[-1].lineno})" if mine else ""
