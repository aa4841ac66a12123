"""A generated corpus of bad and hostile inputs to the command line (issue 15).

Each :class:`Case` builds its files in a temporary directory and names the
command to run; every case must end with exit 2 and one line on stderr, no
traceback, and no output file. The categories follow the issue: the file
itself (directories, FIFOs, encodings, size, nesting), the TOML schema, the
part and its declared facts (symmetry, CM), the geometry, the family and
report tables, the command-line options and output paths, and tampered plan
files (given to ``show``; :mod:`test_cli_corpus` also gives them to
``verify``).
"""
from __future__ import annotations

import json
import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

RECT = """
schema_version = 1
name = "corpus rectangle"
units = "cm"
mu_c = 0.0
[part]
polygon = [[0, 0], [3, 0], [3, 1], [0, 1]]
[initial]
positions = { point = [0, 0] }
orientations = "any"
[goal]
orientations = "unique"
[primitives.fence_push]
angles = [30, 60, 90]
alternate = true
exclude_equilibria = 1e-4
[search]
max_depth = 4
max_time = 20
"""

DISK = """
schema_version = 1
name = "corpus disk"
mu_c = 0.25
[part]
radius = 1.0
[initial]
positions = { box = [-3, -3, 3, 3] }
[goal]
point = [0, 0]
tolerance = 3
[workspace]
bounds = [-10, -10, 10, 10]
[primitives.spiral_herd]
center = [0, 0]
final_factors = [1.6]
[search]
max_depth = 1
max_time = 20
"""

ASIDE = """
schema_version = 1
mu_c = 0.25
[part]
radius = 1.0
[initial]
positions = { box = [-0.5, 0.3, 0.5, 0.7] }
[goal]
outside = [[[-12, -0.25], [12, -0.25], [12, 0.25], [-12, 0.25]]]
[workspace]
bounds = [-12, -8, 12, 8]
[primitives.push_aside]
directions = [0, 180]
[search]
max_depth = 2
max_time = 20
"""


@dataclass
class Case:
    """One hostile input: ``make(tmp) -> argv`` (paths inside ``tmp``)."""

    name: str
    category: str
    make: Callable[[Path], list[str]]
    expect: str = ""  # a fragment the error line must contain
    limit: float = 60.0  # seconds before the case counts as a hang
    commands: tuple[str, ...] = field(default=("plan",))


def _sub(text: str, old: str, new: str) -> str:
    if old not in text:
        raise AssertionError(f"corpus base does not contain {old!r}")
    return text.replace(old, new, 1)


def _scenario(name, category, text_fn, expect="", base=RECT, cmds=("plan", "validate")) -> list[Case]:
    """A mutated scenario, run as ``plan`` (with --out and --plot) and as ``validate``."""
    out = []
    for cmd in cmds:
        def make(tmp, cmd=cmd):
            s = tmp / "scenario.toml"
            s.write_text(text_fn(base))
            extra = ["--out", str(tmp / "out" / "plan.json"), "--plot", str(tmp / "out" / "plan.png")] \
                if cmd == "plan" else []
            return [cmd, str(s)] + extra
        out.append(Case(f"{category}:{name}:{cmd}", category, make, expect))
    return out


def _raw(name, category, write: Callable[[Path], Path], expect="", cmds=("plan",)) -> list[Case]:
    out = []
    for cmd in cmds:
        def make(tmp, cmd=cmd):
            p = write(tmp)
            extra = ["--out", str(tmp / "out" / "plan.json")] if cmd == "plan" else []
            return [cmd, str(p)] + extra
        out.append(Case(f"{category}:{name}:{cmd}", category, make, expect))
    return out


def _bytes(data: bytes, suffix=".toml"):
    def write(tmp):
        p = tmp / f"input{suffix}"
        p.write_bytes(data)
        return p
    return write


def _fifo(tmp):
    p = tmp / "fifo.toml"
    os.mkfifo(p)
    return p


