"""The ``visors-logic`` command line: one entry point for every backend.

Exit codes are the same everywhere: 0 success, 1 a check or property failed, 2 the input (spec,
arguments) is invalid. A bad spec is reported as located errors on stderr, never a traceback.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Sequence

from .spec.errors import SpecError

EXIT_OK, EXIT_FAILED, EXIT_INVALID = 0, 1, 2


class UsageError(Exception):
    """Bad command-line values (after argparse's own checks); exit 2 with the message."""


def main(argv: Sequence[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return EXIT_INVALID
    try:
        return args.func(args)
    except SpecError as exc:
        print(exc.render(), file=sys.stderr)
        return EXIT_INVALID
    except UsageError as exc:
        print(f"visors-logic: error: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except KeyboardInterrupt:
        print("visors-logic: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug in visors-logic, not in the user's input
        if os.environ.get("VISORS_LOGIC_DEBUG"):
            raise
        print(f"visors-logic: internal error: {type(exc).__name__}: {exc}\n"
              "  this is a bug in visors-logic; rerun with VISORS_LOGIC_DEBUG=1 for the traceback",
              file=sys.stderr)
        return EXIT_FAILED


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="visors-logic",
        description="Compile YAML fault-management specs of spacecraft formations into state "
                    "machines, proofs, code and simulations.")
    sub = parser.add_subparsers(metavar="COMMAND")

    check = sub.add_parser("check", help="validate a spec directory (exit 0 valid, 2 invalid)")
    check.add_argument("spec_dir", type=Path)
    check.add_argument("--quiet", "-q", action="store_true", help="print nothing when valid")
    check.set_defaults(func=cmd_check)

    decide = sub.add_parser("decide", help="print the fault response for one situation")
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
    from .fuzz.command import register as register_fuzz
    register_fuzz(sub)
    from .codegen.command import register as register_generate
    register_generate(sub)

    schema = sub.add_parser("schema", help="write the JSON Schemas of the spec files")
    schema.add_argument("--out", type=Path, default=Path("spec/schema"))
    schema.set_defaults(func=cmd_schema)
    return parser


# ---------------------------------------------------------------- check

def cmd_check(args) -> int:
    from .spec.load import load_spec

    spec = load_spec(args.spec_dir)
    if not args.quiet:
        fr = spec.fault_response
        print(f"{args.spec_dir}: spec {spec.name!r} is valid: {len(spec.modes)} modes, "
              f"{sum(not t.generated for t in spec.mode_transitions)} mode transitions "
              f"(+{sum(t.generated for t in spec.mode_transitions)} ground any-to-any), "
              f"{len(spec.regimes)} regimes, {len(spec.monitors)} monitors, "
              f"{len(fr.l1.rules)} L1 rules, {len(fr.l2.rows)} L2 rows, "
              f"{sum(len(m.scenarios) for m in spec.fmeca)} FMECA scenarios, "
              f"{len(spec.assumptions)} assumptions")
    return EXIT_OK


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
    decision, after, out = decide_situation(spec, role, mode, regime, statuses, off, cycles,
                                            args.episode_priority)
    result = decision.as_dict()
    result["after"] = {"mode": after.mode, "role": after.role, "regime": after.regime,
                       "epoch": after.epoch}
    result["messages"] = [type(m).__name__ for m in out.messages]
    if args.json:
        print(json.dumps(result, indent=2, sort_keys=True))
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

def cmd_schema(args) -> int:
    from .spec.schema import SCHEMAS, schema_text

    args.out.mkdir(parents=True, exist_ok=True)
    for kind in SCHEMAS:
        (args.out / f"{kind}.schema.json").write_text(schema_text(kind), encoding="utf-8")
    print(f"wrote {len(SCHEMAS)} schemas to {args.out}")
    return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
