"""Resource limits on the inputs of the command line, checked before any work starts.

Every file the CLI reads (a scenario, a plan, a support polygon) must be a
regular file (not a directory, a FIFO or a device) of at most
:data:`MAX_FILE_BYTES`, UTF-8 text, nested at most :data:`MAX_NESTING` levels
deep; every polygon has at most :data:`MAX_VERTICES` vertices; a symmetry
order is at most :data:`primitives.geometry.MAX_SYMMETRY`;
``verify --trials`` is at most :data:`MAX_TRIALS`. Past a limit the input is
refused with one line naming the file, the field and the limit (exit 2).

======================  ==========  =============================================
limit                   value       what it guards against
======================  ==========  =============================================
``MAX_FILE_BYTES``      4 MiB       memory and parse time of hostile files
``MAX_NESTING``         32          the parsers' recursion (TOML, JSON)
``MAX_VERTICES``        2000        the mechanics' cost (per polygon)
``MAX_SYMMETRY``        64          orientation sets repeated k times
``MAX_TRIALS``          10⁶         ``verify`` running for days
``MAX_STEPS``           64          steps in a plan file
``MAX_OBJECTS``         64          objects (``[[initial]]``) of a scenario
``MAX_SEARCH_TIME``     86400 s     ``[search] max_time`` (one day)
``MAX_MAGNITUDE``       1e9         any number in a scenario (overflow in the geometry)
======================  ==========  =============================================

Examples
--------
>>> nesting_depth('a = [[1, 2], {b = "[[["}]  # [[[ in a comment', "toml")
2
>>> nesting_depth('{"a": [[1], "]]]"]}', "json")
3
"""
from __future__ import annotations

import os
import re
import stat
from pathlib import Path

from primitives.errors import InputError
from primitives.geometry import MAX_SYMMETRY

__all__ = ["MAX_FILE_BYTES", "MAX_NESTING", "MAX_VERTICES", "MAX_SYMMETRY", "MAX_TRIALS", "MAX_STEPS", "MAX_OBJECTS",
           "MAX_SEARCH_TIME", "MAX_MAGNITUDE",
           "read_text_file", "nesting_depth", "check_nesting"]

MAX_FILE_BYTES = 4 * 1024 * 1024
MAX_NESTING = 32
MAX_VERTICES = 2000
MAX_TRIALS = 1_000_000
MAX_STEPS = 64
MAX_OBJECTS = 64
MAX_SEARCH_TIME = 86400.0
MAX_MAGNITUDE = 1e9


def read_text_file(path, field: str = "(file)", what: str = "file") -> str:
    """The UTF-8 text of ``path``, refusing anything but a regular file of at most ``MAX_FILE_BYTES``.

    The file is checked with ``stat`` before it is opened (opening a FIFO would block), and
    read with a bound (a file growing after the check is still refused).

    Raises
    ------
    InputError
        Naming ``path`` and ``field``: no such file, not a regular file, too large, unreadable,
        not UTF-8.
    """
    src = str(path)
    p = Path(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise InputError(field, "no such file", src) from None
    except OSError as exc:
        raise InputError(field, f"cannot read: {exc.strerror or exc}", src) from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(field, f"is a directory, not a {what}", src)
    if not stat.S_ISREG(st.st_mode):
        raise InputError(field, f"is not a regular file (a FIFO, socket or device); give a {what}", src)
    if st.st_size > MAX_FILE_BYTES:
        raise InputError(field, f"is {st.st_size / 2**20:.1f} MiB; the limit is {MAX_FILE_BYTES // 2**20} MiB", src)
    try:
        with open(p, "rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise InputError(field, f"cannot read: {exc.strerror or exc}", src) from None
    if len(raw) > MAX_FILE_BYTES:
        raise InputError(field, f"is larger than the limit of {MAX_FILE_BYTES // 2**20} MiB", src)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(field, f"is not UTF-8 text (byte {exc.start})", src) from None


_TOML_SKIP = re.compile(r'''"""(?:[^\\]|\\.)*?"""|\'\'\'.*?\'\'\'|"(?:[^"\\\n]|\\.)*"|'[^'\n]*'|#[^\n]*''', re.S)
_JSON_SKIP = re.compile(r'"(?:[^"\\]|\\.)*"', re.S)


def nesting_depth(text: str, syntax: str = "toml") -> int:
    """The deepest nesting of ``[`` and ``{`` in a TOML or JSON text, outside strings and comments."""
    import numpy as np

    bare = (_TOML_SKIP if syntax == "toml" else _JSON_SKIP).sub("", text)
    b = np.frombuffer(bare.encode("utf-8", "replace"), dtype=np.uint8)
    step = np.isin(b, (91, 123)).astype(np.int32) - np.isin(b, (93, 125)).astype(np.int32)
    return int(np.max(np.cumsum(step), initial=0))


def check_nesting(text: str, syntax: str, source: str | None) -> None:
    """Refuse a text nested deeper than ``MAX_NESTING`` (before a recursive parser sees it)."""
    d = nesting_depth(text, syntax)
    if d > MAX_NESTING:
        raise InputError("(file)", f"nested {d} levels deep; the limit is {MAX_NESTING}", source)