def _dir(tmp):
    p = tmp / "adir.toml"
    p.mkdir()
    return p


def _polygon(n: int) -> str:
    import math

    return "[" + ", ".join(f"[{math.cos(2 * math.pi * i / n):.6f}, {math.sin(2 * math.pi * i / n):.6f}]"
                           for i in range(n)) + "]"


# ------------------------------------------------------------------ scenario cases
def file_cases() -> list[Case]:
    cases = []
    cases += _raw("directory", "file", _dir, "is a directory", ("plan", "validate"))
    cases += _raw("fifo", "file", _fifo, "not a regular file", ("plan", "validate"))
    cases += _raw("non-utf8", "file", _bytes(b"schema_version = 1\nname = \"\xff\xfe\"\n"), "not UTF-8",
                  ("plan", "validate"))
    cases += _raw("empty", "file", _bytes(b""), "required key is missing")
    cases += _raw("binary", "file", _bytes(bytes(range(256)) * 4), "")
    cases += _raw("too-large", "file", _bytes(b"# " + b"x" * (5 * 2**20) + b"\n"), "the limit is 4 MiB")
    cases += _raw("nested-arrays", "file", _bytes(("x = " + "[" * 5000 + "]" * 5000 + "\n").encode()),
                  "the limit is 32", ("plan", "validate"))
    cases += _raw("nested-tables", "file", _bytes(("x = " + "{a = " * 3000 + "1" + "}" * 3000 + "\n").encode()),
                  "the limit is 32")
    cases += _raw("toml-syntax", "file", _bytes(b"schema_version = = 1\n"), "TOML syntax error")
    cases += _raw("missing", "file", lambda tmp: tmp / "nope.toml", "no such file", ("plan", "validate"))
    cases += _raw("million-vertices", "limits", _bytes(
        (RECT.replace("polygon = [[0, 0], [3, 0], [3, 1], [0, 1]]",
                      "polygon = [" + "[0.1, 0.2], " * 10**6 + "]")).encode()), "the limit is 4 MiB")
    return cases


def _scn(*pairs, base=None):
    """A text function applying ``(old, new)`` substitutions."""
    def fn(text):
        for old, new in pairs:
            text = _sub(text, old, new)
        return text
    return fn


def _add(section_line: str, line: str):
    return _scn((section_line, section_line + "\n" + line))


POLY = "polygon = [[0, 0], [3, 0], [3, 1], [0, 1]]"


