"""Every command driven into every exit code it can end with (issue 14, item 1).

0 ok, 1 a finding, 2 bad input, 3 internal error. ``check``, ``decide`` and ``schema`` have
nothing to find, so they never exit 1 (``check --strict`` refuses warnings as bad input, 2).
An internal error is provoked by making a function deep inside the command raise; it must say
"this is a bug", where to report it, show no traceback - and show it under ``--debug``.
Every command that reads an input file or directory refuses a bad value in it with exit 2 and
the value's file:line:col; the commands are read from the parser, so a new one fails the
meta-tests until it has its cases.
"""
from __future__ import annotations

from pathlib import Path

import pytest

from visors_logic import errors
from visors_logic.errors import (
    EXIT_BAD_INPUT,
    EXIT_FINDING,
    EXIT_INTERNAL,
    EXIT_OK,
    BadInput,
    Finding,
    InternalError,
    MissingFile,
    ScenarioError,
    SpecError,
    UsageError,
    exit_code,
)

from .conftest import VISORS, edit, spec_copy
from .test_scenario_validation import TRACE

# The codes each command can end with (documented in README "Exit codes").
CODES = {
    "check": (0, 2, 3), "decide": (0, 2, 3), "prove": (0, 1, 2, 3), "sim": (0, 1, 2, 3),
    "fuzz": (0, 1, 2, 3), "generate": (0, 1, 2, 3), "schema": (0, 2, 3), "report": (0, 1, 2, 3),
    "fleet": (0, 1, 2, 3), "campaign": (0, 1, 2, 3), "falsify": (0, 1, 2, 3),
}
FLEET = VISORS.parent.parent / "scenarios" / "aff" / "noiseless_centres.yaml"
CAMPAIGN = VISORS.parent.parent / "scenarios" / "campaigns" / "visors_science_faults.yaml"


def failing_fleet(tmp_path):
    path = tmp_path / "fleet_fail.yaml"
    path.write_text("kind: fleet\nname: f\nduration_s: 40\nspacecraft: 2\n"
                    "expect: {max_rms_formation_error_m: 1.0e-9}\n")
    return path


def tiny_campaign(tmp_path, min_rn_m: float) -> Path:
    """Two 300 s runs of the nominal campaign with a short link outage; an expectation of
    ``min_rn_m`` (1e6 m: every run fails it; 5 m: every run passes)."""
    path = tmp_path / f"campaign_{int(min_rn_m)}.yaml"
    base = VISORS.parent.parent / "scenarios" / "visors" / "nominal_campaign.yaml"
    path.write_text(f"kind: campaign\nname: tiny\nbase: {base}\nruns: 2\nseed: 1\n"
                    "set: {duration_s: 300, dynamics: roe}\n"
                    f"expect: {{min_rn_separation_m: {min_rn_m}}}\n"
                    "vary:\n  link_outages: {slots: 1, at_s: {uniform: [0, 200]}, duration_s: {uniform: [10, 20]}}\n")
    return path


DECIDE = ["--role", "passive", "--mode", "science", "--regime", "autonomous_nominal"]


def overlapping_spec(tmp_path):
    spec = spec_copy(tmp_path, name="overlap")
    edit(spec / "fault_response.yaml", '{when: "11100--"', '{when: "1110---"')
    return spec


def trace(tmp_path, mismatch=False):
    text = TRACE.format(spec=VISORS)
    if mismatch:  # the trace expects a second step the replay does not reproduce
        text += ("- step: 1\n  members:\n"
                 "  - {id: dsc, bus: fine_reference_point, app_running: true, mode: escape, role: passive, "
                 "regime: ground_controlled, epoch: 0}\n"
                 "  - {id: osc, bus: fine_reference_point, app_running: true, mode: standby, role: active, "
                 "regime: ground_controlled, epoch: 0}\n")
    path = tmp_path / ("bad_trace.yaml" if mismatch else "trace.yaml")
    path.write_text(text)
    return path


def stale_dir(tmp_path, cli):
    out = tmp_path / "gen"
    assert cli("generate", VISORS, "--out", out, "--backend", "python", "--no-svg", "-q").code == 0
    (out / "python" / "visors_logic_tables.py").write_text("# edited\n")
    return out


