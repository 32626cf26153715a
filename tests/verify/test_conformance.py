"""Fast = reference: the runtime (the one step definition over concrete values, with its
shortcuts) equals the same definition evaluated with no shortcut at all - every branch, guards
through the interpreter the proofs use - over the finite control state of one member, for every
single input and the combined inputs one step can carry (verify/conformance.py)."""
import pytest

from visors_logic.verify.conformance import check_conformance


def test_runtime_equals_reference_sampled(visors_spec):
    checked, mismatches = check_conformance(visors_spec, limit=5, stride=211)
    assert checked > 2_000
    assert not mismatches, "\n".join(str(m) for m in mismatches)


@pytest.mark.slow
def test_runtime_equals_reference_dense(visors_spec):
    """Every 16th control state (each state class of bus x app x mode x role x regime x
    variables is hit with several counter values), every input."""
    checked, mismatches = check_conformance(visors_spec, limit=5, stride=16)
    assert checked > 30_000
    assert not mismatches, "\n".join(str(m) for m in mismatches)


def test_conformance_detects_a_wrong_shortcut(visors_spec, monkeypatch):
    """The check is not vacuous: a fast path that gets a guard wrong (accept_when read as
    always true) is caught against the reference."""
    from visors_logic.semantics import member

    original = member.MemberEncoding.guard

    def sloppy(self, expr, env):
        if not self.ops.reference and expr is self.spec.role_switch.accept_when:
            return True
        return original(self, expr, env)

    monkeypatch.setattr(member.MemberEncoding, "guard", sloppy)
    checked, mismatches = check_conformance(visors_spec, limit=1, stride=5)
    assert mismatches


@pytest.mark.slow
def test_runtime_equals_reference_for_the_2022_variant(repo):
    """The variant adds auto-switch, flags and holding; the same check covers them."""
    from visors_logic import load_spec

    checked, mismatches = check_conformance(load_spec(repo / "spec" / "visors_conops2022"),
                                            limit=5, stride=16)
    assert checked > 10_000
    assert not mismatches, "\n".join(str(m) for m in mismatches)