def schema_cases() -> list[Case]:
    c = []
    c += _scenario("unknown-key", "schema", _add("mu_c = 0.0", "colour = 'red'"), "colour: unknown key")
    c += _scenario("version-2", "schema", _scn(("schema_version = 1", "schema_version = 2")), "schema version")
    c += _scenario("no-version", "schema", _scn(("schema_version = 1", "")), "schema_version")
    c += _scenario("mu-nan", "schema", _scn(("mu_c = 0.0", "mu_c = nan")), "finite")
    c += _scenario("mu-negative", "schema", _scn(("mu_c = 0.0", "mu_c = -1.0")), "non-negative")
    c += _scenario("mu-reversed", "schema", _scn(("mu_c = 0.0", "mu_c = [0.3, 0.1]")), "reversed")
    c += _scenario("mu-triple", "schema", _scn(("mu_c = 0.0", "mu_c = [0.1, 0.2, 0.3]")), "mu_c")
    c += _scenario("mu-string", "schema", _scn(("mu_c = 0.0", "mu_c = 'high'")), "mu_c")
    c += _scenario("mu-numeric-string", "schema", _scn(("mu_c = 0.0", "mu_c = '0.3'")), "mu_c: must be a number")
    c += _scenario("mu-bool", "schema", _scn(("mu_c = 0.0", "mu_c = true")), "mu_c")
    c += _scenario("max-depth-string", "schema", _scn(("max_depth = 4", "max_depth = '4'")), "search.max_depth")
    c += _scenario("max-depth-float", "schema", _scn(("max_depth = 4", "max_depth = 4.5")), "search.max_depth")
    c += _scenario("seed-negative", "schema", _add("mu_c = 0.0", "seed = -1"), "seed")
    c += _scenario("units-number", "schema", _scn(('units = "cm"', "units = 5")), "units")
    c += _scenario("name-list", "schema", _scn(('name = "corpus rectangle"', 'name = ["x"]')), "name")
    c += _scenario("max-time-inf", "schema", _scn(("max_time = 20", "max_time = inf")), "search.max_time")
    c += _scenario("max-time-year", "limits", _scn(("max_time = 20", "max_time = 31536000")), "search.max_time")
    c += _scenario("max-nodes-0", "schema", _add("[search]", "max_nodes = 0"), "search.max_nodes")
    c += _scenario("objective", "schema", _add("[search]", "objective = 'fastest'"), "search.objective")
    c += _scenario("objects-empty", "schema", _scn(("[initial]\npositions = { point = [0, 0] }\n"
                                                    "orientations = \"any\"", ""), ("mu_c = 0.0", "mu_c = 0.0\ninitial = []")),
                   "initial: must not be empty")
    many = "".join("[[initial]]\npositions = { point = [0, 0] }\n" for _ in range(65))
    c += _scenario("objects-65", "limits", _scn(("[initial]\npositions = { point = [0, 0] }\norientations = \"any\"",
                                                 many)), "initial: has 65 item(s); the limit is 64")
    return c


def part_cases() -> list[Case]:
    c = []
    for k, frag in (("4", "does not have 4-fold"), ("3", "does not have 3-fold"), ("7", "does not have 7-fold"),
                    ("1000000", "less than or equal to 64"), ("0", "greater than or equal to 1"),
                    ("2.5", "integer"), ('"two"', "integer"), ("true", "integer"), ("-2", "greater than")):
        c += _scenario(f"symmetry-{k}", "declared-symmetry", _add(POLY, f"symmetry = {k}"), frag)
    c += _scenario("square-symmetry-off-cm", "declared-symmetry",
                   _scn((POLY, "polygon = [[0, 0], [2, 0], [2, 2], [0, 2]]\nsymmetry = 4\ncm = [1.3, 1.0]")),
                   "does not have 4-fold")
    c += _scenario("cm-outside", "declared-cm", _add(POLY, "cm = [5, 5]"), "outside the part")
    c += _scenario("cm-on-outline", "declared-cm", _add(POLY, "cm = [3, 0.5]"), "outline")
    c += _scenario("cm-nan", "declared-cm", _add(POLY, "cm = [nan, 0]"), "finite")
    c += _scenario("self-intersecting", "geometry", _scn((POLY, "polygon = [[0, 0], [3, 1], [3, 0], [0, 1]]")),
                   "not simple")
    c += _scenario("collinear", "geometry", _scn((POLY, "polygon = [[0, 0], [1, 0], [2, 0]]")), "zero area")
    c += _scenario("two-vertices", "geometry", _scn((POLY, "polygon = [[0, 0], [1, 0]]")), "at least 3")
    c += _scenario("polygon-and-radius", "geometry", _add(POLY, "radius = 1.0"), "exactly one of polygon, radius")
    c += _scenario("vertex-inf", "geometry", _scn((POLY, "polygon = [[0, 0], [inf, 0], [3, 1]]")), "finite")
    c += _scenario("10k-vertices", "limits", _scn((POLY, "polygon = " + _polygon(10**4))), "the limit is 2000")
    c += _scenario("radius-negative", "geometry", _scn((POLY, "radius = -1.0")), "part.radius")
    c += _scenario("radius-1e308", "limits", _scn((POLY, "radius = 1e308")), "part.radius")
    c += _scenario("vertex-1e12", "limits", _scn((POLY, "polygon = [[0, 0], [1e12, 0], [0, 1]]")), "part.polygon")
    return c