# (command, code) -> (argv builder, expected text on stdout+stderr)
CASES = {
    ("check", 0): (lambda t, c: ["check", VISORS], "is valid"),
    ("check", 2): (lambda t, c: ["check", t / "nowhere"], "not found"),
    ("decide", 0): (lambda t, c: ["decide", VISORS, *DECIDE], "level:"),
    ("decide", 2): (lambda t, c: ["decide", VISORS, *DECIDE, "--status", "isl_connected=2"], "0 or 1"),
    ("prove", 0): (lambda t, c: ["prove", VISORS, "--only", "l2.complete"], "PROVED"),
    ("prove", 1): (lambda t, c: ["prove", overlapping_spec(t), "--only", "l2.deterministic"], "VIOLATED"),
    ("prove", 2): (lambda t, c: ["prove", VISORS, "--only", "no.such.property"], "unknown property"),
    ("sim", 0): (lambda t, c: ["sim", trace(t)], "PASS"),
    ("sim", 1): (lambda t, c: ["sim", trace(t, mismatch=True)], "FAIL"),
    ("sim", 2): (lambda t, c: ["sim", t / "missing.yaml"], "not found"),
    ("fuzz", 0): (lambda t, c: ["fuzz", VISORS, "--examples", "2", "--steps", "3", "--seed", "0"],
                  "no violation found"),
    ("fuzz", 1): (lambda t, c: ["fuzz", VISORS, "--examples", "200", "--steps", "30", "--seed", "0",
                                "--shrink-time", "1", "--drop-assumption", "ground.no_roles_in_autonomy"],
                  "formation.never_both_active"),
    ("fuzz", 2): (lambda t, c: ["fuzz", VISORS, "--examples", "0"], "must be >= 1"),
    ("generate", 0): (lambda t, c: ["generate", VISORS, "--out", t / "g", "--backend", "python", "--no-svg"],
                      "written"),
    ("generate", 1): (lambda t, c: ["generate", VISORS, "--out", stale_dir(t, c), "--backend", "python",
                                    "--no-svg", "--check"], "stale"),
    ("generate", 2): (lambda t, c: ["generate", t / "nowhere"], "not found"),
    ("report", 0): (lambda t, c: ["report", VISORS, "--only", "l2.complete", "--out", t / "r.html"],
                    "report written"),
    ("report", 1): (lambda t, c: ["report", overlapping_spec(t), "--only", "l2.deterministic", "--out",
                                  t / "r.html"], "0/1 proved"),
    ("report", 2): (lambda t, c: ["report", VISORS, "--only", "no.such.property", "--out", t / "r.html"],
                    "unknown property"),
    ("schema", 0): (lambda t, c: ["schema", "--out", t / "schemas"], "wrote"),
    ("schema", 2): (lambda t, c: ["schema", "--out", _a_file(t)], "not a directory"),
    ("fleet", 0): (lambda t, c: ["fleet", "--check", FLEET], "is valid"),
    ("fleet", 1): (lambda t, c: ["fleet", failing_fleet(t)], "FAIL"),
    ("fleet", 2): (lambda t, c: ["fleet", t / "missing.yaml"], "not found"),
    ("campaign", 0): (lambda t, c: ["campaign", tiny_campaign(t, 5.0), "--out", t / "c", "--workers", "1"],
                      "passed 2"),
    ("campaign", 1): (lambda t, c: ["campaign", tiny_campaign(t, 1e6), "--out", t / "c", "--workers", "1"],
                      "failed_expectation 2"),
    ("campaign", 2): (lambda t, c: ["campaign", t / "missing.yaml", "--out", t / "c"], "not found"),
    ("falsify", 0): (lambda t, c: ["falsify", tiny_campaign(t, 5.0), "--budget", "2", "--out", t / "f",
                                   "--workers", "1"], "(passed)"),
    ("falsify", 1): (lambda t, c: ["falsify", tiny_campaign(t, 1e6), "--budget", "2", "--out", t / "f",
                                   "--workers", "1"], "(failed_expectation)"),
    ("falsify", 2): (lambda t, c: ["falsify", t / "missing.yaml", "--out", t / "f"], "not found"),
}

# command -> (module attribute to break, argv)
BREAK = {
    "check": ("visors_logic.spec.lint.warnings", ["check", VISORS]),
    "decide": ("visors_logic.cli.decide_situation", ["decide", VISORS, *DECIDE]),
    "prove": ("visors_logic.verify.prove.Prover.run", ["prove", VISORS, "--only", "l2.complete"]),
    "sim": ("visors_logic.sim.replay.replay", ["sim", None]),
    "fuzz": ("visors_logic.fuzz.runner.run_fuzz", ["fuzz", VISORS, "--examples", "1"]),
    "generate": ("visors_logic.codegen.generate.generate", ["generate", VISORS, "--out", None]),
    "schema": ("visors_logic.spec.schema.schema_text", ["schema", "--out", None]),
    "report": ("visors_logic.report.html.render", ["report", VISORS, "--only", "l2.complete", "--out", None]),
    "fleet": ("visors_logic.fleet.sim.run", ["fleet", FLEET]),
    "campaign": ("visors_logic.campaign.store.Store", ["campaign", CAMPAIGN, "--out", None, "--workers", "1"]),
    "falsify": ("visors_logic.campaign.falsify.search", ["falsify", CAMPAIGN, "--budget", "2", "--out", None]),
}


