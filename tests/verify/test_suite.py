"""The proof suite in verification/: every spec gets exactly its expected verdicts."""
import pytest


@pytest.mark.slow
def test_proof_suite_verdicts(tmp_path, repo):
    from verification.suite import run

    assert run(tmp_path, fast=True) == 0
    assert (tmp_path / "spec_visors.json").exists()
    assert (tmp_path / "spec_visors_conops2022.txt").read_text().count("VIOLATED") == 4
