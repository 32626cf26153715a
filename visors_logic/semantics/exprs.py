"""The expression language over :mod:`.ops`: the Z3 interpreter (and its concrete twin).

:class:`OpsBackend` implements :class:`visors_logic.spec.expr.Backend` on top of an ops object;
with :class:`~.ops.Z3Ops` it is the second interpreter of guards and monitor conditions that
DESIGN.md asks for, checked against :class:`visors_logic.spec.expr.PythonBackend` by hypothesis
in ``tests/verify/test_exprs.py``. Names are looked up in an environment of terms; a string
constant compared with an enum-typed name becomes that enum's constant.
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import z3

from ..spec import expr as E
from .ops import PyOps, Z3Ops


class OpsBackend:
    def __init__(self, ops, env: Mapping[str, Any]):
        self.ops = ops
        self.env = env

    def const(self, value, context):
        ops = self.ops
        if isinstance(value, bool):
            return ops.bool(value)
        if isinstance(value, str):
            if context is None:
                raise E.ExprError(f"string {value!r} compared with a non-enum", 0)
            return ops.enum(context.values, value)
        if isinstance(value, int):
            return ops.int(value)
        return ops.real(value)

    def var(self, name):
        return self.env[name]

    def not_(self, operand):
        return self.ops.not_(operand)

    def and_(self, operands):
        return self.ops.and_(*operands)

    def or_(self, operands):
        return self.ops.or_(*operands)

    def compare(self, op, left, right):
        ops = self.ops
        return {"==": ops.eq, "!=": ops.ne, "<": ops.lt, "<=": ops.le, ">": ops.gt,
                ">=": ops.ge}[op](left, right)

    def arith(self, op, left, right):
        ops = self.ops
        return {"+": ops.add, "-": ops.sub, "*": ops.mul, "/": ops.div}[op](left, right)

    def neg(self, operand):
        return self.ops.neg(operand)


def interpret(expr: E.Expr, ops, env: Mapping[str, Any], symbols: Mapping[str, E.Type]):
    """``expr`` as a term of ``ops`` (a Z3 formula with Z3Ops, a value with PyOps)."""
    return E.fold(expr, OpsBackend(ops, env), symbols)


def z3_vars(symbols: Mapping[str, E.Type], ops: Z3Ops, prefix: str = "") -> dict[str, Any]:
    """Fresh Z3 constants for every declared name (bool, int, real, enum)."""
    out = {}
    for name, t in symbols.items():
        full = prefix + name
        if t == E.BOOL:
            out[name] = z3.Bool(full, ops.ctx)
        elif t == E.INT:
            out[name] = z3.Int(full, ops.ctx)
        elif t == E.FLOAT:
            out[name] = z3.Real(full, ops.ctx)
        elif t.kind == "enum":
            out[name] = ops.enum_var(full, t.values)
        else:
            raise TypeError(f"no Z3 sort for {t}")
    return out


def to_z3(expr: E.Expr, env: Mapping[str, Any], symbols: Mapping[str, E.Type], ops: Z3Ops | None = None):
    return interpret(expr, ops or Z3Ops(), env, symbols)


__all__ = ["OpsBackend", "interpret", "z3_vars", "to_z3", "PyOps", "Z3Ops"]
