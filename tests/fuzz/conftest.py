"""Fixtures for the fuzzer tests: the VISORS spec, and copies of it with one deliberate bug."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from visors_logic import load_spec

REPO = Path(__file__).resolve().parents[2]
VISORS = REPO / "spec" / "visors"


def broken_copy(tmp_path: Path, name: str, file: str, old: str, new: str, count: int = 1) -> Path:
    """spec/visors copied to tmp_path/name with ``old`` (found ``count`` times) replaced by
    ``new`` in ``file``."""
    target = tmp_path / name
    shutil.copytree(VISORS, target)
    path = target / file
    text = path.read_text(encoding="utf-8")
    assert text.count(old) == count, f"{file}: expected {count} x {old!r}"
    path.write_text(text.replace(old, new), encoding="utf-8")
    load_spec(target)  # the bug must survive the loader: the fuzzer is what should catch it
    return target


def assert_round_trip(world, make_world, properties):
    """The world's program written as entries and read back is the same program, and replayed
    on a fresh world (``make_world()``) gives the same trace, with no violation."""
    from visors_logic.fuzz.shrink import Program, run

    program = Program.from_world(world)
    period = world.spec.fd_period_s
    again = Program.from_entries(program.to_entries(period), period, len(program.ticks))
    assert again.ticks == program.ticks
    replayed, violation, valid = run(again, make_world, properties)
    assert valid and violation is None
    assert replayed.trace()["steps"] == world.trace()["steps"]
    return program


def z3_assumption_value(model, world, ground: dict, name: str) -> bool:
    """The formation model's environment assumption ``name`` on its own symbolic frame, every
    variable it reads replaced by the fuzz world's concrete value (channels in the model's
    direction order): what the fuzzer's own predicate must agree with, for any N."""
    import z3

    from visors_logic.verify.formation import ENV_ASSUMPTIONS

    enc, ops, d = model.enc, model.ops, model.d
    f = model.frame(0)
    model.add_inputs(f, 0)
    subs = []
    for x, m in zip(world.ids, f.members):
        s = world.state(x)
        subs += [(m["role"], enc.role_c(s.role)), (m["regime"], enc.regime_c(s.regime)),
                 (m["epoch"], z3.IntVal(s.epoch))]
    assert [(world.ids[a], world.ids[b]) for a, b in model.directions] == list(world.directions)
    for direction, slots in zip(world.directions, f.channels):
        msgs = world.channels[direction].role_messages()
        assert len(msgs) <= len(slots)
        for k, slot in enumerate(slots):
            msg = msgs[k] if k < len(msgs) else None
            subs += [(slot[0], z3.BoolVal(msg is not None)), (slot[1], z3.IntVal(msg.epoch if msg else 0))]
            subs += [(extra, z3.BoolVal(False)) for extra in slot[2:]]  # not a 2022 role-switch flag
    for x, inp in zip(world.ids, f.inputs):
        cmd = ground.get(x)
        gname = "none" if cmd is None else ("commissioned" if cmd.kind == "commissioned" else f"{cmd.kind}__{cmd.name}")
        subs += [(inp["ground"], ops.enum(d.ground, gname)), (inp["ground_epoch"], z3.IntVal(cmd.epoch if cmd else 0))]
    value = z3.simplify(z3.substitute(ENV_ASSUMPTIONS[name](model, f), *subs))
    assert z3.is_true(value) or z3.is_false(value), value
    return z3.is_true(value)


@pytest.fixture(scope="session")
def spec():
    return load_spec(VISORS)


@pytest.fixture(autouse=True)
def _hypothesis_storage_in_tmp(tmp_path):
    """Hypothesis caches constants under its home even without a database: keep that out of
    the repository for these tests."""
    from hypothesis import configuration

    previous = getattr(configuration, "__hypothesis_home_directory", None)
    configuration.set_hypothesis_home_dir(tmp_path / ".hypothesis")
    yield
    configuration.set_hypothesis_home_dir(previous)