def geometry_cases() -> list[Case]:
    c = []
    pos = "positions = { point = [0, 0] }"
    c += _scenario("box-reversed", "geometry", _scn((pos, "positions = { box = [1, 1, 0, 0] }")), "xmin < xmax")
    c += _scenario("two-forms", "geometry", _scn((pos, "positions = { point = [0, 0], box = [0, 0, 1, 1] }")),
                   "exactly one of")
    c += _scenario("arc-reversed", "geometry", _scn(('orientations = "any"', "orientations = [[10, 5]]")),
                   "initial.orientations")
    c += _scenario("arc-word", "geometry", _scn(('orientations = "any"', 'orientations = "some"')),
                   "initial.orientations")
    c += _scenario("tolerance-negative", "geometry", _add('orientations = "unique"', "orientation_tolerance = -1"),
                   "goal.orientation_tolerance")
    c += _scenario("initial-outside", "geometry", _scn(("positions = { box = [-3, -3, 3, 3] }",
                                                        "positions = { box = [20, 20, 23, 23] }")),
                   "outside the workspace", base=DISK)
    c += _scenario("goal-point-alone", "geometry", _scn(("tolerance = 3", "")), "point and tolerance", base=DISK)
    c += _scenario("goal-outside", "geometry", _scn(("point = [0, 0]", "point = [50, 50]")),
                   "outside the workspace", base=DISK)
    c += _scenario("bounds-reversed", "geometry", _scn(("bounds = [-10, -10, 10, 10]", "bounds = [10, 10, -10, -10]")),
                   "xmin < xmax", base=DISK)
    c += _scenario("obstacle-bowtie", "geometry", _add("bounds = [-10, -10, 10, 10]",
                                                       "obstacles = [[[5, 5], [6, 6], [6, 5], [5, 6]]]"),
                   "not simple", base=DISK)
    c += _scenario("belt-width-0", "geometry", _add("bounds = [-10, -10, 10, 10]", "belt = { width = 0 }"),
                   "workspace.belt.width", base=DISK)
    c += _scenario("pusher-radius-negative", "geometry", _add("mu_c = 0.25", "[pusher]\nradius = -1"),
                   "pusher.radius", base=DISK)
    c += _scenario("goal-in-obstacle", "geometry",
                   _add("bounds = [-10, -10, 10, 10]", "obstacles = [[[-4, -4], [4, -4], [4, 4], [-4, 4]]]"),
                   "", base=DISK)
    return c


