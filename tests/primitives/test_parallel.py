"""primitives.numerics.parallel.fork_map, and the footprint bound evaluated by several processes."""
from __future__ import annotations

import math
import os

import pytest

from primitives.errors import InputError
from primitives.fence import alignment as fa
from primitives.numerics.parallel import _CAN_FORK, available_workers, fork_map

needs_fork = pytest.mark.skipif(not _CAN_FORK, reason="fork_map forks on Linux only")


@needs_fork
def test_fork_map_keeps_order_and_runs_in_children():
    parent = os.getpid()
    out = fork_map(lambda x: (x * x, os.getpid()), list(range(7)), workers=3)
    assert [v for v, _ in out] == [x * x for x in range(7)]
    # items[0::3] in the caller, the other strides in two children
    pids = [p for _, p in out]
    assert all(pids[i] == parent for i in range(0, 7, 3))
    assert len({pids[i] for i in range(7) if i % 3}) == 2 and parent not in {pids[1], pids[2]}


@needs_fork
def test_fork_map_stays_in_process_while_other_threads_run():
    import threading

    stop = threading.Event()
    t = threading.Thread(target=stop.wait)
    t.start()
    try:
        pids = fork_map(lambda x: os.getpid(), [0, 1, 2, 3], workers=2)
    finally:
        stop.set()
        t.join()
    assert set(pids) == {os.getpid()}


@needs_fork
def test_fork_map_forks_beside_idle_native_threads_without_the_deprecation_warning():
    """A thread Python does not run (as OpenBLAS's and HiGHS's are): fork_map still forks, and Python 3.12+'s
    "multi-threaded, use of fork()" DeprecationWarning, expected there (see the module docstring), is not shown."""
    import _thread
    import threading
    import time
    import warnings

    done = threading.Event()
    _thread.start_new_thread(done.wait, (5.0,))      # not counted by threading.active_count()
    time.sleep(0.05)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            out = fork_map(lambda x: (x + 1, os.getpid()), [1, 2], workers=2)
    finally:
        done.set()
    assert [v for v, _ in out] == [2, 3] and out[1][1] != os.getpid()
    assert not [w for w in caught if "fork" in str(w.message)], [str(w.message) for w in caught]


def test_fork_map_sequential_cases():
    assert fork_map(lambda x: x + 1, [1, 2, 3], workers=1) == [2, 3, 4]
    assert fork_map(lambda x: x + 1, [5], workers=4) == [6]
    assert fork_map(lambda x: x, [], workers=2) == []
    assert available_workers() >= 1


@needs_fork
def test_fork_map_reraises_a_child_failure():
    def fn(x):
        if x == 3:
            raise ValueError("bad item 3")
        return x

    with pytest.raises(ValueError, match="bad item 3"):
        fork_map(fn, [0, 1, 2, 3], workers=2)   # item 3 is in the child's stride


@needs_fork
def test_fork_map_reraises_an_input_error_of_a_child_as_itself():
    """An InputError crossing the process boundary keeps its class and fields (it used to arrive as a
    TypeError from its own unpickling, and the CLI exited with the code of an internal error)."""
    def fn(x):
        if x < 0:
            raise InputError("radius", f"must be positive, got {x}", "x.toml")
        return x

    with pytest.raises(InputError) as e:
        fork_map(fn, [1.0, -1.0], workers=2)   # -1.0 is in the child's stride
    assert (e.value.field, e.value.reason, e.value.source) == ("radius", "must be positive, got -1.0", "x.toml")

RECT = [(0.0, 0.0), (1.0, 0.0), (1.0, math.sqrt(3.0)), (0.0, math.sqrt(3.0))]


@needs_fork
@pytest.mark.slow
def test_footprint_bound_is_the_same_with_two_processes():
    """The nodes of a piece are independent: two processes give the sequential result bit for bit."""
    args = (RECT, math.radians(15), math.radians(70), 0.25)
    fa._FOOTPRINT_CACHE.cache_clear()
    one = fa.fence_alignment(*args, support="footprint", workers=1)
    fa._FOOTPRINT_CACHE.cache_clear()
    two = fa.fence_alignment(*args, support="footprint", workers=2)
    for key in ("footprint_max", "exact_min", "exact_max"):
        assert getattr(two, key) == getattr(one, key)
    b1, b2 = one.bounds["footprint_max"], two.bounds["footprint_max"]
    assert (b2.value, b2.error) == (b1.value, b1.error)
    assert math.isfinite(one.footprint_max) and one.footprint_max <= one.exact_max


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2"])
def test_workers_must_be_a_positive_integer(bad):
    with pytest.raises(InputError) as e:
        fa.fence_alignment(RECT, 0.3, 1.2, 0.2, workers=bad)
    assert e.value.field == "workers"
