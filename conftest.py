"""Shared pytest set-up: the doctests of the packages run from the repository root with the file backend."""
import os
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

ROOT = Path(__file__).resolve().parent


@pytest.fixture(autouse=True)
def _doctest_cwd(request, monkeypatch):
    """Doctests name shipped files relative to the repository root (``scenarios/...``)."""
    if isinstance(request.node, pytest.DoctestItem):
        monkeypatch.chdir(ROOT)
