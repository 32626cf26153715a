"""A generic compiler: spec/visors with every mode, member, status and channel id renamed.

ISSUE 8 item 3: no backend may name a mission's mode, member, status or channel id; what a
backend needs to know about an id is declared in the spec (``meaning:``, ``mirror:``). So a
consistent rename of every such id must change nothing but the names: ``check`` passes, ``prove``
gives the same verdict for every property (the property names are not renamed), ``decide``
gives the same answers with the names renamed, and ``generate`` writes the same files up to the
names.

The rename is a mechanical rewrite of the YAML text written here, independently of the code
under test: every whole-word occurrence of an id becomes an opaque new id (``m1``, ``s07``,
``c12``, ``sc1`` - no part of the old name survives, so no naming convention such as
``*_local``/``*_remote`` can carry over), except where the word is a fixed word of the spec
language rather than an id: the value of ``meaning:``, and the fault-response vocabulary
(``if_active:``/``if_passive:``/``response:`` of L3 and the L2 rows' ``mode:``; "escape" is
both the mode id and the L3 response). The ids to rename are read from the YAML with a plain
YAML parser, not from the loader.
"""
from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest
import yaml

from visors_logic.cli import main

REPO = Path(__file__).resolve().parent.parent
VISORS = REPO / "spec" / "visors"

# Keys whose value is a word of the spec language, never an id (spec/schema: meaning enums,
# the L3 responses, the L2 mode responses).
VOCABULARY_KEYS = ("meaning", "if_active", "if_passive", "response", "mode")
_VOCAB_BEFORE = re.compile(r"\b(?:" + "|".join(VOCABULARY_KEYS) + r"):\s*['\"]?$")


def rename_map(spec: Path) -> dict[str, str]:
    """old id -> new opaque id, for every mode, spacecraft, status and channel."""
    def doc(name: str) -> dict:
        return yaml.safe_load((spec / name).read_text())
    modes = [m["id"] for m in doc("modes.yaml")["modes"]]
    members = [s["id"] for s in doc("mission.yaml")["spacecraft"]]
    monitors = doc("monitors.yaml")
    statuses = [s["id"] for s in monitors["statuses"]]
    channels = [c["id"] for c in monitors["channels"]]
    out: dict[str, str] = {}
    out.update({old: f"m{i}" for i, old in enumerate(modes, 1)})
    out.update({old: f"sc{i}" for i, old in enumerate(members, 1)})
    out.update({old: f"s{i:02d}" for i, old in enumerate(statuses, 1)})
    out.update({old: f"c{i:02d}" for i, old in enumerate(channels, 1)})
    assert len(set(out.values())) == len(out) == len(modes) + len(members) + len(statuses) + len(channels)
    return out


def rename_text(text: str, names: dict[str, str]) -> str:
    """Every whole-word id in ``text`` renamed, except fixed words after a vocabulary key."""
    alternatives = "|".join(sorted(map(re.escape, names), key=len, reverse=True))
    pattern = re.compile(r"\b(" + alternatives + r")\b")

    def one(m: re.Match) -> str:
        line_start = text.rfind("\n", 0, m.start()) + 1
        if _VOCAB_BEFORE.search(text[line_start:m.start()]):
            return m.group(0)
        return names[m.group(1)]
    return pattern.sub(one, text)


def renamed_copy(tmp_path: Path) -> tuple[Path, Path, dict[str, str]]:
    original = tmp_path / "original" / "spec"
    shutil.copytree(VISORS, original)
    names = rename_map(original)
    renamed = tmp_path / "renamed" / "spec"
    renamed.mkdir(parents=True)
    for path in sorted(original.glob("*.yaml")):
        (renamed / path.name).write_text(rename_text(path.read_text(), names))
    return original, renamed, names


