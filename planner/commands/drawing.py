"""Figures drawn beside the computation: matplotlib is imported in a forked child while the command plans.

Importing matplotlib and laying out its first figure costs about as much CPU
as planning the README's scenario (0.4-0.5 s each). A command that will draw
(``sensorless plan --plot``, ``sensorless show --plot``) therefore starts a
:class:`Drawer` before its computation: a child process forked from the
command, before numpy or any thread exists, that imports the plotting modules
and waits. When the result is ready the command hands it over
(:meth:`Drawer.run`): the child calls the drawing function with the pickled
arguments, writes the files (atomically, as always) and sends back the
function's return value, or its exception, which is raised in the command.
On two cores the import and the planning overlap.

The same function runs in the command itself, with the same arguments, when
the child cannot be had or used: off Linux (Windows has no ``fork``; on macOS
a forked child of a process that loaded system frameworks can crash), while
other Python threads run (a child could inherit a lock one of them holds),
when the arguments do not pickle, or when the child died. The figure is the
same either way.
"""
from __future__ import annotations

import os
import pickle
import signal
import struct
import sys
import threading
from collections.abc import Callable
from typing import Any

__all__ = ["Drawer"]

_CAN_FORK = sys.platform.startswith("linux") and hasattr(os, "fork")
_HEADER = struct.Struct("<Q")


