"""The mutation machinery (verification/mutation.py): mutant generation, and a small sample of
mutants with known outcomes run through the same API (and worker pool) as the full analysis."""
from __future__ import annotations

import sys
from collections import Counter
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from verification import mutation  # noqa: E402

SPEC = REPO / "spec" / "visors"

# id -> (outcome, killed_by). Six mutants that must be killed (one per way of killing: loader,
# three table checks, a formation invariant by counterexample, a step property by counterexample)
# and one known survivor (row 10 is the all-working row: FR decides "no response" on that input
# whatever the row says, so its cells are unobservable).
SAMPLE = {
    "modes.acquire_standby.kind=autonomous": ("rejected_at_load", "loader"),
    "l2.row01.when.7=1": ("killed", "l2.complete"),
    "l2.row03.when.2=-": ("killed", "l2.deterministic"),
    "l2.row01.if_passive=send_switch": ("killed", "l2.role_wellformed"),
    "modes.escape_from_safe.guard=removed": ("killed", "modes.single_cam_per_episode"),
    "modes.arrive_standby.regimes+ground_controlled": ("killed", "modes.no_autonomous_in_ground_regime"),
    "l2.row10.mode=switch_to_safe": ("survived", None),
}


@pytest.fixture(scope="module")
def mutants():
    return mutation.generate(SPEC)


def test_generation_is_complete_and_deterministic(mutants):
    again = mutation.generate(SPEC)
    assert [m.id for m in mutants] == [m.id for m in again]
    assert len({m.id for m in mutants}) == len(mutants)
    fr = yaml.safe_load((SPEC / "fault_response.yaml").read_text())
    modes = yaml.safe_load((SPEC / "modes.yaml").read_text())
    rows, trans = fr["l2_table"]["rows"], modes["transitions"]
    count = Counter(m.family for m in mutants)
    # every character of every pattern to each of the two other values of 1/0/-
    assert count["l2.when"] == sum(2 * len(r["when"]) for r in rows)
    for cell in ("if_active", "if_passive", "mode"):
        assert count[f"l2.{cell}"] == 2 * len(rows)
    n_modes = len(modes["modes"])
    assert count["modes.from"] == count["modes.to"] == (n_modes - 1) * len(trans)
    assert count["modes.kind"] == len(trans)
    assert count["modes.guard"] == 2 * sum("guard" in t for t in trans)
    source = {t["id"]: t["source"] for t in modes["triggers"]}
    same = Counter(source.values())
    assert count["modes.trigger"] == sum(same[source[t["trigger"]]] - 1 for t in trans)


def test_each_mutant_is_one_edit_that_parses(mutants):
    texts = {name: (SPEC / name).read_text() for name in {m.file for m in mutants}}
    for m in mutants:
        new = m.apply(texts[m.file])
        assert new != texts[m.file], m.id
        yaml.load(new, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
        assert m.diff(texts[m.file]).count("\n+") >= 1


@pytest.mark.slow
def test_sample_outcomes(mutants, tmp_path):
    by_id = {m.id: m for m in mutants}
    sample = [by_id[i] for i in SAMPLE]
    results = mutation.run_all(sample, SPEC, jobs=2)
    assert [r.id for r in results] == list(SAMPLE)
    for r in results:
        outcome, killer = SAMPLE[r.id]
        assert (r.outcome, r.killed_by) == (outcome, killer), r
        if outcome == "killed":
            assert r.status == "violated", r
    jpath, mpath = mutation.write_reports(results, sample, tmp_path, SPEC, 1.0, 2)
    md = mpath.read_text()
    assert "## Survivors and judgment" in md and "l2.row10.mode=switch_to_safe" in md
    assert "NOT YET JUDGED" not in md
