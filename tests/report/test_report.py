"""``visors-logic report``: one self-contained HTML page, checked in a real headless browser.

The page is opened by Chromium (``/usr/bin/chromium``, driven by playwright's Python package;
no ``playwright install``): it must render, every image must decode, no console error may be
logged and nothing may be fetched from outside the file. Its content is checked against the
spec and the proofs independently: the L2 table against the spec's rows, the verdicts against
``verification/expected.yaml`` (the 2022 ConOps design lets both members be active: [CONOPS]
chief auto-switch; README "Two published designs, compared by proof").
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"]


def _browser_or_skip():
    playwright = pytest.importorskip("playwright.sync_api", reason="playwright (PyPI) is not installed")
    if not os.path.exists(CHROMIUM):
        if os.environ.get("CI"):
            pytest.fail(f"{CHROMIUM} is missing in CI (.ci/run installs chromium)")
        pytest.skip(f"{CHROMIUM} is not installed (apt-get install chromium)")
    return playwright


@pytest.fixture(scope="module")
def page_file(tmp_path_factory, repo) -> tuple[Path, int]:
    out = tmp_path_factory.mktemp("report") / "report.html"
    cmd = [sys.executable, "-m", "visors_logic", "--quiet", "report", "spec/visors_conops2022",
           "--only", "l2.complete", "regimes.offnominal_roles", "--no-assumption-checks",
           "--scenarios", "scenarios/visors/collision_risk_cam.yaml", "--dynamics", "roe", "--out", str(out)]
    proc = subprocess.run(cmd, cwd=repo, capture_output=True, text=True, timeout=900)
    assert proc.returncode in (0, 1), proc.stderr
    return out, proc.returncode


@pytest.mark.slow
def test_page_renders_in_chromium_without_errors(page_file):
    sync_api = _browser_or_skip()
    path, _ = page_file
    console, failed, external = [], [], []
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page()
            page.on("console", lambda m: console.append(m) if m.type == "error" else None)
            page.on("pageerror", lambda e: console.append(e))
            page.on("requestfailed", lambda r: failed.append(r.url))
            page.on("request", lambda r: external.append(r.url) if not r.url.startswith(("file:", "data:")) else None)
            page.goto(path.as_uri(), wait_until="load")
            images = page.eval_on_selector_all(
                "img", "els => els.map(e => [e.complete, e.naturalWidth, e.naturalHeight, e.alt])")
            svgs = page.eval_on_selector_all(".diagram svg", "els => els.map(e => e.getBBox().width)")
            title = page.title()
            body = page.inner_text("body")
            rows = page.eval_on_selector_all("#l2 tbody tr", "els => els.length")
        finally:
            browser.close()
    assert console == [] and failed == [] and external == []
    assert images and all(ok and w > 0 and h > 0 for ok, w, h, _ in images), images
    assert len(images) >= 4  # the scenario's plots
    if shutil.which("dot"):
        assert len(svgs) == 4 and all(w > 0 for w in svgs)  # modes, bus, regimes, L2 decision
    assert "visors_conops2022" in title
    assert "Counterexample" in body and "property fails at step" in body
    from visors_logic.spec.load import load_spec
    spec = load_spec(Path(__file__).resolve().parents[2] / "spec" / "visors_conops2022")
    assert rows == len(spec.fault_response.l2.rows)


@pytest.mark.slow
def test_page_verdicts_match_the_expected_suite(page_file, repo):
    path, code = page_file
    text = path.read_text(encoding="utf-8")
    expected = yaml.safe_load((repo / "verification" / "expected.yaml").read_text())["specs"]["spec/visors_conops2022"]
    for name in ("l2.complete", "regimes.offnominal_roles"):
        want = "violated" if name in expected.get("violated", []) else expected["default"]
        m = re.search(rf'id="p-{re.escape(name)}"><h3>[^<]*&mdash; <span class="\w+">(\w+)</span>', text)
        assert m and m.group(1) == want, name
    assert code == 1  # a violated property is a finding
    assert "<script" not in text and "http://" not in text.replace("http://www.w3.org", "")
    assert "https://" not in text
