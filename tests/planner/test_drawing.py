"""planner.commands.drawing: the child that imports matplotlib while a command plans, then draws.

The forked path runs in a fresh interpreter (a test process may have threads, where the drawer
draws in the calling process instead); a no-op warm-up keeps it cheap.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from planner.commands.drawing import Drawer
from primitives.errors import InputError

ROOT = Path(__file__).resolve().parents[2]

_SCRIPT = r"""
import os, sys
from planner.commands.drawing import Drawer
from primitives.errors import InputError
from primitives.geometry import check_positive

with Drawer(warm=lambda: None) as d:
    assert d.forked
    child = d.run(os.getpid)
    assert child != os.getpid(), "ran in the command, not in the child"
    assert not d.forked                       # one drawing a child
    assert d.run(os.getpid) == os.getpid()    # afterwards: in the command
with Drawer(warm=lambda: None) as d:
    try:
        d.run(check_positive, -1.0, "radius")
    except InputError as exc:                 # the child's exception, raised in the command with its fields
        assert (exc.field, exc.reason) == ("radius", "must be positive, got -1.0"), exc
    else:
        raise AssertionError("no error")
with Drawer(warm=lambda: None) as d:
    assert d.run(lambda: os.getpid()) == os.getpid()   # not picklable by name: drawn in the command
import pathlib, tempfile
out = pathlib.Path(tempfile.mkdtemp()) / "drawn.txt"
with Drawer(warm=lambda: None) as d:
    d.start(pathlib.Path.write_text, out, "drawn")
# the command left without asking for the result (it failed elsewhere): the child finished what it had
assert out.read_text() == "drawn"
d = Drawer(warm=lambda: None)
pid = d.pid
d.close()                                      # nothing drawn: the child is ended and reaped
try:
    os.kill(pid, 0)
except ProcessLookupError:
    pass
else:
    raise AssertionError("the child is still there")
print("ok")
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the child is forked on Linux only")
def test_forked_child_draws_and_sends_back_results_and_errors():
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-c", _SCRIPT], capture_output=True, text=True, env=env, cwd=ROOT,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "ok"


def test_without_a_child_the_function_runs_here():
    with Drawer(enabled=False) as d:
        assert not d.forked
        assert d.run(os.getpid) == os.getpid()
        with pytest.raises(InputError, match="radius"):
            from primitives.geometry import check_positive

            d.run(check_positive, -1.0, "radius")