def family_cases() -> list[Case]:
    c = []
    fp = "angles = [30, 60, 90]"
    c += _scenario("no-family", "family", _scn(("[primitives.fence_push]\n" + fp + "\nalternate = true\n"
                                                "exclude_equilibria = 1e-4", "[primitives]")), "no primitive family")
    c += _scenario("unknown-family", "family", _add("exclude_equilibria = 1e-4", "[primitives.teleport]\nx = 1"),
                   "unknown primitive family")
    c += _scenario("angles-empty", "family", _scn((fp, "angles = []")), "primitives.fence_push.angles: must not be empty")
    c += _scenario("angles-120", "family", _scn((fp, "angles = [120]")), "less than or equal to 90")
    c += _scenario("angles-0", "family", _scn((fp, "angles = [0]")), "greater than 0")
    c += _scenario("angles-string", "family", _scn((fp, 'angles = ["30"]')), "primitives.fence_push.angles")
    c += _scenario("alternate-yes", "family", _scn(("alternate = true", 'alternate = "yes"')),
                   "primitives.fence_push.alternate")
    c += _scenario("sides-up", "family", _add(fp, 'sides = ["up"]'), "primitives.fence_push.sides")
    c += _scenario("support-air", "family", _add(fp, 'support = "air"'), "primitives.fence_push.support")
    c += _scenario("exclude-10deg", "family", _scn(("exclude_equilibria = 1e-4", "exclude_equilibria = 10")),
                   "primitives.fence_push.exclude_equilibria")
    c += _scenario("param-typo", "family", _add(fp, "angel = 3"), "primitives.fence_push.angel")
    c += _scenario("directions-and-angles", "family", _add(fp, "directions = [0]"), "primitives.fence_push")
    c += _scenario("fence-angle-180", "family", _scn((fp + "\nalternate = true",
                                                      "directions = [0]\nfence_angles = [180]")),
                   "primitives.fence_push.fence_angles")
    c += _scenario("fence-length-negative", "family", _add(fp, "fence_length = -1"), "primitives.fence_push.fence_length")
    c += _scenario("final-factors-negative", "family", _scn(("final_factors = [1.6]", "final_factors = [-1]")),
                   "primitives.spiral_herd.final_factors", base=DISK)
    c += _scenario("final-factors-empty", "family", _scn(("final_factors = [1.6]", "final_factors = []")),
                   "must not be empty", base=DISK)
    c += _scenario("center-off-table", "family", _scn(("center = [0, 0]", "center = [50, 0]")),
                   "outside the workspace bounds", base=DISK)
    c += _scenario("center-nan", "family", _scn(("center = [0, 0]", "center = [nan, 0]")),
                   "primitives.spiral_herd.center", base=DISK)
    c += _scenario("margin-negative", "family", _add("final_factors = [1.6]", "margin = -1"),
                   "primitives.spiral_herd.margin", base=DISK)
    c += _scenario("n-directions-0", "family", _scn(("directions = [0, 180]", "n_directions = 0")),
                   "primitives.push_aside.n_directions", base=ASIDE)
    c += _scenario("clearance-0", "family", _add("directions = [0, 180]", "clearance = 0"),
                   "primitives.push_aside.clearance", base=ASIDE)
    c += _scenario("corridor-bowtie", "family", _add("directions = [0, 180]",
                                                     "corridor = [[0, 0], [1, 1], [1, 0], [0, 1]]"),
                   "primitives.push_aside.corridor", base=ASIDE)
    c += _scenario("start-off-table", "family", _add("directions = [0, 180]", "start = [100, 0]"),
                   "outside the workspace bounds", base=ASIDE)
    return c


def report_cases() -> list[Case]:
    c = []
    c += _scenario("alignment-no-orientation", "report", _add("max_time = 20", "[report.fence_alignment]\nfence_angle = 90"),
                   "report.fence_alignment.orientation")
    c += _scenario("alignment-support", "report", _add("max_time = 20", "[report.fence_alignment]\norientation = 15\n"
                                                       "support = 'air'"), "report.fence_alignment.support")
    c += _scenario("unknown-analysis", "report", _add("max_time = 20", "[report.mystery]\nx = 1"), "report.mystery")
    c += _scenario("herding-final-factor", "report", _add("max_time = 20", "[report.spiral_herding]\nfinal_factor = 0.5"),
                   "report.spiral_herding.final_factor", base=DISK)
    c += _scenario("push-aside-betas-empty", "report", _add("max_time = 20", "[report.push_aside]\nbetas = []"),
                   "report.push_aside.betas", base=ASIDE)
    return c


# ------------------------------------------------------------------ options and outputs
def _opt(name, argv_fn, expect="", category="options") -> Case:
    def make(tmp):
        s = tmp / "scenario.toml"
        s.write_text(RECT)
        return argv_fn(tmp, s)
    return Case(f"{category}:{name}", category, make, expect)


