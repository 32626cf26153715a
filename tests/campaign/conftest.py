"""Fixtures of the campaign tests: the repository, its campaigns, a small campaign."""
from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
SMALL = HERE / "campaigns" / "small.yaml"
CONOPS2022 = REPO / "scenarios" / "campaigns" / "conops2022_blackout_cola.yaml"


@pytest.fixture(scope="session")
def small():
    from visors_logic.campaign.model import load_campaign

    return load_campaign(SMALL)


def comparable(records: list[dict]) -> list[dict]:
    """Records without what depends on the machine (wall-clock times)."""
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in sorted(records, key=lambda r: r["index"])]
