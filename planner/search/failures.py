"""Why candidates were discarded: per family and reason, for the message of a search without a plan.

A search that finds no plan says, per family and per reason, what happened and
what would help. Primitive outcomes that are not ``OK`` are explained by the
family (the contract's ``explain`` hook, :func:`primitives.contract.explain_failures`);
the planner's own checks (the workspace, transits, failed replays) are
explained here.
"""
from __future__ import annotations

from collections import Counter

from primitives.contract import Outcome, explain_failures

__all__ = ["FailureLog"]

_PLANNER_HINTS = {
    "collision": ("the part's swept region or the pusher {why}",
                  "a larger table (workspace.bounds), fewer or smaller obstacles, or candidates farther from them "
                  "would help"),
    "transit": ("no collision-free transit to the start ({why})",
                "more room around the part's possible region (a table fence needs about half its length), "
                "or a longer search.transit_time, would help"),
    "replay": ("a plan found on previews failed with the full outcome ({why})", ""),
}


class FailureLog:
    """Discarded candidates of one search: counts per (family, reason) and a few examples.

    Parameters
    ----------
    keep : int
        Examples kept per (family, reason) for the family's explanation.

    Examples
    --------
    >>> from primitives.contract import Status
    >>> log = FailureLog()
    >>> log.add(type("F", (), {"name": "toy", "cls": object}), None, Outcome.fail(Status.UNBOUNDED, "may not end"))
    >>> log.lines()
    ['toy: 1 unbounded: may not end']
    """

    def __init__(self, keep: int = 64):
        self.keep = keep
        self.counts: Counter = Counter()
        self.samples: dict[tuple, list] = {}
        self.why: dict[tuple, Counter] = {}
        self.classes: dict[str, object] = {}
        self.order: list[str] = []

    def _fam(self, fam) -> str:
        name = getattr(fam, "name", str(fam))
        if name not in self.classes:
            self.classes[name] = getattr(fam, "cls", None)
            self.order.append(name)
        return name

    def add(self, fam, prim, outcome, why: str | None = None, belief=None) -> None:
        """Record a discarded candidate: a failed :class:`Outcome`, or a planner reason
        (``"collision"``, ``"transit"``) with its ``why``."""
        name = self._fam(fam)
        if isinstance(outcome, Outcome):
            reason = getattr(outcome.status, "value", str(outcome.status))
            k = (name, reason)
            self.counts[k] += 1
            lst = self.samples.setdefault(k, [])
            if len(lst) < self.keep:
                lst.append((prim, outcome))
            return
        k = (name, str(outcome))
        self.counts[k] += 1
        self.why.setdefault(k, Counter())[str(why or "")] += 1

    def add_replay(self, family: str, prim, why: str) -> None:
        name = self._fam(family)
        k = (name, "replay")
        self.counts[k] += 1
        self.why.setdefault(k, Counter())[why.removeprefix("replay_")] += 1

    def lines(self) -> list[str]:
        """One line per family and reason: what happened, and what would help."""
        out = []
        for name in self.order:
            cls = self.classes.get(name)
            for (fam, reason), n in self.counts.items():
                if fam != name:
                    continue
                if reason in _PLANNER_HINTS:
                    what, hint = _PLANNER_HINTS[reason]
                    whys = ", ".join(f"{w} ({c})" if len(self.why[(fam, reason)]) > 1 else w
                                     for w, c in self.why[(fam, reason)].most_common(3) if w) or reason
                    text = f"{n} candidate(s): " + what.format(why=whys)
                    out.append(f"{name}: {text}" + (f"; {hint}" if hint else ""))
                    continue
                samples = self.samples.get((fam, reason), [])
                lines = explain_failures(cls, samples) if cls is not None else []
                if n > len(samples):
                    lines = [f"{n} {reason} in all; of the first {len(samples)}: " + "; ".join(lines)]
                out.extend(f"{name}: {ln}" for ln in lines)
        return out

    def explain(self, problem=None) -> list[str]:
        """:meth:`lines`, each ended with a full stop (for a message)."""
        return [ln if ln.endswith(".") else ln + "." for ln in self.lines()]
