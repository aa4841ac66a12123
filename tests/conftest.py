import os

import matplotlib

matplotlib.use("Agg")

from hypothesis import HealthCheck, settings

# Deterministic property tests: the same examples on every run and machine.
settings.register_profile(
    "ci", derandomize=True, deadline=None, max_examples=60,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", deadline=None, max_examples=30, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def pytest_collection_modifyitems(config, items):
    """A test marked ``quick`` is a smaller copy of a slow one (fewer cases of the same check, kept able to
    fail): it runs in the fast tier (``-m "not slow"``) only; a run that includes the slow tests runs the
    full-size test instead and deselects the copy."""
    if "not slow" in (config.getoption("markexpr") or ""):
        return
    quick = [it for it in items if it.get_closest_marker("quick") is not None]
    if quick:
        config.hook.pytest_deselected(items=quick)
        items[:] = [it for it in items if it.get_closest_marker("quick") is None]