def _a_file(tmp_path):
    path = tmp_path / "a_file"
    path.write_text("x")
    return path


def _subcommands() -> dict:
    """The CLI's subcommands by name (their argparse parsers), read from the parser itself."""
    from visors_logic.cli import _parser

    return dict(_parser()._subparsers._group_actions[0].choices)


def test_every_command_has_a_case_for_each_of_its_codes():
    commands = set(_subcommands())
    assert commands == set(CODES)
    for command, codes in CODES.items():
        for code in codes:
            assert code == 3 or (command, code) in CASES, (command, code)


@pytest.mark.parametrize("command,code", sorted(CASES))
def test_command_exits_with(tmp_path, cli, monkeypatch, command, code):
    monkeypatch.chdir(tmp_path)  # nothing may depend on the current directory
    argv, text = CASES[command, code]
    r = cli(*argv(tmp_path, cli))
    assert r.code == code, r
    assert text in r.out + r.err, r
    assert "Traceback" not in r.err and "internal error" not in r.err, r


# ---------------------------------------------------------------- bad input, located


def _where(path: Path, marker: str) -> str:
    """``file:line:col`` (1-based, as diagnostics print it) of ``marker``'s one occurrence in ``path``."""
    text = path.read_text(encoding="utf-8")
    assert text.count(marker) == 1, (marker, path)
    i = text.index(marker)
    return f"{path}:{text.count(chr(10), 0, i) + 1}:{i - text.rfind(chr(10), 0, i)}"


def nan_spec(tmp_path):
    """A copy of the VISORS spec whose first monitor threshold is NaN, and where that value is."""
    spec = spec_copy(tmp_path, name="nan_spec")
    edit(spec / "monitors.yaml", "value: 50.0, persistence_s: 60", "value: .nan, persistence_s: 60")
    return spec, _where(spec / "monitors.yaml", ".nan")


def misspelt_trace(tmp_path):
    """The replayed trace with a status the spec does not have, and where it is."""
    path = tmp_path / "misspelt_trace.yaml"
    path.write_text(TRACE.format(spec=VISORS).replace("[isl_connected]", "[isl_conected]"))
    return path, _where(path, "isl_conected")


def nan_fleet(tmp_path):
    """A fleet scenario expecting a NaN formation error, and where that value is."""
    path = tmp_path / "nan_fleet.yaml"
    path.write_text("kind: fleet\nname: f\nduration_s: 40\nspacecraft: 2\n"
                    "expect: {max_rms_formation_error_m: .nan}\n")
    return path, _where(path, ".nan")


def reversed_campaign(tmp_path):
    """The tiny campaign with an outage duration drawn from uniform [20, 10], and where that is."""
    path = tiny_campaign(tmp_path, 5.0)
    edit(path, "duration_s: {uniform: [10, 20]}", "duration_s: {uniform: [20, 10]}")
    return path, _where(path, "{uniform: [20, 10]}")


# command -> (bad input maker: tmp_path -> (path, "file:line:col" of the bad value), argv builder)
LOCATED = {
    "check": (nan_spec, lambda t, bad: ["check", bad]),
    "decide": (nan_spec, lambda t, bad: ["decide", bad, *DECIDE]),
    "prove": (nan_spec, lambda t, bad: ["prove", bad, "--only", "l2.complete"]),
    "fuzz": (nan_spec, lambda t, bad: ["fuzz", bad, "--examples", "1"]),
    "generate": (nan_spec, lambda t, bad: ["generate", bad, "--out", t / "g", "--backend", "python", "--no-svg"]),
    "report": (nan_spec, lambda t, bad: ["report", bad, "--only", "l2.complete", "--out", t / "r.html"]),
    "sim": (misspelt_trace, lambda t, bad: ["sim", bad]),
    "fleet": (nan_fleet, lambda t, bad: ["fleet", bad]),
    "campaign": (reversed_campaign, lambda t, bad: ["campaign", bad, "--out", t / "c", "--workers", "1"]),
    "falsify": (reversed_campaign, lambda t, bad: ["falsify", bad, "--budget", "2", "--out", t / "f",
                                                   "--workers", "1"]),
}


def test_every_command_has_an_ok_and_a_located_bad_input_case():
    """Each subcommand of the parser has an exit-0 and an exit-2 case, and each one that reads an
    input (a positional file or directory argument) a bad input located at file:line:col (schema
    reads none: its exit 2 is a bad --out)."""
    for name, parser in _subcommands().items():
        assert (name, EXIT_OK) in CASES and (name, EXIT_BAD_INPUT) in CASES, name
        reads_input = any(not action.option_strings for action in parser._actions)
        assert (name in LOCATED) == reads_input, name


