"""Atomic output files.

Every file the project writes (plans, JSON reports, figures) goes through
:func:`atomic_write`: the bytes go to a temporary file in the destination
directory, are flushed and fsynced, and then replace the destination with
:func:`os.replace`. Readers see the old file or the new one, never half of one,
and an error leaves an existing file untouched.
"""
from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path

from primitives.errors import InputError

__all__ = ["atomic_write", "save_figure", "check_output_path", "figure_format"]

FIGURE_FORMATS = ("png", "svg")


def atomic_write(path, data) -> Path:
    """Write ``data`` (str or bytes) to ``path`` atomically, creating missing parent directories.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = tempfile.mkdtemp()
    >>> p = atomic_write(pathlib.Path(d) / "sub" / "x.txt", "hello")
    >>> p.read_text()
    'hello'
    """
    p = Path(path)
    d = p.parent if str(p.parent) else Path(".")
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError("output", f"cannot create directory {str(d)!r}: {exc.strerror}", str(path)) from None
    if p.is_dir():
        raise InputError("output", "is a directory", str(path))
    mode = "wb" if isinstance(data, (bytes, bytearray)) else "w"
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=str(d))
    except OSError as exc:
        raise InputError("output", f"cannot write in {str(d)!r}: {exc.strerror or exc}", str(path)) from None
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600 files; give outputs the usual permissions
    try:
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": "utf-8"})) as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, p)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return p


def check_output_path(path, field: str, suffixes: tuple[str, ...] | None = None, inputs=()) -> Path:
    """Check, before any work, that ``path`` can be written by :func:`atomic_write`.

    The path must not be a directory or another non-regular file, nor one of ``inputs``; its
    suffix must be one of ``suffixes`` (if given); its nearest existing ancestor must be a
    writable directory (probed by creating and removing a temporary file there). Nothing is
    left behind: missing directories are created only when the file is written.

    Raises
    ------
    InputError
        Naming ``field`` and ``path``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> check_output_path(d / "new" / "plan.json", "--out") == d / "new" / "plan.json"
    True
    >>> check_output_path(d, "--out")
    Traceback (most recent call last):
    ...
    primitives.errors.InputError: ...: --out: is a directory
    """
    p = Path(path)
    src = str(path)
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise InputError(field, f"must end in {' or '.join(suffixes)}, got {p.suffix or 'no suffix'!r}", src)
    if p.is_dir():
        raise InputError(field, "is a directory", src)
    if p.exists() and not p.is_file():
        raise InputError(field, "exists and is not a regular file", src)
    for q in inputs:
        try:
            if q is not None and p.exists() and Path(q).exists() and os.path.samefile(p, q):
                raise InputError(field, f"is the input file {str(q)!r}; it would be overwritten", src)
        except OSError:
            pass
    d = p.parent if str(p.parent) else Path(".")
    while not d.exists():
        if d.parent == d:
            break
        d = d.parent
    if not d.is_dir():
        raise InputError(field, f"cannot create the directory: {str(d)!r} is a file", src)
    try:
        fd, tmp = tempfile.mkstemp(prefix=".sensorless-probe.", dir=str(d))
    except OSError as exc:
        raise InputError(field, f"cannot write in {str(d)!r}: {exc.strerror or exc}", src) from None
    os.close(fd)
    os.unlink(tmp)
    return p


def figure_format(path, field: str = "--plot") -> str:
    """The figure format named by ``path``'s suffix (``png`` or ``svg``), or an InputError."""
    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in FIGURE_FORMATS:
        raise InputError(field, f"figure format must be .png or .svg, got {Path(path).suffix or 'no suffix'!r}",
                         str(path))
    return fmt


def save_figure(fig, path, *, close: bool = True, **savefig_kw) -> Path:
    """Render a matplotlib figure to memory, then write it to ``path`` atomically."""
    fmt = figure_format(path)
    buf = io.BytesIO()
    savefig_kw.setdefault("dpi", 130)
    try:
        fig.savefig(buf, format=fmt, **savefig_kw)
    finally:
        if close and fig.canvas.manager is not None:    # a figure pyplot manages (a bare Figure has none)
            import matplotlib.pyplot as plt

            plt.close(fig)
    return atomic_write(path, buf.getvalue())