def option_cases() -> list[Case]:
    c = [
        _opt("seed-negative", lambda t, s: ["plan", str(s), "--seed", "-1"], "--seed"),
        _opt("seed-word", lambda t, s: ["plan", str(s), "--seed", "abc"], "--seed"),
        _opt("workers-negative", lambda t, s: ["plan", str(s), "--workers", "-1"], "--workers"),
        _opt("unknown-option", lambda t, s: ["plan", str(s), "--fast"], "--fast"),
        _opt("missing-argument", lambda t, s: ["plan"], "Missing argument"),
        _opt("unknown-command", lambda t, s: ["teleport", str(s)], "No such command"),
        _opt("plot-gif", lambda t, s: ["plan", str(s), "--plot", str(t / "x.gif")], "--plot"),
        _opt("out-txt", lambda t, s: ["plan", str(s), "--out", str(t / "x.txt")], "--out"),
        _opt("out-directory", lambda t, s: (t / "d.json").mkdir() or ["plan", str(s), "--out", str(t / "d.json")],
             "is a directory", "outputs"),
        _opt("out-under-a-file", lambda t, s: ["plan", str(s), "--out", str(s / "x.json")], "is a file", "outputs"),
        _opt("out-unwritable", lambda t, s: ["plan", str(s), "--out", "/proc/sensorless-corpus/x.json"], "--out",
             "outputs"),
        _opt("plot-unwritable", lambda t, s: ["plan", str(s), "--plot", "/proc/sensorless-corpus.png"], "--plot",
             "outputs"),
        _opt("out-is-the-scenario", lambda t, s: ["plan", str(s), "--out", str(s.with_suffix(".json"))] if
             s.with_suffix(".json").symlink_to(s) is None else [], "is the input file", "outputs"),
        _opt("show-a-scenario", lambda t, s: ["show", str(s)], "not JSON"),
        _opt("sketch-nan", lambda t, s: ["sketch", "--edge-angle", "nan", "--contact", "0", "1", "--mu-c", "0.2"],
             "--edge-angle"),
        _opt("sketch-polygon-dir", lambda t, s: ["sketch", "--edge-angle", "90", "--contact", "0", "1", "--mu-c", "0.2",
                                                 "--polygon", str(t)], "--polygon"),
        _opt("sketch-polygon-fifo", lambda t, s: ["sketch", "--edge-angle", "90", "--contact", "0", "1", "--mu-c",
                                                  "0.2", "--polygon", str(_fifo(t))], "not a regular file"),
        _opt("sketch-polygon-binary", lambda t, s: ["sketch", "--edge-angle", "90", "--contact", "0", "1", "--mu-c",
                                                    "0.2", "--polygon", str(_bytes(b"\xff\xfe\x00", ".toml")(t))],
             "not UTF-8"),
        _opt("sketch-plot-gif", lambda t, s: ["sketch", "--edge-angle", "90", "--contact", "0", "1", "--mu-c", "0.2",
                                              "--plot", str(t / "x.gif")], "--plot"),
        _opt("locus-contact-inf", lambda t, s: ["locus", "--force-angle", "90", "--contact", "inf", "0"], "--contact"),
        _opt("mu-negative-sketch", lambda t, s: ["sketch", "--edge-angle", "90", "--contact", "0", "1", "--mu-c", "-1"],
             "--mu-c"),
    ]
    return c


# ------------------------------------------------------------------ tampered plan files
def _set(path: str, value):
    """A mutation setting ``path`` (``a.b[0].c``) of the document to ``value``."""
    keys = [int(k) if k.isdigit() else k for k in re.findall(r"[^.\[\]]+", path)]

    def mutate(d):
        x = d
        for k in keys[:-1]:
            x = x[k]
        x[keys[-1]] = value
        return d
    return mutate


def _drop(path: str):
    keys = [int(k) if k.isdigit() else k for k in re.findall(r"[^.\[\]]+", path)]

    def mutate(d):
        x = d
        for k in keys[:-1]:
            x = x[k]
        del x[keys[-1]]
        return d
    return mutate


