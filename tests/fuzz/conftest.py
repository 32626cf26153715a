"""Fixtures for the fuzzer tests: the VISORS spec, and copies of it with one deliberate bug."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from visors_logic import load_spec

REPO = Path(__file__).resolve().parents[2]
VISORS = REPO / "spec" / "visors"


def broken_copy(tmp_path: Path, name: str, file: str, old: str, new: str, count: int = 1) -> Path:
    """spec/visors copied to tmp_path/name with ``old`` (found ``count`` times) replaced by
    ``new`` in ``file``."""
    target = tmp_path / name
    shutil.copytree(VISORS, target)
    path = target / file
    text = path.read_text(encoding="utf-8")
    assert text.count(old) == count, f"{file}: expected {count} x {old!r}"
    path.write_text(text.replace(old, new), encoding="utf-8")
    load_spec(target)  # the bug must survive the loader: the fuzzer is what should catch it
    return target


@pytest.fixture(scope="session")
def spec():
    return load_spec(VISORS)


@pytest.fixture(autouse=True)
def _hypothesis_storage_in_tmp(tmp_path):
    """Hypothesis caches constants under its home even without a database: keep that out of
    the repository for these tests."""
    from hypothesis import configuration

    previous = getattr(configuration, "__hypothesis_home_directory", None)
    configuration.set_hypothesis_home_dir(tmp_path / ".hypothesis")
    yield
    configuration.set_hypothesis_home_dir(previous)
