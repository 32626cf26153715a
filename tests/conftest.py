"""Shared fixtures: the VISORS spec loaded once per test session."""
from __future__ import annotations

from pathlib import Path

import pytest

from visors_logic import Runtime, load_spec

REPO = Path(__file__).resolve().parent.parent
VISORS = REPO / "spec" / "visors"


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def visors_spec():
    return load_spec(VISORS)


@pytest.fixture(scope="session")
def runtime(visors_spec):
    return Runtime(visors_spec)
