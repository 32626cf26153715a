"""The ``visors-logic`` command line: one entry point for every backend.

Exit codes are the same for every command, and :mod:`visors_logic.errors` is the one place that
maps outcomes to them: 0 success; 1 a finding (a property violated or not proved, a failed
scenario expectation, stale generated files); 2 bad input (spec, scenario, arguments, a missing
or unreadable file), reported as located errors on stderr, never a traceback; 3 an internal
error (a bug: "this is a bug", where to report it, and the traceback with ``--debug``).

Conventions: ``--version``; ``--debug`` and ``--quiet`` before or after the command; progress
on stderr (a live line on a terminal, a line every few seconds otherwise, none with
``--quiet``), results on stdout; a reader that closes stdout early (``| head``) ends the output
quietly and the exit code is still the command's result.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import traceback
from collections.abc import Sequence
from pathlib import Path

from . import console
from .errors import (
    EXIT_BAD_INPUT,
    EXIT_BROKEN_PIPE,
    EXIT_CODES,
    EXIT_FINDING,
    EXIT_INTERRUPTED,
    EXIT_OK,
    InternalError,
    SpecError,
    UsageError,
    VisorsLogicError,
    exit_code,
)

__all__ = ["main", "UsageError", "decide_situation"]

# Old names, kept for code that imported them from here; the values live in visors_logic.errors.
EXIT_FAILED, EXIT_INVALID = EXIT_FINDING, EXIT_BAD_INPUT

EPILOG = "exit codes:\n" + "\n".join(f"  {code}  {text}" for code, text in EXIT_CODES.items())


def _version() -> str:
    try:
        from importlib.metadata import version
        return version("visors-logic")
    except Exception:  # not installed (run from a checkout)
        from . import __version__
        return __version__


class _GuardedStdout:
    """stdout that survives its reader going away (``visors-logic ... | head -1``).

    The first write or flush that meets a closed pipe points the file descriptor at /dev/null
    and drops the rest of the output; the command still runs to its end and returns its real
    exit code, so ``prove | head`` exits with prove's verdict, not with a traceback.
    """

    def __init__(self, stream):
        self._stream = stream
        self.broken = False

    def _broke(self) -> None:
        self.broken = True
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, self._stream.fileno())
            os.close(devnull)
        except (OSError, ValueError, AttributeError):
            pass

    def write(self, text):
        if self.broken:
            return len(text)
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            self._broke()
            return len(text)

    def flush(self):
        if self.broken:
            return
        try:
            self._stream.flush()
        except BrokenPipeError:
            self._broke()

    def __getattr__(self, name):
        return getattr(self._stream, name)


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; return its exit code (see :mod:`visors_logic.errors`)."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version (0) and argparse's usage errors (2)
        return exc.code if isinstance(exc.code, int) else EXIT_BAD_INPUT
    debug = bool(getattr(args, "debug", False) or os.environ.get("VISORS_LOGIC_DEBUG"))
    console.configure(quiet=bool(getattr(args, "quiet", False)), debug=debug)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return EXIT_BAD_INPUT
    saved, guard = sys.stdout, _GuardedStdout(sys.stdout)
    sys.stdout = guard
    try:
        code = args.func(args)
        guard.flush()
        return code
    except VisorsLogicError as exc:
        guard.flush()
        if debug and isinstance(exc, InternalError):
            traceback.print_exc()
        print(exc.render(), file=sys.stderr)
        return exit_code(exc)
    except KeyboardInterrupt:
        print("visors-logic: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # a write that bypassed the guard (e.g. sys.stdout.buffer)
        guard._broke()
        return EXIT_BROKEN_PIPE
    except OSError as exc:
        if exc.filename is None:  # not about a path the user gave: a bug
            return _internal(exc, debug)
        # A path the user named cannot be written or read (an output directory that is a file,
        # no permission, a full disk): bad input, said plainly.
        target = f"{exc.filename}" + (f" -> {exc.filename2}" if exc.filename2 else "")
        why = ("exists and is not a directory" if isinstance(exc, FileExistsError)
               else exc.strerror or str(exc))
        print(f"visors-logic: error: {target}: {why}\n"
              "    fix: check the path and its permissions", file=sys.stderr)
        return EXIT_BAD_INPUT
    except RecursionError as exc:
        return _internal(exc, debug)
    except Exception as exc:  # a bug in visors-logic, not in the user's input
        return _internal(exc, debug)
    finally:
        sys.stdout = saved
        console.configure()


def _internal(exc: BaseException, debug: bool) -> int:
    if debug:
        traceback.print_exc()
    error = InternalError(exc)
    try:
        sys.stdout.flush()
    except Exception:
        pass
    print(error.render(), file=sys.stderr)
    return exit_code(error)


def _add_common(parser: argparse.ArgumentParser, top: bool) -> None:
    """--debug and --quiet, accepted before the command and after it."""
    default = False if top else argparse.SUPPRESS
    opts = parser._option_string_actions
    if "--debug" not in opts:
        parser.add_argument("--debug", action="store_true", default=default,
                            help="on an internal error, print the traceback")
    if "--quiet" not in opts:
        parser.add_argument("--quiet", "-q", action="store_true", default=default,
                            help="no progress lines and no summary when all is well")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="visors-logic",
        description="Compile YAML fault-management specs of spacecraft formations into state "
                    "machines, proofs, code and simulations.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"visors-logic {_version()}")
    _add_common(parser, top=True)
    sub = parser.add_subparsers(metavar="COMMAND")

    check = sub.add_parser("check", help="validate a spec directory (exit 0 valid, 2 invalid)",
                           description="Validate a spec: every error located (file:line:column) "
                                       "with its fix. Also warns about rows that overlap, modes "
                                       "and regimes nothing reaches and monitors that cannot fire.",
                           epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    check.add_argument("spec_dir", type=Path)
    check.add_argument("--quiet", "-q", action="store_true", default=argparse.SUPPRESS,
                       help="print nothing when valid")
    check.add_argument("--strict", action="store_true", help="treat warnings as errors (exit 2)")
    check.add_argument("--format", choices=("text", "json", "sarif"), default="text",
                       help="json: one object on stdout with errors, warnings and counts; sarif: a SARIF "
                            "2.1.0 log (errors, warnings, notes at file:line:column)")
    check.set_defaults(func=cmd_check)

    decide = sub.add_parser("decide", help="print the fault response for one situation",
                            epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    decide.add_argument("spec_dir", type=Path)
    decide.add_argument("--role", required=True)
    decide.add_argument("--mode", required=True)
    decide.add_argument("--regime", required=True)
    decide.add_argument("--status", action="append", default=[], metavar="NAME=0|1",
                        help="a status value (its own truth: 1 = working for formation statuses, "
                             "1 = error present for subsystem errors); not given = healthy")
    decide.add_argument("--collision-risk", action="store_true", help="the L3 collision-risk status is set")
    decide.add_argument("--off", action="append", default=[], metavar="SUBSYSTEM",
                        help="a subsystem already turned off")
    decide.add_argument("--power-cycles", action="append", default=[], metavar="SUBSYSTEM=N",
                        help="power cycles already used in this episode")
    decide.add_argument("--episode-priority", type=int, default=-1,
                        help="highest priority handled so far in the off-nominal episode")
    decide.add_argument("--json", action="store_true", help="print a JSON object")
    decide.set_defaults(func=cmd_decide)

    from .verify.command import register as register_prove
    register_prove(sub)
    from .sim.command import register as register_sim
    register_sim(sub)
    from .fleet.command import register as register_fleet
    register_fleet(sub)
    from .fuzz.command import register as register_fuzz
    register_fuzz(sub)
    from .campaign.command import register as register_campaign
    register_campaign(sub)
    from .codegen.command import register as register_generate
    register_generate(sub)
    from .report.command import register as register_report
    register_report(sub)

    schema = sub.add_parser("schema", help="write the JSON Schemas of the spec files",
                            epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    schema.add_argument("--out", type=Path, default=None, metavar="DIR",
                        help="output directory (default: spec/schema of the visors-logic "
                             "checkout this program runs from)")
    schema.set_defaults(func=cmd_schema)
    for command in sub.choices.values():
        _add_common(command, top=False)
        if command.epilog is None:
            command.epilog = EPILOG
            command.formatter_class = argparse.RawDescriptionHelpFormatter
    return parser


# ---------------------------------------------------------------- check

def _summary(spec) -> dict:
    fr = spec.fault_response
    return {"modes": len(spec.modes),
            "mode_transitions": sum(not t.generated for t in spec.mode_transitions),
            "ground_any_to_any": sum(t.generated for t in spec.mode_transitions),
            "regimes": len(spec.regimes), "monitors": len(spec.monitors),
            "l1_rules": len(fr.l1.rules), "l2_rows": len(fr.l2.rows),
            "fmeca_scenarios": sum(len(m.scenarios) for m in spec.fmeca),
            "assumptions": len(spec.assumptions)}


def cmd_check(args) -> int:
    """Exit 0 valid (warnings allowed), 2 invalid (or warnings under --strict)."""
    from .spec import lint
    from .spec.load import load_spec

    try:
        spec = load_spec(args.spec_dir)
    except SpecError as exc:
        if args.format == "json":
            _print_json({"spec_dir": str(args.spec_dir), "valid": False, "strict": args.strict,
                         "errors": [d.as_dict() for d in exc.diagnostics], "warnings": []})
            return exit_code(exc)
        if args.format == "sarif":
            from .sarif import from_diagnostics
            _print_json(from_diagnostics(exc.diagnostics, spec_dir=str(args.spec_dir)))
            return exit_code(exc)
        raise
    warnings = lint.warnings(spec)
    notes = _codegen_notes(spec)
    failed = bool(warnings) and args.strict
    if failed:  # --strict: the warnings are the errors
        warnings = [type(d)(d.location, d.message, d.hint, "error") for d in warnings]
    if args.format == "json":
        key = "errors" if failed else "warnings"
        _print_json({"spec_dir": str(args.spec_dir), "spec": spec.name, "valid": not failed,
                     "strict": args.strict, "errors": [], "warnings": [],
                     key: [d.as_dict() for d in warnings], "summary": _summary(spec),
                     "notes": [d.as_dict() for d in notes]})
        return EXIT_BAD_INPUT if failed else EXIT_OK
    if args.format == "sarif":
        from .sarif import from_diagnostics
        _print_json(from_diagnostics(warnings, notes, spec_dir=str(args.spec_dir)))
        return EXIT_BAD_INPUT if failed else EXIT_OK
    for d in (*warnings, *notes):
        print(d, file=sys.stderr)
    if failed:
        print(f"{len(warnings)} error{'s' if len(warnings) != 1 else ''} in spec (warnings, "
              "refused by --strict)", file=sys.stderr)
        return EXIT_BAD_INPUT
    if not args.quiet:
        c = _summary(spec)
        note = f", {len(warnings)} warning{'s' if len(warnings) != 1 else ''}" if warnings else ""
        print(f"{args.spec_dir}: spec {spec.name!r} is valid{note}: {c['modes']} modes, "
              f"{c['mode_transitions']} mode transitions (+{c['ground_any_to_any']} ground any-to-any), "
              f"{c['regimes']} regimes, {c['monitors']} monitors, {c['l1_rules']} L1 rules, "
              f"{c['l2_rows']} L2 rows, {c['fmeca_scenarios']} FMECA scenarios, "
              f"{c['assumptions']} assumptions")
    return EXIT_OK


def _codegen_notes(spec) -> list:
    """What ``generate`` would refuse, per backend: notes, not warnings (a spec need not suit
    every backend; ``generate --backend`` picks the ones it does)."""
    from .codegen.generate import BACKENDS, build
    from .codegen.model import CodegenError
    from .errors import Diagnostic, Location

    refused: dict[str, list[str]] = {}
    for backend in BACKENDS:
        try:
            build(spec, (backend,), svg=False)
        except CodegenError as exc:
            for problem in exc.problems:
                refused.setdefault(problem, []).append(backend)
    return [Diagnostic(Location(spec.source), f"generate --backend {', '.join(backends)} would refuse "
                       f"this spec: {problem}", "generate the other backends, or change the spec",
                       "note") for problem, backends in refused.items()]


def _print_json(obj) -> None:
    print(json.dumps(obj, indent=2, sort_keys=True))


# ---------------------------------------------------------------- decide

def _pairs(items: list[str], what: str) -> dict[str, str]:
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name or not value:
            raise UsageError(f"{what} {item!r} is not NAME=VALUE")
        out[name.strip()] = value.strip()
    return out


def _one_of(value: str, options: Sequence[str], what: str) -> str:
    if value not in options:
        import difflib
        close = difflib.get_close_matches(value, list(options), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise UsageError(f"unknown {what} {value!r}{hint}; use one of {', '.join(options)}")
    return value


def decide_situation(spec, role: str, mode: str, regime: str, statuses: dict[str, bool],
                     off: Sequence[str] = (), power_cycles: dict[str, int] | None = None,
                     episode_priority: int = -1):
    """The FR decision for a situation, and the member's state after executing it."""
    from .runtime.state import StepInputs
    from .runtime.step import Runtime

    runtime = Runtime(spec)
    subsystems = runtime.subsystems
    cycles = power_cycles or {}
    state = runtime.initial_state().evolve(
        bus=spec.bus.hosts_software, app_running=True, mode=mode, role=role, regime=regime,
        subsystem_on=tuple(s not in off for s in subsystems),
        power_cycles=tuple(cycles.get(s, 0) for s in subsystems),
        episode_priority=episode_priority)
    decision = runtime.responder.decide(statuses, role, regime, state.subsystem_on,
                                        state.power_cycles, episode_priority)
    after, out = runtime.step(state, StepInputs(statuses, True))
    return decision, after, out