def _warm() -> None:
    """What the child does while it waits: the plotting modules, and one small figure drawn (fonts loaded)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    import planner.plots.plan  # noqa: F401 - imported for the draw to come
    import planner.plots.reports  # noqa: F401

    fig = Figure(figsize=(1, 1), dpi=20)
    fig.add_subplot().set_title("0", fontsize=7.5)
    FigureCanvasAgg(fig).draw()


def _write_msg(fd: int, data: bytes) -> None:
    view = memoryview(_HEADER.pack(len(data)) + data)
    while view:
        view = view[os.write(fd, view):]


def _read_exact(fd: int, n: int) -> bytes | None:
    chunks, got = [], 0
    while got < n:
        b = os.read(fd, min(1 << 16, n - got))
        if not b:
            return None
        chunks.append(b)
        got += len(b)
    return b"".join(chunks)


def _read_msg(fd: int) -> bytes | None:
    head = _read_exact(fd, _HEADER.size)
    if head is None:
        return None
    return _read_exact(fd, _HEADER.unpack(head)[0])


def _portable(exc: BaseException) -> tuple:
    """An exception as something that unpickles: InputError by its fields, others as themselves if they can."""
    from primitives.errors import InputError

    if isinstance(exc, InputError):
        return ("input", exc.field, exc.reason, exc.source)
    try:
        data = pickle.dumps(exc)
        pickle.loads(data)
        return ("raw", data)
    except Exception:  # noqa: BLE001 - an exception that does not survive a round trip: its text
        return ("text", f"{type(exc).__name__}: {exc}")


def _rebuild(info: tuple) -> BaseException:
    from primitives.errors import InputError

    if info[0] == "input":
        return InputError(info[1], info[2], info[3])
    if info[0] == "raw":
        return pickle.loads(info[1])
    return RuntimeError(info[1])


def _serve(req: int, rep: int, warm: Callable[[], None]) -> None:  # pragma: no cover - runs in the child
    signal.signal(signal.SIGINT, signal.SIG_DFL)   # Ctrl-C ends the child quietly; the command reports it
    try:
        warm()
    except Exception:  # noqa: BLE001, S110 - a failure here shows again, with its message, when drawing
        pass
    data = _read_msg(req)
    if data is None:                               # the command ended without drawing
        return
    try:
        fn, args = pickle.loads(data)
        payload = (True, fn(*args))
    except BaseException as exc:  # noqa: BLE001 - sent to the command
        payload = (False, _portable(exc))
    try:
        out = pickle.dumps(payload, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception as exc:  # noqa: BLE001 - a return value that does not pickle
        out = pickle.dumps((False, ("text", f"{type(exc).__name__}: {exc}")))
    _write_msg(rep, out)


class Drawer:
    """A child process that imports matplotlib now and draws later (see the module docstring).

    Parameters
    ----------
    enabled : bool
        False: no child; :meth:`run` calls the function in this process.
    warm : callable, optional
        What the child does before it waits (default: import the plotting modules, draw a tiny figure).

    Examples
    --------
    >>> import math
    >>> with Drawer(enabled=False) as d:
    ...     d.run(math.hypot, 3.0, 4.0)
    5.0
    """

    def __init__(self, enabled: bool = True, warm: Callable[[], None] | None = None):
        self.pid: int | None = None
        self._req = self._rep = -1
        self._job: tuple = (None, ())
        self._sent = False
        if enabled and _CAN_FORK and threading.active_count() == 1:
            self._fork(warm or _warm)

    def _fork(self, warm) -> None:
        fds: list[int] = []
        try:
            fds += os.pipe()
            fds += os.pipe()
            pid = os.fork()
        except OSError:                                # out of descriptors, processes or memory: draw here
            for fd in fds:
                os.close(fd)
            return
        req_r, req_w, rep_r, rep_w = fds
        if pid == 0:  # pragma: no cover - runs in the child
            code = 0
            try:
                os.close(req_w)
                os.close(rep_r)
                _serve(req_r, rep_w, warm)
            except BaseException:  # noqa: BLE001 - the child never returns into the command
                code = 1
            finally:
                os._exit(code)
        os.close(req_r)
        os.close(rep_w)
        self.pid, self._req, self._rep = pid, req_w, rep_r

    @property
    def forked(self) -> bool:
        """Whether a child waits to draw."""
        return self.pid is not None

    def run(self, fn: Callable[..., Any], *args) -> Any:
        """``fn(*args)``: in the child if there is one (its exception raised here), else in this process.

        ``fn`` must be importable by name (a module-level function) for the child to be used.
        """
        self.start(fn, *args)
        return self.result()

    def start(self, fn: Callable[..., Any], *args) -> None:
        """Hand ``fn(*args)`` to the child and return at once (:meth:`result` waits for it); without a
        child, ``fn`` runs in :meth:`result`. One call a drawer."""
        self._job = (fn, args)
        if self.pid is None:
            return
        try:
            data = pickle.dumps((fn, args), protocol=pickle.HIGHEST_PROTOCOL)
        except Exception:  # noqa: BLE001 - not picklable: drawn here
            self.close()
            return
        try:
            _write_msg(self._req, data)
            self._sent = True
        except OSError:                                # the child is gone (broken pipe): drawn here
            self.close()

    def result(self) -> Any:
        """The value of the function given to :meth:`start` (drawn here if the child could not)."""
        fn, args = self._job
        if self.pid is None:
            return fn(*args)
        try:
            reply = _read_msg(self._rep)
        except OSError:
            reply = None
        self._reap(kill=reply is None)
        if reply is None:                              # it died: draw here
            return fn(*args)
        ok, value = pickle.loads(reply)
        if ok:
            return value
        raise _rebuild(value)

    def _reap(self, kill: bool) -> None:
        pid, self.pid = self.pid, None
        for fd in (self._req, self._rep):
            try:
                os.close(fd)
            except OSError:
                pass
        self._req = self._rep = -1
        if pid is None:
            return
        if kill:
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
        try:
            os.waitpid(pid, 0)
        except OSError:
            pass

    def close(self) -> None:
        """End the child: killed if it still waits for a drawing, else let finish the one it has (no file is
        left half-written: the command failed elsewhere, e.g. in a report figure)."""
        if self.pid is not None and self._sent:
            try:
                _read_msg(self._rep)
            except OSError:
                pass
            self._reap(kill=False)
        else:
            self._reap(kill=True)

    def __enter__(self) -> Drawer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
