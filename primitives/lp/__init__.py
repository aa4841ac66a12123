"""LP solvers: HiGHS (through ``highspy``) and a five-row simplex for the force-interval LPs.

:mod:`.small` dispatches each force-interval LP to the compiled tableau
(:mod:`._tableau`) when it is built, else to its Python reference
(:mod:`.tableau`); both solve the LP that :mod:`.columns` assembles.
"""
import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
