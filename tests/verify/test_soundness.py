"""A verdict must never lie: deliberately false properties come out violated, true ones proved.

Every engine path is exercised: Houdini (proved), k-induction with its base case (proved, and a
false property whose step case holds), the one-step check of step properties, BMC (violated,
shortest counterexample), bounded and unknown. The false properties are written in the spec's
own ``properties.yaml`` language; each counterexample is replayed on the runtime's
``Runtime.step`` (the code the agents fly) and the property is evaluated again there, by the
expression language's Python interpreter on the runtime states.

The expected depths are facts of the spec, not of the prover:
* at launch the bus is in Launch and the app is down; only a ground command enters FRP
  ([FM] Figure 4: "there are no autonomous transitions into FRP"), so the app runs after 1 step;
* roles are set by the ground only while the app runs, so a role needs 2 steps;
* a CAM needs the app (1), a role (2), autonomy (3) and a collision risk (4); the ground's
  "resume standby" comes after the CAM is complete ([CONOPS] Figure 12), so a member that flew a
  CAM is in Standby at step 5 at the earliest.
"""
from __future__ import annotations

from pathlib import Path

import pytest
import z3

from visors_logic.semantics.member import MemberEncoding
from visors_logic.semantics.ops import PyOps
from visors_logic.spec.load import load_spec
from visors_logic.verify import engine
from visors_logic.verify.observe import Observer
from visors_logic.verify.prove import Options, Prover, select
from visors_logic.verify.replay import observe, replay

from spec_helpers import spec_with_properties

# (id, kind, expression, depth of the shortest counterexample)
FALSE = [
    ("false.constant", "always", "false", 0),
    ("false.initially", "always", "dsc.epoch >= 1", 0),
    ("false.after_1", "always", "not dsc.running", 1),
    ("false.after_2", "always", "dsc.role != 'active'", 2),
    ("false.after_5", "always", "not (dsc.cams >= 1 and dsc.mode == 'standby')", 5),
    ("false.user_cam", "always", "dsc.mode != 'escape'", None),
    # Only a reboot makes the app start with an epoch: the first boot has the initial epoch 0,
    # and an epoch is assigned only to running software (roles.yaml: kept in non-volatile memory).
    ("false.after_reboot", "step", "not (not dsc.running and next(dsc.running) and dsc.epoch >= 1)", None),
    # An accepted handover leaves the link, unless the link duplicated it: in autonomy a member
    # becomes active only by accepting a handover from a remote that has already demoted itself
    # (and so sends nothing else).
    ("false.duplicated_message", "step",
     "(dsc.autonomous and dsc.role != 'active' and next(dsc.role) == 'active') "
     "implies next(link.osc_to_dsc.in_flight) < link.osc_to_dsc.in_flight", None),
]
TRUE = [
    ("true.constant", "always", "true"),
    ("true.epoch_nonnegative", "always", "dsc.epoch >= 0 and osc.epoch >= 0"),
    ("true.stopped_is_passive", "always", "dsc.running or dsc.role == 'passive'"),
    ("true.step_epoch_monotone", "step", "next(dsc.epoch) >= dsc.epoch"),
]


def _spec_with(tmp: Path, repo: Path, entries, link: dict | None = None) -> Path:
    return spec_with_properties(tmp / "spec", [e[:3] for e in entries], link)


@pytest.fixture(scope="module")
def results(tmp_path_factory, repo):
    spec = load_spec(_spec_with(tmp_path_factory.mktemp("sound"), repo, FALSE + TRUE))
    prover = Prover(spec, Options(assumption_checks=False, bmc_depth=8))
    names = [e[0] for e in FALSE + TRUE]
    return spec, {r.name: r for r in prover.run(select(names, prover.catalogue))}


@pytest.mark.parametrize("name,kind,text,depth", FALSE, ids=[e[0] for e in FALSE])
def test_false_property_is_violated_and_replays(results, name, kind, text, depth):
    spec, by = results
    r = by[name]
    assert r.status == "violated", (r.status, r.method, r.detail)
    cex = r.counterexample
    k = cex["failing_step"]
    if depth is not None:
        assert k == depth
    rep = replay(spec, cex)
    assert rep.reproduced, rep.mismatches
    # The same property, evaluated by the Python interpreter on the runtime's states.
    prop = next(p for p in spec.properties if p.id == name)
    envs = observe(spec, cex, rep)
    obs = Observer(spec, MemberEncoding(spec, PyOps()))
    if kind == "always":
        assert obs.holds(prop, envs[k]) is False
        assert all(obs.holds(prop, e) is True for e in envs[:k])  # shortest: fine before
    else:
        assert obs.holds(prop, envs[k], envs[k + 1]) is False