@pytest.mark.parametrize("command", sorted(LOCATED))
def test_bad_input_exits_2_at_its_location(tmp_path, cli, monkeypatch, command):
    monkeypatch.chdir(tmp_path)
    make, argv = LOCATED[command]
    bad, where = make(tmp_path)
    r = cli(*argv(tmp_path, bad))
    assert r.code == EXIT_BAD_INPUT, r
    assert f"{where}: error:" in r.err, (where, r)
    assert "Traceback" not in r.err and "internal error" not in r.err, r


def _break(monkeypatch, dotted: str):
    import importlib

    module, _, attr = dotted.rpartition(".")
    try:
        owner = importlib.import_module(module)
    except ModuleNotFoundError:  # a class attribute: module.Class.method
        module, _, cls = module.rpartition(".")
        owner = getattr(importlib.import_module(module), cls)

    def boom(*a, **kw):
        raise ZeroDivisionError("provoked for the test")

    monkeypatch.setattr(owner, attr, boom)


@pytest.mark.parametrize("command", sorted(BREAK))
@pytest.mark.parametrize("debug", [False, True])
def test_command_internal_error_exits_3(tmp_path, cli, monkeypatch, command, debug):
    monkeypatch.chdir(tmp_path)
    dotted, argv = BREAK[command]
    argv = [a if a is not None else (trace(tmp_path) if command == "sim" else tmp_path / "o")
            for a in argv]
    _break(monkeypatch, dotted)
    r = cli(*argv, *(["--debug"] if debug else []))
    assert r.code == EXIT_INTERNAL, r
    assert "internal error: ZeroDivisionError: provoked for the test" in r.err, r
    assert "this is a bug" in r.err and "report" in r.err, r
    assert ("Traceback" in r.err) == debug, r


def test_debug_before_the_command_and_from_the_environment(tmp_path, cli, monkeypatch):
    _break(monkeypatch, "visors_logic.cli.decide_situation")
    assert "Traceback" in cli("--debug", "decide", VISORS, *DECIDE).err
    monkeypatch.setenv("VISORS_LOGIC_DEBUG", "1")
    r = cli("decide", VISORS, *DECIDE)
    assert r.code == 3 and "Traceback" in r.err


def test_argparse_errors_are_bad_input(cli):
    assert cli("decide", VISORS).code == EXIT_BAD_INPUT  # --role missing
    assert cli("no-such-command").code == EXIT_BAD_INPUT
    assert cli().code == EXIT_BAD_INPUT
    assert cli("--help").code == EXIT_OK
    assert cli("--version").code == EXIT_OK


# ---------------------------------------------------------------- the one mapping


def test_the_hierarchy_maps_to_the_codes():
    assert exit_code(None) == EXIT_OK
    assert exit_code(Finding("x")) == EXIT_FINDING
    for exc in (BadInput("x"), UsageError("x"), SpecError([]), ScenarioError([]), MissingFile([])):
        assert exit_code(exc) == EXIT_BAD_INPUT
    assert exit_code(InternalError(ValueError("x"))) == EXIT_INTERNAL
    assert exit_code(ValueError("a bug")) == EXIT_INTERNAL
    assert issubclass(ScenarioError, SpecError) and issubclass(SpecError, BadInput)
    from visors_logic.codegen.model import CodegenError
    from visors_logic.runtime.step import RuntimeBuildError

    assert issubclass(CodegenError, BadInput) and issubclass(RuntimeBuildError, BadInput)
    from visors_logic import cli

    assert cli.UsageError is UsageError  # one class, whichever module it is imported from


def test_every_error_class_documents_causes_and_remedy():
    for name in dir(errors):
        obj = getattr(errors, name)
        if isinstance(obj, type) and issubclass(obj, errors.VisorsLogicError):
            assert obj.__doc__ and len(obj.__doc__.split()) >= 8, name


def test_no_backend_imports_cli_or_holds_exit_code_literals():
    import re
    from pathlib import Path

    root = Path(errors.__file__).parent
    for path in root.rglob("*.py"):
        if path.name in ("cli.py", "errors.py", "__main__.py"):
            continue
        text = path.read_text()
        assert not re.search(r"from \.+cli import|import visors_logic\.cli", text), path
        assert not re.search(r"EXIT_\w+\s*(,\s*EXIT_\w+\s*)*=\s*\d", text), path
        if path.name == "command.py":  # the CLI code of a backend returns named codes only
            assert not re.search(r"return [0-3]\b|else [0-3]\s*$", text, re.M), path


def test_errors_pickle():
    import pickle

    err = ScenarioError([errors.Diagnostic(errors.Location("f", 1, 2), "m", "h")])
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is ScenarioError and back.render() == err.render()
