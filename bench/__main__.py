"""Run every benchmark and print a table: ``python -m bench [substring]``.

The columns: the best wall time (the worst case's, for a spread), the CPU time of that run in this
process, the target (on wall time), whether it is met, and a note. The load average is printed at
the start and at the end (the machine may be shared).
"""
from __future__ import annotations

import importlib
import os
import pkgutil
import sys
from pathlib import Path

from bench._harness import measure


def _fmt(s):
    if s is None:
        return "-"
    return f"{s * 1e3:.3g} ms" if s < 1 else f"{s:.3g} s"


def _own_rows(t):
    out = []
    for r in t:
        m = r.measured if isinstance(r.measured, str) else _fmt(r.measured)
        tg = r.target if isinstance(r.target, str) or r.target is None else _fmt(r.target)
        if r.met is not None:
            ok = "yes" if r.met else "NO"
        elif isinstance(r.measured, (int, float)) and isinstance(r.target, (int, float)):
            ok = "yes" if r.measured <= r.target else "NO"
        else:
            ok = ""
        out.append((r.name, m, "-", tg or "-", ok, r.note))
    return out


def _load():
    return os.getloadavg() if hasattr(os, "getloadavg") else None


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    pattern = argv[0] if argv else ""
    rows = []
    load0 = _load()
    here = Path(__file__).parent
    for info in sorted(pkgutil.iter_modules([str(here)]), key=lambda m: m.name):
        if not info.name.startswith("bench_"):
            continue
        mod = importlib.import_module(f"bench.{info.name}")
        for b in mod.benchmarks():
            if pattern and pattern not in b.name:
                continue
            t = measure(b)
            if b.rows:
                rows += _own_rows(t)
            else:
                ok = "" if b.target_s is None else ("yes" if t.wall <= b.target_s else "NO")
                note = b.note
                if t.median_wall is not None:
                    note = f"worst of {len(b.cases)}: {t.worst}; median {_fmt(t.median_wall)}" + \
                        (f"; {note}" if note else "")
                rows.append((b.name, _fmt(t.wall), _fmt(t.cpu), _fmt(b.target_s), ok, note))
            print(f"  measured {b.name}", file=sys.stderr)
    load1 = _load()
    if load1 is not None:
        print(f"load average (1, 5, 15 min) at start {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, "
              f"at end {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}; {os.cpu_count()} CPUs")
    head = ("benchmark", "measured", "cpu", "target", "met", "note")
    widths = [max(len(str(r[i])) for r in rows + [head]) for i in range(len(head))]
    line = "  ".join(h.ljust(w) for h, w in zip(head, widths))
    print(line)
    print("-" * len(line))
    for r in rows:
        print("  ".join(str(c).ljust(w) for c, w in zip(r, widths)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