def test_reboot_counterexample_reboots(results):
    spec, by = results
    cex = by["false.after_reboot"].counterexample
    ups = [s["members"][0]["app_running"] for s in cex["steps"]]
    assert True in ups and ups[ups.index(True):].count(False) >= 1  # up, then down, then up
    assert ups[cex["failing_step"] + 1] is True


def test_duplicate_counterexample_duplicates(results):
    spec, by = results
    cex = by["false.duplicated_message"].counterexample
    k = cex["failing_step"]
    delivered = next(e for e in cex["steps"][k]["inputs"] if e["id"] == "dsc")["delivered"]
    before = {s["slot"]: s["epoch"] for s in cex["steps"][k]["links"][1]["in_flight"]}
    after = {s["slot"]: s["epoch"] for s in cex["steps"][k + 1]["links"][1]["in_flight"]}
    assert any(slot in after and after[slot] == before[slot] for slot in delivered), \
        "the accepted handover must still be in flight after its delivery"


def test_duplicated_message_property_holds_without_duplication(tmp_path, repo):
    entry = next(e for e in FALSE if e[0] == "false.duplicated_message")
    spec = load_spec(_spec_with(tmp_path, repo, [entry], link={"duplicate": False}))
    assert spec.link.duplicate is False
    prover = Prover(spec, Options(assumption_checks=False, bmc_depth=6))
    [r] = prover.run(select([entry[0]], prover.catalogue))
    assert r.status in ("proved", "bounded"), (r.status, r.detail)


@pytest.mark.parametrize("name,kind,text", TRUE, ids=[e[0] for e in TRUE])
def test_true_property_is_proved(results, name, kind, text):
    _, by = results
    r = by[name]
    assert r.status == "proved", (r.status, r.method, r.detail)
    assert r.depth is None


# ---------------------------------------------------------------- the engines on a toy system

class Toy:
    """A one-variable transition system with the FormationModel interface the engines use:
    x' = 1 - x for x in {0, 1}, 5 -> 6, other values stay; x starts at 0."""

    assumption_ids: tuple[str, ...] = ()

    class F:
        def __init__(self, i):
            self.x = z3.Int(f"x@{i}")

    def frame(self, i):
        return Toy.F(i)

    def add_inputs(self, f, i):
        pass

    def init(self, f):
        return f.x == 0

    def trans(self, f, g):
        x = f.x
        return g.x == z3.If(x == 0, 1, z3.If(x == 1, 0, z3.If(x == 5, 6, x))), []

    def assumptions(self, f, only=None):
        return {}


def test_k_induction_needs_its_base_case():
    m = Toy()
    # The constant false: no state satisfies it, so every step case holds vacuously.
    r = engine.k_induction(m, {}, lambda M, f: z3.BoolVal(False), 3)
    assert r.k is None and r.base_violation is not None and r.base_violation.failing_step == 0
    # x not in {0, 1}: such states stay or go 5 -> 6, so it is 1-inductive; false initially.
    r = engine.k_induction(m, {}, lambda M, f: z3.And(f.x != 0, f.x != 1), 3)
    assert r.k is None and r.base_violation is not None


def test_k_induction_proves_a_two_inductive_property():
    m = Toy()
    p = lambda M, f: f.x != 6  # noqa: E731  (5 -> 6 breaks 1-induction; 5 has no predecessor)
    assert engine.k_induction(m, {}, p, 1).k is None
    r = engine.k_induction(m, {}, p, 3)
    assert r.k == 2 and r.base_violation is None


def test_houdini_keeps_only_initial_and_inductive():
    m = Toy()
    h = engine.houdini(m, {"range": lambda M, f: z3.And(f.x >= 0, f.x <= 1),
                           "false": lambda M, f: z3.BoolVal(False),
                           "not6": lambda M, f: f.x != 6})
    # x != 6 alone is not inductive (5 -> 6), but relative to the range lemma it is.
    assert h.kept == ["range", "not6"]
    assert h.dropped == {"false": "does not hold initially"}
    alone = engine.houdini(m, {"not6": lambda M, f: f.x != 6})
    assert alone.kept == [] and alone.dropped["not6"] == "not inductive"


def test_bmc_finds_the_shortest_counterexample_and_reports_bounded():
    m = Toy()
    found = engine.bmc_search(m, lambda u, i: u.frame(i).x == 1, 5)
    assert found.trace is not None and found.trace.failing_step == 1
    none = engine.bmc_search(m, lambda u, i: u.frame(i).x == 6, 5)
    assert none.trace is None and none.complete


