"""Two instantiations of the same primitive operations: concrete Python values and Z3 terms.

The step of a member (:mod:`.member`) is written once against this interface. Instantiated
with :class:`PyOps` it *executes*: it is the runtime's ``Runtime.step``. Instantiated with
:class:`Z3Ops` it builds the formulas the proofs use. The two instantiations differ only in
these few primitives, which are checked against each other directly (tests/verify/test_ops.py
and the hypothesis test of the expression interpreters). This is how "the thing that is proved
is the thing that runs" holds by construction.

``known_false``/``known_true`` let the one definition skip work whose condition is already
decided: always for concrete values (this is what makes the concrete step fast), for Z3 terms
only when the condition is literally ``False``/``True`` (skipping then builds the same formula
``If(False, a, b) = b`` would simplify to). ``note`` records what happened for the runtime's log;
the symbolic instantiation ignores it.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import z3


class _Operators:
    """Comparisons and arithmetic: Python's operators mean the same on values and Z3 terms."""

    def eq(self, a, b):
        return a == b

    def ne(self, a, b):
        return a != b

    def lt(self, a, b):
        return a < b

    def le(self, a, b):
        return a <= b

    def gt(self, a, b):
        return a > b

    def ge(self, a, b):
        return a >= b

    def add(self, a, b):
        return a + b

    def sub(self, a, b):
        return a - b

    def mul(self, a, b):
        return a * b


class PyOps(_Operators):
    """Concrete semantics: booleans, ints and enum values as Python strings."""

    symbolic = False
    true, false = True, False

    def __init__(self, reference: bool = False) -> None:
        # reference=True: no shortcut at all (every branch evaluated, guards by the same
        # interpreter as Z3Ops, domains checked): the concrete twin of the symbolic
        # instantiation, against which the fast runtime is checked (verify/conformance.py).
        self.reference = reference
        self.log: list[str] | None = None  # the runtime's log of the current step, when kept
        self.fires: list | None = None  # (origin, transition) of every edge taken, when recorded

    def known_false(self, c) -> bool:
        return not c and not self.reference

    def known_true(self, c) -> bool:
        return bool(c) and not self.reference

    def note(self, cond, text) -> None:
        """Log ``text()`` when ``cond`` holds (``text`` is a callable: built only when logged)."""
        if cond and self.log is not None:
            self.log.append(text())

    def fired(self, cond, origin: str, transition) -> None:
        """Record a mode transition taken (for instrumentation such as the fuzz's recorder)."""
        if cond and self.fires is not None:
            self.fires.append((origin, transition))

    def bool(self, v: bool):
        return bool(v)

    def int(self, v: int):
        return int(v)

    def enum(self, domain: Sequence[str], value: str):
        # Checked only in the reference: the step definition makes the same calls under Z3Ops,
        # which checks every constant against its domain (the runtime adapter validates inputs).
        if self.reference and value not in domain:
            raise ValueError(f"{value!r} not in {tuple(domain)}")
        return value

    def ite(self, c, a, b):
        return a if c else b

    def and_(self, *xs):
        return all(xs)

    def or_(self, *xs):
        return any(xs)

    def not_(self, x):
        return not x


    def div(self, a, b):
        return a / b if b != 0 else 0.0

    def neg(self, a):
        return -a

    def max_(self, a, b):
        return a if a >= b else b

    def real(self, v):
        return v


# Z3 declares an enumeration sort's name once per context, so sorts are shared by every Z3Ops
# of a context: one sort per distinct tuple of values.
_SORTS: dict[tuple[int, tuple[str, ...]], tuple[z3.SortRef, dict[str, Any]]] = {}


class Z3Ops(_Operators):
    """Symbolic semantics: Z3 Bool/Int/Real terms; each enum domain is one Z3 EnumSort."""

    symbolic = True
    reference = True

    def __init__(self, ctx: z3.Context | None = None):
        self.ctx = ctx or z3.main_ctx()
        self.true, self.false = z3.BoolVal(True, self.ctx), z3.BoolVal(False, self.ctx)

    def known_false(self, c) -> bool:
        return z3.is_false(c)

    def known_true(self, c) -> bool:
        return z3.is_true(c)

    def note(self, cond, text) -> None:
        pass

    def fired(self, cond, origin: str, transition) -> None:
        pass

    # -- enum sorts
    def sort(self, domain: Sequence[str]) -> z3.SortRef:
        return self._enum(tuple(domain))[0]

    def _enum(self, domain: tuple[str, ...]):
        key = (id(self.ctx), domain)
        if key not in _SORTS:
            name = f"E{len(_SORTS)}_" + "_".join(domain)[:120]
            sort, consts = z3.EnumSort(name, list(domain), ctx=self.ctx)
            _SORTS[key] = (sort, dict(zip(domain, consts)))
        return _SORTS[key]

    def enum(self, domain: Sequence[str], value: str):
        sort, consts = self._enum(tuple(domain))
        if value not in consts:
            raise ValueError(f"{value!r} not in {tuple(domain)}")
        return consts[value]

    def enum_var(self, name: str, domain: Sequence[str]):
        return z3.Const(name, self.sort(domain))

    def enum_value(self, domain: Sequence[str], term) -> str:
        """The Python value of an evaluated enum constant."""
        sort, consts = self._enum(tuple(domain))
        for value, const in consts.items():
            if z3.eq(term, const):
                return value
        raise ValueError(f"not a value of {tuple(domain)}: {term}")

    # -- primitives
    def bool(self, v: bool):
        return z3.BoolVal(bool(v), self.ctx)

    def int(self, v: int):
        return z3.IntVal(int(v), self.ctx)

    def real(self, v):
        from fractions import Fraction
        f = Fraction(v)
        return z3.RealVal(f"{f.numerator}/{f.denominator}", self.ctx)

    def ite(self, c, a, b):
        if z3.is_true(c):
            return a
        if z3.is_false(c):
            return b
        return z3.If(c, a, b)

    def and_(self, *xs):
        xs = [x for x in xs if not z3.is_true(x)]
        if any(z3.is_false(x) for x in xs):
            return self.false
        return xs[0] if len(xs) == 1 else (z3.And(*xs) if xs else self.true)

    def or_(self, *xs):
        xs = [x for x in xs if not z3.is_false(x)]
        if any(z3.is_true(x) for x in xs):
            return self.true
        return xs[0] if len(xs) == 1 else (z3.Or(*xs) if xs else self.false)

    def not_(self, x):
        return z3.Not(x)


    def div(self, a, b):
        # Total division, as the Python interpreter of the expression language defines it.
        zero = z3.RealVal(0, self.ctx)
        a, b = z3.ToReal(a) if a.sort() == z3.IntSort(self.ctx) else a, \
            z3.ToReal(b) if b.sort() == z3.IntSort(self.ctx) else b
        return z3.If(b == zero, zero, a / b)

    def neg(self, a):
        return -a

    def max_(self, a, b):
        return z3.If(a >= b, a, b)
