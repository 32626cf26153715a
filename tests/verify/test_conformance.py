"""Model = code: the encoding the proofs use, executed concretely, equals Runtime.step."""
import pytest

from visors_logic.verify.conformance import check_conformance


@pytest.mark.slow
def test_encoding_equals_runtime_exhaustively(visors_spec):
    checked, mismatches = check_conformance(visors_spec, limit=5)
    assert checked > 200_000
    assert not mismatches, "\n".join(str(m) for m in mismatches)


def test_conformance_detects_a_divergent_encoding(visors_spec, monkeypatch):
    """The check is not vacuous: an encoding that forgets the epoch check is caught."""
    from visors_logic.verify import encode

    original = encode.MemberEncoding.step

    def sloppy(self, s, inp):
        inp = dict(inp)
        inp["inbox"] = [(v, self.ops.add(s["epoch"], self.ops.int(1)), flag) for v, _, flag in inp["inbox"]]
        return original(self, s, inp)

    monkeypatch.setattr(encode.MemberEncoding, "step", sloppy)
    checked, mismatches = check_conformance(visors_spec, limit=1)
    assert mismatches


@pytest.mark.slow
def test_encoding_equals_runtime_for_the_2022_variant(repo):
    """The variant adds auto-switch, flags and holding; the same check covers them."""
    from visors_logic import load_spec

    checked, mismatches = check_conformance(load_spec(repo / "spec" / "visors_conops2022"),
                                            limit=5, stride=4)
    assert checked > 50_000
    assert not mismatches, "\n".join(str(m) for m in mismatches)
