"""Helpers for the code-generation tests: load generated artifacts, drive the C library."""
from __future__ import annotations

import ctypes
import importlib.util
import os
import re
import shutil
import subprocess
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pytest

from visors_logic.codegen.model import ACTIONS, LEVELS, MODE_RESPONSES, ROLE_RESPONSES, Model

# The flags issue 13 asks of flight-grade C; every compile of the generated C in the tests uses them.
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion", "-Wshadow"]


def need_tool(name: str, install: str, where: str | None = None) -> str:
    """The path of tool ``name`` (or of ``where``/name), else a skip - a failure under CI, which
    installs it - saying how to install it (``install``)."""
    found = shutil.which(name) or (str(Path(where) / name) if where and (Path(where) / name).is_file() else None)
    if found is None:
        reason = f"{name} is not installed ({install})"
        if os.environ.get("CI"):
            pytest.fail(reason)
        pytest.skip(reason)
    return found


def import_file(path: Path, name: str):
    """Import a generated module from its file without writing bytecode next to it."""
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    before = sys.dont_write_bytecode
    sys.dont_write_bytecode = True
    try:
        spec.loader.exec_module(module)
    finally:
        sys.dont_write_bytecode = before
    return module


def compile_c(sources: Sequence[Path], out: Path, flags: Sequence[str] = (), shared: bool = True,
              cc: str = "gcc") -> Path:
    cmd = [cc, *STRICT, *flags]
    if shared:
        cmd += ["-shared", "-fPIC"]
    cmd += [str(s) for s in sources] + ["-o", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(cmd)}\n{proc.stderr}"
    return out


def header_defines(text: str) -> dict[str, int]:
    """#define NAME <int> and enum constants NAME = <int> of a generated header."""
    out = {}
    for name, value in re.findall(r"^#define (\w+) (-?\d+)u?\b", text, re.M):
        out[name] = int(value)
    for name, value in re.findall(r"^\s+(\w+) = (\d+),?$", text, re.M):
        out[name] = int(value)
    return out


def decision_dict(d) -> dict:
    """A runtime or generated-Python Decision as a comparable dict (reason included)."""
    return d.as_dict()


class CDecision(ctypes.Structure):
    _fields_ = [(n, ctypes.c_int32) for n in ("level", "rule_level", "rule", "role_response",
                                              "mode_response", "subsystem", "action", "priority")] + \
               [("gated", ctypes.c_bool)]