PLAN_MUTATIONS: list[tuple[str, Callable[[dict], object], str]] = [
    ("unknown-family", _set("steps[0].family", "teleport"), "steps[0].family"),
    ("empty-params", _set("steps[0].params", {}), "steps[0].params"),
    ("missing-param", _drop("steps[0].params.angle"), "steps[0].params.angle"),
    ("extra-param", _set("steps[0].params.speed", 3.0), "steps[0].params.speed"),
    ("param-angle-out-of-range", _set("steps[0].params.angle", 5.0), "steps[0].params.angle"),
    ("param-string", _set("steps[0].params.direction", "west"), "steps[0].params"),
    ("self-intersecting-part", _set("part.polygon", [[-1, -1], [1, 1], [1, -1], [-1, 1]]), "part.polygon"),
    ("two-vertex-part", _set("part.polygon", [[0, 0], [1, 0]]), "part.polygon"),
    ("part-cm-outside", _set("part.polygon", [[1, 1], [2, 1], [2, 2], [1, 2]]), "part.polygon"),
    ("reversed-mu", _set("mu_c", [0.3, 0.1]), "mu_c"),
    ("mu-word", _set("mu_c", [0, "x"]), "mu_c"),
    ("cost-nan-string", _set("steps[0].cost", "nan"), "steps[0].cost"),
    ("cost-negative", _set("steps[0].cost", -1.0), "steps[0].cost"),
    ("plan-cost-inf", _set("cost", "inf"), "cost"),
    ("plan-cost-wrong", _set("cost", 7.0), "cost"),
    ("bound-nan", _set("steps[0].bounds.max_push_distance.value", "nan"), "steps[0].bounds"),
    ("bound-guarantee", _set("steps[0].bounds.max_push_distance.guarantee", "trust-me"), "steps[0].bounds"),
    ("final-moved", _set("final[0].positions", "POINT (500 500)"), "final[0]"),
    ("step-belief-moved", _set("steps[0].belief.positions", "POINT (500 500)"), "steps[0].belief"),
    ("step-orientation-shrunk", _set("steps[0].belief.orientations", [[0.1, 0.1]]), "steps[0].belief"),
    ("final-orientation-wide", _set("final[0].orientations", [[0.0, 3.0]]), "final[0]"),
    ("symmetry-4", _set("symmetry", 4), "symmetry"),
    ("symmetry-0", _set("symmetry", 0), "symmetry"),
    ("symmetry-huge", _set("symmetry", 10**9), "symmetry"),
    ("version-2", _set("version", 2), "version"),
    ("schema-other", _set("schema", "something-else"), "schema"),
    ("bad-wkt", _set("steps[0].belief.positions", "POLYGON ((0 0, 1"), "steps[0].belief.positions"),
    ("bowtie-wkt", _set("steps[0].belief.positions", "POLYGON ((0 0, 1 1, 1 0, 0 1, 0 0))"),
     "steps[0].belief.positions"),
    ("steps-not-list", _set("steps", {"0": 1}), "steps"),
    ("object-index", _set("steps[0].object", 5), "steps[0].object"),
    ("no-steps-but-success", _set("steps", []), "final[0]"),
    ("status-mismatch", _set("status", "no_plan"), "status"),
    ("success-word", _set("success", "yes"), "success"),
    ("arc-too-long", _set("initial[0].orientations", [[0.0, 100.0]]), "initial[0].orientations"),
    ("arc-reversed", _set("initial[0].orientations", [[1.0, 0.5]]), "initial[0].orientations"),
    ("goal-orientations-garbage", _set("goal.orientations", "sideways"), "goal.orientations"),
    ("workspace-bounds-reversed", _set("workspace.bounds", [1, 1, 0, 0]), "workspace.bounds"),
    ("pusher-path-polygon", _set("steps[0].pusher_path", "POLYGON ((0 0, 1 0, 1 1, 0 0))"), "steps[0].pusher_path"),
    ("missing-part", _drop("part"), "part"),
    ("top-level-list", lambda d: [d], "(top level)"),
]


