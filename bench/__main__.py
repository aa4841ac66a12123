"""Run every benchmark and print a table: ``python -m bench [substring]``."""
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


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    pattern = argv[0] if argv else ""
    rows = []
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
                for r in t:
                    m = r.measured if isinstance(r.measured, str) else _fmt(r.measured)
                    tg = r.target if isinstance(r.target, str) or r.target is None else _fmt(r.target)
                    if r.met is not None:
                        ok = "yes" if r.met else "NO"
                    elif isinstance(r.measured, (int, float)) and isinstance(r.target, (int, float)):
                        ok = "yes" if r.measured <= r.target else "NO"
                    else:
                        ok = ""
                    rows.append((r.name, m, tg or "-", ok, r.note))
            else:
                ok = "" if b.target_s is None else ("yes" if t <= b.target_s else "NO")
                rows.append((b.name, _fmt(t), _fmt(b.target_s), ok, b.note))
            print(f"  measured {b.name}", file=sys.stderr)
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    if load is not None:
        print(f"load average at the end (1, 5, 15 min): {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on "
              f"{os.cpu_count()} CPUs")
    head = ("benchmark", "measured", "target", "met", "note")
    widths = [max(len(str(r[i])) for r in rows + [head]) for i in range(5)]
    line = "  ".join(h.ljust(w) for h, w in zip(head, widths))
    print(line)
    print("-" * len(line))
    for r in rows:
        print("  ".join(str(c).ljust(w) for c, w in zip(r, widths)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
