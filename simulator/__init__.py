"""An independent quasi-static pushing simulator that tries to break the guarantees.

It shares no mechanics with :mod:`primitives`: the instantaneous motion is
derived here from the principle of maximum dissipation (Coulomb friction at
every support point, a Coulomb contact at the pusher), integrated with error
control, and driven by sampled concrete worlds (support distributions and
frictions) to attack every bound the primitives report.
"""
import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