def run(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def copies(tmp_path_factory):
    return renamed_copy(tmp_path_factory.mktemp("rename"))


def test_the_rewrite_renames_every_id_and_no_vocabulary(copies):
    original, renamed, names = copies
    for path in renamed.glob("*.yaml"):
        text = path.read_text()
        for old in names:
            # an old id survives only as a fixed word after a vocabulary key
            for m in re.finditer(rf"\b{re.escape(old)}\b", text):
                line = text[text.rfind("\n", 0, m.start()) + 1:m.start()]
                assert _VOCAB_BEFORE.search(line), (path.name, old, line)
    props = [p["id"] for p in yaml.safe_load((renamed / "properties.yaml").read_text())["properties"]]
    assert props == [p["id"] for p in yaml.safe_load((original / "properties.yaml").read_text())["properties"]]


def test_check_passes(copies, capsys):
    _original, renamed, _names = copies
    code, out, err = run(capsys, "check", renamed)
    assert code == 0, err
    code, out, err = run(capsys, "check", renamed, "--format", "json")
    assert code == 0 and json.loads(out)["valid"], err


def _situations(names: dict[str, str]):
    """decide arguments (in the original's names): every mode, regime and role, healthy and
    with a collision risk; and in each autonomous regime, each status flipped on its own."""
    spec = yaml.safe_load((VISORS / "monitors.yaml").read_text())
    modes = [m["id"] for m in yaml.safe_load((VISORS / "modes.yaml").read_text())["modes"]]
    regimes = [r["id"] for r in yaml.safe_load((VISORS / "regimes.yaml").read_text())["regimes"]]
    roles = [r["id"] for r in yaml.safe_load((VISORS / "roles.yaml").read_text())["roles"]]
    statuses = [(s["id"], s["polarity"]) for s in spec["statuses"]]
    risk = next(s for s, p in statuses if s == "collision_risk")
    for mode in modes:
        for regime in regimes:
            for role in roles:
                yield [role, mode, regime, []]
                yield [role, mode, regime, [f"{risk}=1"]]
    for regime in regimes[1:]:
        for role in roles:
            for status, polarity in statuses:
                flipped = "0" if polarity == "working" else "1"
                yield [role, "science", regime, [f"{status}={flipped}"]]


def _decide(capsys, spec: Path, role, mode, regime, flips, names=None) -> dict:
    def n(x: str) -> str:
        return names.get(x, x) if names else x
    argv = ["decide", spec, "--role", role, "--mode", n(mode), "--regime", regime, "--json"]
    for f in flips:
        status, value = f.split("=")
        argv += ["--status", f"{n(status)}={value}"]
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    return json.loads(out)


def _rename_decision(value: dict, names: dict[str, str]) -> dict:
    """The original's decide output with the ids renamed: the mode in ``after``, the status and
    subsystem ids in ``reason`` and ``subsystem_action`` (the response words stay)."""
    out = dict(value)
    out["after"] = {k: names.get(v, v) if isinstance(v, str) else v for k, v in value["after"].items()}
    vocab = {"escape", "switch_to_safe", "revert_to_standby", "no_mode_switch"}
    words = {k: v for k, v in names.items() if k not in vocab}
    out["reason"] = rename_text(value["reason"], words)
    out["rule"] = rename_text(value["rule"], words) if value["rule"] else value["rule"]
    if value["subsystem_action"]:
        out["subsystem_action"] = {k: rename_text(v, words) if isinstance(v, str) else v
                                   for k, v in value["subsystem_action"].items()}
    return out


@pytest.mark.slow
def test_decide_gives_the_same_answers_renamed(copies, capsys):
    original, renamed, names = copies
    count = 0
    for role, mode, regime, flips in _situations(names):
        want = _rename_decision(_decide(capsys, original, role, mode, regime, flips), names)
        got = _decide(capsys, renamed, role, mode, regime, flips, names)
        assert got == want, (role, mode, regime, flips)
        count += 1
    assert count > 100


_TOKEN = re.compile(r"[A-Za-z0-9_]+|\s+|.")
_HASH = re.compile(r"^[0-9a-f]{16,64}$")


def same_up_to_names(a: str, b: str, names: dict[str, str], seen: dict, where: str) -> None:
    """``b`` is ``a`` with names renamed: the same token stream, where every token that differs
    holds an old id (as itself, upper-cased, or inside a longer identifier such as
    ``VISORS_TRANSFER_TARGET_SCIENCE``), an id renames to its new id, and the renaming of
    tokens is one-to-one across all the files (``seen``). Hashes of the spec text may differ,
    and whitespace is not compared."""
    # whitespace is not compared: the generators wrap and align by the names' lengths
    ta = [t for t in _TOKEN.findall(a) if not t.isspace()]
    tb = [t for t in _TOKEN.findall(b) if not t.isspace()]
    forward, backward = seen.setdefault("forward", {}), seen.setdefault("backward", {})
    for i, (x, y) in enumerate(zip(ta, tb)):
        if x == y or (_HASH.match(x) and _HASH.match(y)):
            continue
        context = " ".join(ta[max(0, i - 8):i + 8])
        assert any(old in x.lower() for old in names), (where, x, y, context)
        if x in names:
            assert y == names[x], (where, x, y, context)
        elif x.isupper() and x.lower() in names:
            assert y == names[x.lower()].upper(), (where, x, y, context)
        assert forward.setdefault(x, y) == y and backward.setdefault(y, x) == x, (where, x, y, context)
    assert len(ta) == len(tb), (where, " ".join(ta[len(tb):][:20]) or " ".join(tb[len(ta):][:20]))


@pytest.mark.slow
def test_generate_writes_the_same_files_up_to_the_names(copies, capsys, tmp_path):
    original, renamed, names = copies
    a, b = tmp_path / "a", tmp_path / "b"
    for spec, out in ((original, a), (renamed, b)):
        code, _out, err = run(capsys, "generate", spec, "--out", out, "--no-svg", "--quiet")
        assert code == 0, err
    files_a = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    files_b = sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    assert files_a == files_b and files_a
    seen: dict = {}
    for rel in files_a:
        text_a = (a / rel).read_text().replace(str(original), "<spec>")
        text_b = (b / rel).read_text().replace(str(renamed), "<spec>")
        same_up_to_names(text_a, text_b, names, seen, str(rel))


@pytest.mark.slow
def test_prove_gives_the_same_verdicts(copies, capsys, tmp_path):
    original, renamed, _names = copies
    verdicts = []
    for spec in (original, renamed):
        out = tmp_path / f"{spec.parent.name}.json"
        code, _o, err = run(capsys, "prove", spec, "--format", "json", "--out", out,
                            "--no-assumption-checks", "--no-vacuity", "--no-reachability", "--quiet")
        assert code in (0, 1), err
        report = json.loads(out.read_text())
        verdicts.append((code, {r["name"]: r["status"] for r in report["properties"]}))
    assert verdicts[0][1], "no property was checked"
    assert verdicts[1] == verdicts[0]