class CLib:
    """The generated C compiled into a shared library, with Python-valued calls."""

    def __init__(self, path: Path, model: Model):
        self.lib = lib = ctypes.CDLL(str(path))
        self.m = m = model
        p = f"{model.name}_"
        self.p = p
        nS, nSub, nV = len(m.statuses), len(m.subsystems), len(m.variables)
        self.n_fd_rows = max(len(m.fd_rows), 1)
        self.statuses = (ctypes.c_bool * nS)()
        self.sub_on = (ctypes.c_bool * max(nSub, 1))()
        self.cycles = (ctypes.c_uint8 * max(nSub, 1))()
        self.vars = (ctypes.c_int32 * max(nV, 1))()
        self.values = (ctypes.c_double * len(m.signals))()
        self.out = CDecision()
        self.u8 = ctypes.c_uint8()
        B, U8, I32 = ctypes.c_bool, ctypes.c_uint8, ctypes.c_int32
        self.decide_fn = getattr(lib, p + "fr_decide")
        self.decide_fn.argtypes = [ctypes.c_void_p, ctypes.POINTER(B), U8, U8, ctypes.POINTER(B),
                                   ctypes.POINTER(U8), I32, ctypes.POINTER(CDecision)]
        self.decide_fn.restype = None
        self.fr_tables = ctypes.addressof(ctypes.c_uint8.in_dll(lib, p + "fr_default_tables"))
        self.fd_table = ctypes.addressof(ctypes.c_uint8.in_dll(lib, p + "fd_default_table"))
        self.fire_fn = getattr(lib, p + "mode_fire")
        self.fire_fn.argtypes = [ctypes.POINTER(U8), ctypes.POINTER(I32), U8, U8, U8, U8, ctypes.POINTER(B)]
        self.fire_fn.restype = I32
        for name in ("regime_fire", "bus_fire"):
            fn = getattr(lib, p + name)
            fn.argtypes = [ctypes.POINTER(U8), U8]
            fn.restype = I32
        self.accept_fn = getattr(lib, p + "role_switch_accepted")
        self.accept_fn.argtypes = [ctypes.c_int64, ctypes.c_int64, U8, U8, U8, ctypes.POINTER(I32), ctypes.POINTER(B)]
        self.accept_fn.restype = B

        class FdState(ctypes.Structure):
            _fields_ = [("run", ctypes.c_uint32 * self.n_fd_rows), ("last", ctypes.c_bool * nS)]

        self.FdState = FdState
        getattr(lib, p + "fd_reset").argtypes = [ctypes.POINTER(FdState)]
        step = getattr(lib, p + "fd_step")
        step.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.POINTER(FdState), ctypes.POINTER(ctypes.c_double),
                         ctypes.POINTER(B)]
        step.restype = B
        self.fd_step_fn = step
        self.mode_index = {x: i for i, x in enumerate(m.modes)}
        self.role_index = {x: i for i, x in enumerate(m.roles)}
        self.regime_index = {x: i for i, x in enumerate(m.regimes)}
        self.trigger_index = {x: i for i, x in enumerate(m.triggers)}
        self.spec_vars = m.spec.variables

    # -- encoding
    def set_statuses(self, statuses: Mapping[str, bool]) -> None:
        for i, s in enumerate(self.m.statuses):
            self.statuses[i] = bool(statuses[s])

    def encode_vars(self, variables: Sequence[Any]) -> None:
        for i, (v, value) in enumerate(zip(self.spec_vars, variables)):
            self.vars[i] = v.type.values.index(value) if v.type.kind == "enum" else int(value)

    def decode_vars(self) -> tuple:
        out = []
        for i, v in enumerate(self.spec_vars):
            raw = self.vars[i]
            out.append(v.type.values[raw] if v.type.kind == "enum" else bool(raw) if v.type.kind == "bool" else raw)
        return tuple(out)

    # -- calls
    def decide(self, statuses, role, regime, subsystem_on, power_cycles, episode_priority) -> dict:
        self.set_statuses(statuses)
        for i, on in enumerate(subsystem_on):
            self.sub_on[i] = on
        for i, n in enumerate(power_cycles):
            self.cycles[i] = n
        d = self.out
        self.decide_fn(self.fr_tables, self.statuses, self.role_index[role], self.regime_index[regime],
                       self.sub_on, self.cycles, episode_priority, ctypes.byref(d))
        rules = self.m.fr.l1.rules
        level = LEVELS[d.rule_level]
        if level == "L1":
            rule = f"l1.{rules[d.rule].status}"
        else:
            rule = {"none": "", "L3": "l3", "L2": f"l2.row{d.rule}"}.get(level)
        action = None
        if d.subsystem >= 0:
            action = {"subsystem": self.m.subsystems[d.subsystem], "action": ACTIONS[d.action]}
        return {"level": None if LEVELS[d.level] == "none" else LEVELS[d.level],
                "role_response": ROLE_RESPONSES[d.role_response], "mode_response": MODE_RESPONSES[d.mode_response],
                "subsystem_action": action, "priority": d.priority, "rule": rule, "gated": bool(d.gated)}

    def fire(self, mode, variables, trigger, origin, role, regime, statuses):
        self.u8.value = self.mode_index[mode]
        self.encode_vars(variables)
        self.set_statuses(statuses)
        k = self.fire_fn(ctypes.byref(self.u8), self.vars, self.trigger_index[trigger],
                         0 if origin == "ground" else 1, self.role_index[role], self.regime_index[regime],
                         self.statuses)
        tid = None if k < 0 else self.m.spec.mode_transitions[k].id
        return self.m.modes[self.u8.value], self.decode_vars(), tid

    def regime_fire(self, regime: str, trigger_index: int):
        self.u8.value = self.regime_index[regime]
        k = getattr(self.lib, self.p + "regime_fire")(ctypes.byref(self.u8), trigger_index)
        return self.m.regimes[self.u8.value], (None if k < 0 else self.m.spec.regime_transitions[k].id)

    def bus_fire(self, bus: str, trigger_index: int):
        self.u8.value = self.m.bus_states.index(bus)
        k = getattr(self.lib, self.p + "bus_fire")(ctypes.byref(self.u8), trigger_index)
        return self.m.bus_states[self.u8.value], (None if k < 0 else self.m.spec.bus.transitions[k].id)

    def role_accepted(self, message_epoch, epoch, mode, role, regime, variables, statuses) -> bool:
        self.encode_vars(variables)
        self.set_statuses(statuses)
        return bool(self.accept_fn(message_epoch, epoch, self.mode_index[mode], self.role_index[role],
                                   self.regime_index[regime], self.vars, self.statuses))

    def fd(self, period_s: float) -> CFd:
        return CFd(self, period_s)


class CFd:
    def __init__(self, lib: CLib, period_s: float):
        self.c = lib
        self.period = period_s
        self.state = lib.FdState()
        getattr(lib.lib, lib.p + "fd_reset")(ctypes.byref(self.state))
        self.out = (ctypes.c_bool * len(lib.m.statuses))()

    def step(self, telemetry: Mapping[str, Any]) -> tuple[dict, bool]:
        c = self.c
        for i, ch in enumerate(c.m.channels):
            c.values[i] = float(telemetry[ch])
        changed = c.fd_step_fn(c.fd_table, self.period, ctypes.byref(self.state), c.values, self.out)
        return {s: bool(self.out[i]) for i, s in enumerate(c.m.statuses)}, bool(changed)
