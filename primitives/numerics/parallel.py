"""Deterministic fork-based map for costly pure evaluations (the footprint bound's quadrature nodes).

:func:`fork_map` evaluates ``fn`` over ``items`` with ``workers`` processes:
the calling process takes ``items[0::workers]`` and forked children take the
other strides, so the assignment never depends on timing. Each child inherits
the caller's state (closures, caches) by ``fork`` and sends back pickled
results through a pipe. The results must depend only on the item (``fn``
pure given the state at the fork), so they equal a sequential evaluation;
``tests/primitives/test_parallel.py`` checks that for the footprint bound.

Off Linux (Windows has no ``fork``; on macOS a forked child of a process
that loaded system frameworks can crash, which is why Python's
multiprocessing left ``fork`` there), while other Python threads run (a
child could inherit a lock one of them holds), with ``workers <= 1``, or
with fewer than two items it is a plain list comprehension. A child that fails sends its
exception, which is re-raised in the caller.

Why ``fork`` and not a safe start method, and why it cannot deadlock here:
``fn`` is a closure over the caller's caches (the footprint bound's node
state), which ``spawn``/``forkserver`` would have to pickle and rebuild, at
more cost than the node itself. Python 3.12+ warns about every ``fork`` of a
process with more than one OS thread (the ``DeprecationWarning`` "use of fork()
may lead to deadlocks in the child"), and this process has two kinds besides
the caller's, neither running Python: OpenBLAS's pool (numpy; it re-creates
its threads in a child through ``pthread_atfork``) and HiGHS's task-executor
worker, started by the first ``Highs.run()``. The deadlock the warning is
about is a child waiting for a lock, or for a task, that another thread of the
parent held at the fork. Here the caller forks from the one thread that runs
the LPs, between two solves, so HiGHS's worker is idle (parked, holding no
task and no lock) at every fork; the children's solves use HiGHS's defaults
for these small LPs (a serial dual simplex), and a task that a solve might
spawn stays in the spawning thread's own deque, which runs it itself at the
sync when no other thread steals it. Python threads, which could hold
Python-level locks (logging, I/O buffers), are excluded by the
``threading.active_count()`` test above.
``tests/primitives/test_parallel.py`` runs the footprint bound (HiGHS solves in the caller
before the forks and in the children) in two processes. So the warning is
expected and is silenced for the ``fork`` call alone.

:func:`use_workers` sets, for a block of code, the number of processes that evaluations without
their own ``workers`` argument may use (:func:`default_workers`; the fence pushes of a plan's
replay, :func:`primitives.fence.refine.max_push_distance`): a primitive's ``apply`` takes no such
argument, and its results do not depend on it.
"""
from __future__ import annotations

import contextlib
import contextvars
import os
import pickle
import sys
import threading
import warnings
from collections.abc import Callable, Iterator, Sequence
from typing import TypeVar

from ..errors import InputError

T = TypeVar("T")
R = TypeVar("R")

__all__ = ["fork_map", "available_workers", "default_workers", "use_workers"]


_CAN_FORK = sys.platform.startswith("linux") and hasattr(os, "fork")
_WORKERS: contextvars.ContextVar[int] = contextvars.ContextVar("sensorless_workers", default=1)


def default_workers() -> int:
    """The processes set by the innermost :func:`use_workers` block (1 outside any).

    Examples
    --------
    >>> default_workers()
    1
    >>> with use_workers(2):
    ...     default_workers()
    2
    """
    return _WORKERS.get()


@contextlib.contextmanager
def use_workers(workers: int) -> Iterator[int]:
    """Within the block, :func:`default_workers` is ``workers`` (a positive integer).

    Raises
    ------
    primitives.errors.InputError
        If ``workers`` is not a positive integer.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError("workers", f"must be a positive integer, got {workers!r}")
    token = _WORKERS.set(int(workers))
    try:
        yield int(workers)
    finally:
        _WORKERS.reset(token)


def available_workers() -> int:
    """The CPUs this process may run on (``os.sched_getaffinity`` where it exists)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def _read_all(fd: int) -> bytes:
    chunks = []
    while True:
        b = os.read(fd, 1 << 16)
        if not b:
            break
        chunks.append(b)
    return b"".join(chunks)


def fork_map(fn: Callable[[T], R], items: Sequence[T], workers: int = 1) -> list[R]:
    """``[fn(x) for x in items]``, strided over ``workers`` forked processes (see module docstring).

    Parameters
    ----------
    fn : callable
        Pure given the caller's state at the call; its results must pickle.
    items : sequence
    workers : int
        Processes in all, the caller included (1: sequential).

    Returns
    -------
    list
        The results in the order of ``items``.

    Raises
    ------
    Exception
        Whatever ``fn`` raised, in the caller or in a child.

    Example
    -------
    >>> fork_map(lambda x: x * x, [1, 2, 3, 4], workers=2)
    [1, 4, 9, 16]
    """
    items = list(items)
    k = min(int(workers), len(items))
    if k <= 1 or not _CAN_FORK or threading.active_count() > 1:
        return [fn(x) for x in items]
    children = []
    try:
        for w in range(1, k):
            rfd, wfd = os.pipe()
            with warnings.catch_warnings():   # other OS threads are idle here (see the module docstring)
                warnings.filterwarnings("ignore", message=r".*use of fork\(\) may lead to deadlocks",
                                        category=DeprecationWarning)
                pid = os.fork()
            if pid == 0:  # pragma: no cover - runs in the child (coverage does not follow forks)
                os.close(rfd)
                code = 0
                try:
                    try:
                        payload = (True, [fn(x) for x in items[w::k]])
                    except BaseException as exc:  # noqa: BLE001 - sent to the caller
                        payload = (False, exc)
                        code = 1
                    data = pickle.dumps(payload, protocol=pickle.HIGHEST_PROTOCOL)
                    view = memoryview(data)
                    while view:
                        view = view[os.write(wfd, view):]
                finally:
                    os.close(wfd)
                    os._exit(code)
            os.close(wfd)
            children.append((w, pid, rfd))
        mine = [fn(x) for x in items[0::k]]
        out: list = [None] * len(items)
        out[0::k] = mine
        failure = None
        for w, pid, rfd in children:
            data = _read_all(rfd)
            os.close(rfd)
            os.waitpid(pid, 0)
            ok, res = pickle.loads(data) if data else (False, RuntimeError("a worker process died"))
            if not ok:
                failure = failure or res
                continue
            out[w::k] = res
        children = []
        if failure is not None:
            raise failure
        return out
    finally:
        for _, pid, rfd in children:  # the caller failed: reap the children
            try:
                os.close(rfd)
            except OSError:
                pass
            try:
                os.waitpid(pid, 0)
            except OSError:
                pass