def _extra(cmd: str, tmp: Path) -> list[str]:
    if cmd == "show":
        return ["--plot", str(tmp / "out" / "plan.png")]
    if cmd == "verify":
        return ["--trials", "2", "--workers", "1"]
    return []


def verify_option_cases(make_plan_text: Callable[[], str]) -> list[Case]:
    """``verify`` options past their limits, on a good plan file (nothing may run)."""
    def with_plan(argv_fn):
        def make(tmp):
            p = tmp / "plan.json"
            p.write_text(make_plan_text())
            return ["verify", str(p)] + argv_fn(tmp)
        return make
    return [
        Case("options:verify-trials-1e12", "limits", with_plan(lambda t: ["--trials", str(10**12)]), "--trials"),
        Case("options:verify-trials-0", "options", with_plan(lambda t: ["--trials", "0"]), "--trials"),
        Case("options:verify-seed-negative", "options", with_plan(lambda t: ["--seed", "-1"]), "--seed"),
        Case("options:verify-replay-negative", "options", with_plan(lambda t: ["--replay", "-1"]), "--replay"),
        Case("options:verify-workers-negative", "options", with_plan(lambda t: ["--workers", "-1"]), "--workers"),
        Case("options:verify-animate-avi", "options", with_plan(lambda t: ["--animate", str(t / "x.avi")]),
             "--animate"),
        Case("options:verify-fifo", "file", lambda t: ["verify", str(_fifo(t)), "--trials", "2"], "not a regular file"),
        Case("options:verify-directory", "file", lambda t: ["verify", str(_dir(t))], "is a directory"),
        Case("options:verify-missing", "file", lambda t: ["verify", str(t / "none.json")], "no such file"),
    ]


def plan_cases(make_plan_text: Callable[[], str], commands=("show",)) -> list[Case]:
    """Tampered copies of a real plan (``make_plan_text()`` gives its JSON text)."""
    out = []
    for cmd in commands:
        for name, mutate, frag in PLAN_MUTATIONS:
            def make(tmp, mutate=mutate, cmd=cmd):
                d = json.loads(make_plan_text())
                d = mutate(d)
                p = tmp / "plan.json"
                p.write_text(json.dumps(d))
                return [cmd, str(p)] + _extra(cmd, tmp)
            out.append(Case(f"plan:{name}:{cmd}", "plan-file", make, frag, commands=(cmd,)))
        raw = [
            ("truncated", lambda t: t[: len(t) // 2], "not JSON"),
            ("nan-literal", lambda t: t.replace('"cost": 2.0', '"cost": NaN', 1), "cost"),
            ("nested", lambda t: "[" * 10000 + "]" * 10000, "the limit is 32"),
            ("toml", lambda t: RECT, "not JSON"),
            ("empty", lambda t: "", "not JSON"),
            ("huge", lambda t: " " * (5 * 2**20) + t, "the limit is 4 MiB"),
        ]
        for name, fn, frag in raw:
            def make(tmp, fn=fn, cmd=cmd):
                p = tmp / "plan.json"
                p.write_text(fn(make_plan_text()))
                return [cmd, str(p)] + _extra(cmd, tmp)
            out.append(Case(f"plan:{name}:{cmd}", "plan-file", make, frag, commands=(cmd,)))
        for name, writer, frag in (("directory", _dir, "is a directory"), ("fifo", _fifo, "not a regular file"),
                                   ("non-utf8", _bytes(b'{"schema": "\xff"}', ".json"), "not UTF-8")):
            def make(tmp, writer=writer, cmd=cmd):
                return [cmd, str(writer(tmp))] + _extra(cmd, tmp)
            out.append(Case(f"plan:{name}:{cmd}", "plan-file", make, frag, commands=(cmd,)))
    return out


def scenario_corpus() -> list[Case]:
    return file_cases() + schema_cases() + part_cases() + geometry_cases() + family_cases() + report_cases() + \
        option_cases()
