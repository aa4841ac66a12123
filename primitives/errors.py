"""Errors raised for bad input.

Every error names *where* the bad value came from (a file, if any), *which*
field it is, and *why* it is rejected, so that the CLI can print one line and
exit with status 2 instead of a traceback.
"""
from __future__ import annotations

__all__ = ["InputError"]


class InputError(ValueError):
    """A value given by the user is unusable.

    Parameters
    ----------
    field : str
        Dotted path of the offending argument or scenario field, e.g.
        ``"part.polygon"`` or ``"mu_c"``.
    reason : str
        Human-readable reason, e.g. ``"polygon is self-intersecting"``.
    source : str, optional
        The file the value came from, if any.

    Examples
    --------
    >>> e = InputError("mu_c", "must be non-negative, got -0.1")
    >>> str(e)
    'mu_c: must be non-negative, got -0.1'
    >>> str(e.with_source("scenarios/x.toml"))
    'scenarios/x.toml: mu_c: must be non-negative, got -0.1'
    >>> import pickle
    >>> pickle.loads(pickle.dumps(e.with_source("x.toml"))).field
    'mu_c'
    """

    def __init__(self, field: str, reason: str, source: str | None = None):
        self.field = field
        self.reason = reason
        self.source = source
        prefix = f"{source}: " if source else ""
        super().__init__(f"{prefix}{field}: {reason}")

    def __reduce__(self):
        # rebuilt from its fields, so that an error raised in a worker process reaches the caller as itself
        return (type(self), (self.field, self.reason, self.source))

    def with_source(self, source: str) -> InputError:
        """Return a copy of this error that names ``source`` as its file."""
        return InputError(self.field, self.reason, source)

    def under(self, prefix: str) -> InputError:
        """Return a copy whose field is nested below ``prefix``."""
        field = f"{prefix}.{self.field}" if prefix else self.field
        return InputError(field, self.reason, self.source)