def test_bmc_unknown_is_not_bounded(monkeypatch):
    class Undecided(z3.Solver):
        def check(self, *a):
            return z3.unknown
    monkeypatch.setattr(engine, "_solver", lambda timeout_ms: Undecided())
    found = engine.bmc_search(Toy(), lambda u, i: u.frame(i).x == 6, 3)
    assert found.trace is None and not found.complete and found.undecided == [0, 1, 2, 3]
    r = engine.k_induction(Toy(), {}, lambda M, f: f.x != 6, 3)
    assert r.k is None  # an undecided step case never proves


def test_prover_reports_unknown_when_the_solver_cannot_decide(monkeypatch, repo, tmp_path):
    spec = load_spec(_spec_with(tmp_path, repo, [FALSE[2]]))
    prover = Prover(spec, Options(assumption_checks=False, bmc_depth=2))

    class Undecided(z3.Solver):
        def check(self, *a):
            return z3.unknown
    from visors_logic.verify import pdr
    monkeypatch.setattr(engine, "_solver", lambda timeout_ms: Undecided())
    monkeypatch.setattr(pdr, "spacer", lambda *a, **k: pdr.PDRResult("unknown", 0.0, "timeout"))
    [r] = prover.run(select([FALSE[2][0]], prover.catalogue))
    assert r.status == "unknown"
    assert [e["verdict"] for e in r.engines] == ["not proved", "unknown"]


# ---------------------------------------------------------------- Spacer (PDR), no templates

@pytest.mark.slow
def test_spacer_proves_what_the_lemma_templates_cannot(tmp_path, repo):
    """Both members never fly a CAM in the same episode: true (only the active member flies one,
    and a handover needs the remote's state of health), but not inductive over the generated
    lemmas, so Houdini + k-induction fail and only Spacer's own invariant proves it."""
    entry = ("true.one_cam_per_formation_episode", "always", "not (dsc.cams >= 1 and osc.cams >= 1)")
    spec = load_spec(_spec_with(tmp_path, repo, [entry]))
    # Generous solver budgets: a verdict, not a time, is what is tested (CI may be loaded).
    prover = Prover(spec, Options(assumption_checks=False, bmc_depth=4, spacer_timeout_ms=900_000))
    [r] = prover.run(select([entry[0]], prover.catalogue))
    assert r.status == "proved" and r.method.startswith("spacer"), (r.status, r.method, r.detail)
    assert [e["engine"] for e in r.engines] == ["houdini", "spacer"]
    assert r.engines[0]["verdict"] == "not proved"
    # Without Spacer the same property is only bounded: the report must say so, not "proved".
    prover = Prover(spec, Options(assumption_checks=False, bmc_depth=4, engines=("houdini",)))
    [r] = prover.run(select([entry[0]], prover.catalogue))
    assert r.status == "bounded" and r.depth == 4


def test_spacer_finds_a_violation_beyond_the_bmc_depth(tmp_path, repo):
    entry = next(e for e in FALSE if e[0] == "false.after_5")
    spec = load_spec(_spec_with(tmp_path, repo, [entry]))
    prover = Prover(spec, Options(assumption_checks=False, bmc_depth=3, spacer_timeout_ms=900_000))
    [r] = prover.run(select([entry[0]], prover.catalogue))
    assert r.status == "violated" and r.method == "spacer (PDR)", (r.status, r.method, r.detail)
    assert "beyond the BMC depth 3" in r.detail


def test_engines_that_disagree_give_unknown(tmp_path, repo, monkeypatch):
    from visors_logic.verify import pdr
    entry = TRUE[1]
    spec = load_spec(_spec_with(tmp_path, repo, [entry]))
    monkeypatch.setattr(pdr, "spacer", lambda *a, **k: pdr.PDRResult("violated", 0.0, "planted bug"))
    prover = Prover(spec, Options(assumption_checks=False, all_engines=True))
    [r] = prover.run(select([entry[0]], prover.catalogue))
    assert r.status == "unknown" and r.method == "engines disagree" and "bug" in r.detail


@pytest.mark.slow
def test_all_engines_agree_on_the_visors_formation_invariant(repo):
    spec = load_spec(repo / "spec" / "visors")
    prover = Prover(spec, Options(assumption_checks=False, all_engines=True, vacuity=False,
                                  spacer_timeout_ms=900_000))
    [r] = prover.run(select(["regimes.offnominal_roles"], prover.catalogue))
    assert r.status == "proved"
    assert {e["engine"]: e["verdict"] for e in r.engines} == {"houdini": "proved", "spacer": "proved"}