def cmd_decide(args) -> int:
    from .spec.load import load_spec

    spec = load_spec(args.spec_dir)
    role = _one_of(args.role, spec.role_ids, "role")
    mode = _one_of(args.mode, spec.mode_ids, "mode")
    regime = _one_of(args.regime, spec.regime_ids, "regime")
    statuses = {s.id: s.polarity == "working" for s in spec.statuses}
    for name, value in _pairs(args.status, "--status").items():
        _one_of(name, [s.id for s in spec.statuses], "status")
        if value not in ("0", "1"):
            raise UsageError(f"--status {name}={value}: the value must be 0 or 1")
        statuses[name] = value == "1"
    if args.collision_risk:
        statuses[spec.fault_response.l3.status] = True
    subsystems = spec.fault_response.l1.subsystems
    off = [_one_of(s, subsystems, "subsystem") for s in args.off]
    cycles = {}
    for name, value in _pairs(args.power_cycles, "--power-cycles").items():
        _one_of(name, subsystems, "subsystem")
        if not value.isdigit():
            raise UsageError(f"--power-cycles {name}={value}: N must be a whole number")
        cycles[name] = int(value)
        if cycles[name] > 255:  # the generated C counts power cycles in a uint8_t
            raise UsageError(f"--power-cycles {name}={value}: N must be at most 255")
    if not -1 <= args.episode_priority <= 2**31 - 1:  # int32_t in the generated C; -1 = none yet
        raise UsageError("--episode-priority must be from -1 (nothing handled yet) to 2147483647")
    decision, after, out = decide_situation(spec, role, mode, regime, statuses, off, cycles,
                                            args.episode_priority)
    result = decision.as_dict()
    # The same words as the text output: "none" is a level like L1/L2/L3, not a missing value.
    result["level"] = decision.level or "none"
    result["rule"] = decision.rule or None
    result["after"] = {"mode": after.mode, "role": after.role, "regime": after.regime,
                       "epoch": after.epoch}
    result["messages"] = [type(m).__name__ for m in out.messages]
    if args.json:
        _print_json(result)
    else:
        action = result["subsystem_action"]
        print(f"level:            {decision.level or 'none'}")
        print(f"rule:             {decision.rule or '-'}  ({decision.reason})")
        print(f"role response:    {decision.role_response}")
        print(f"mode response:    {decision.mode_response}")
        print(f"subsystem action: {action['action'] + ' ' + action['subsystem'] if action else 'none'}")
        print(f"after:            mode {after.mode}, role {after.role}, regime {after.regime}, "
              f"epoch {after.epoch}")
        if result["messages"]:
            print(f"sends:            {', '.join(result['messages'])}")
    return EXIT_OK


# ---------------------------------------------------------------- schema

def default_schema_dir() -> Path | None:
    """spec/schema of the checkout this package runs from (resolved against the package, never
    against the current directory); None for an installed package."""
    here = Path(__file__).resolve().parent.parent / "spec" / "schema"
    return here if here.is_dir() else None


def cmd_schema(args) -> int:
    from .spec.schema import SCHEMAS, schema_text

    out = args.out if args.out is not None else default_schema_dir()
    if out is None:
        raise UsageError("this visors-logic is not run from a source checkout, so there is no "
                         "spec/schema to update; pass --out DIR")
    out.mkdir(parents=True, exist_ok=True)
    for kind in SCHEMAS:
        (out / f"{kind}.schema.json").write_text(schema_text(kind), encoding="utf-8")
    if not args.quiet:
        print(f"wrote {len(SCHEMAS)} schemas to {out}")
    return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
