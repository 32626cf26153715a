"""Reproducible installs: constraints.txt pins every package the README's set-up installs.

The README's two commands install with ``-c constraints.txt``; this checks that every
requirement of pyproject.toml (core and every extra) is pinned there to a version its range
admits, so a fresh machine gets the versions CI tested. Regenerate after changing a
dependency: ``.venv/bin/pip freeze --exclude-editable > constraints.txt``.
"""
import re
import tomllib
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[2]


def pins() -> dict[str, Version]:
    out = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        line = line.split("#")[0].strip()
        if line:
            m = re.fullmatch(r"([A-Za-z0-9_.\-]+)==([^\s;]+)", line)
            assert m, f"constraints.txt: not a pin: {line!r}"
            out[canonicalize_name(m.group(1))] = Version(m.group(2))
    return out


def requirements() -> list[Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    reqs = [Requirement(r) for r in project["dependencies"]]
    for extra in project["optional-dependencies"].values():
        reqs += [Requirement(r) for r in extra]
    return [r for r in reqs if canonicalize_name(r.name) != "visors-logic"]


def test_every_requirement_is_pinned_within_its_range():
    pinned = pins()
    for req in requirements():
        name = canonicalize_name(req.name)
        assert name in pinned, f"{req.name} is not in constraints.txt (regenerate it: see the docstring)"
        assert req.specifier.contains(pinned[name], prereleases=True), \
            f"constraints.txt pins {req.name}=={pinned[name]}, outside pyproject's {req.specifier}"


def test_the_readme_installs_with_the_constraints():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    for text in (readme, ci):
        setups = [line for line in text.splitlines() if line.startswith("python3 -m venv .venv")]
        assert len(setups) == 2 and all("pip install -q -c constraints.txt -e " in s for s in setups), setups
