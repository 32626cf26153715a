"""The guard and condition expression language: parse safely, type-check, interpret.

Guards of mode transitions and conditions of FD monitors are short boolean expressions over
declared names::

    not cam_done
    transfer_target == 'science' and role == 'active'
    prop_temperature_c > 50.0 or prop_pressure_atm > 5

Grammar (lowest precedence first)::

    expr   := or ('implies' expr)?          (a implies b  is read as  not a or b)
    or     := and ('or' and)*
    and    := not ('and' not)*
    not    := 'not' not | cmp
    cmp    := sum (('=='|'!='|'<'|'<='|'>'|'>=') sum)?
    sum    := term (('+'|'-') term)*
    term   := unary (('*'|'/') unary)*
    unary  := '-' unary | atom
    atom   := NUMBER | STRING | 'true' | 'false' | NAME | 'next' '(' NAME ')' | '(' expr ')'
    NAME   := IDENT ('.' IDENT)*

Dotted names and ``next(NAME)`` exist for properties over the formation (``dsc.role``,
``next(osc.mode)``, ``link.dsc_to_osc.in_flight``); which names exist is decided by the symbol
table of the place the expression is written in, so a guard that uses one gets "unknown name".
``next(x)`` parses to the variable named ``next(x)``: every interpreter just looks it up.

Text is parsed by a hand-written recursive-descent parser into frozen AST nodes; nothing is ever
passed to ``eval``. An expression has two interpreters that must agree, both written against
the :class:`Backend` interface and driven by :func:`fold`: :class:`PythonBackend` (compiles to
closures for the runtime) and the Z3 backend in ``visors_logic.verify``.
"""
from __future__ import annotations

import operator
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

# ---------------------------------------------------------------- types

@dataclass(frozen=True)
class Type:
    """A value type: ``bool``, ``int``, ``float`` or ``enum`` (with its values)."""

    kind: str
    values: tuple[str, ...] = ()

    def __str__(self) -> str:
        return f"enum{{{', '.join(self.values)}}}" if self.kind == "enum" else self.kind

    @property
    def numeric(self) -> bool:
        return self.kind in ("int", "float")


BOOL = Type("bool")
INT = Type("int")
FLOAT = Type("float")
STRING = Type("string")  # type of a string literal before it meets an enum


def enum(*values: str) -> Type:
    return Type("enum", tuple(values))


# ---------------------------------------------------------------- AST

@dataclass(frozen=True)
class Const:
    value: bool | int | float | str
    pos: int = 0


@dataclass(frozen=True)
class Var:
    name: str
    pos: int = 0


@dataclass(frozen=True)
class Not:
    operand: Expr
    pos: int = 0


@dataclass(frozen=True)
class BoolOp:
    op: str  # 'and' | 'or'
    operands: tuple[Expr, ...]
    pos: int = 0


@dataclass(frozen=True)
class Compare:
    op: str  # == != < <= > >=
    left: Expr
    right: Expr
    pos: int = 0


@dataclass(frozen=True)
class Arith:
    op: str  # + - * /
    left: Expr
    right: Expr
    pos: int = 0


@dataclass(frozen=True)
class Neg:
    operand: Expr
    pos: int = 0


Expr = Const | Var | Not | BoolOp | Compare | Arith | Neg

COMPARE_OPS = ("==", "!=", "<", "<=", ">", ">=")


class ExprError(ValueError):
    """A syntax or type error in an expression; ``pos`` is the 0-based character offset."""

    def __init__(self, message: str, pos: int, hint: str = ""):
        super().__init__(message)
        self.message = message
        self.pos = pos
        self.hint = hint


# ---------------------------------------------------------------- lexer / parser

_TOKEN = re.compile(r"""
    (?P<ws>\s+)
  | (?P<num>(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?)
  | (?P<str>'[^'\\]*'|"[^"\\]*")
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)*)
  | (?P<op>==|!=|<=|>=|[<>()+\-*/])
""", re.VERBOSE)

_KEYWORDS = {"and", "or", "not", "true", "false", "implies"}
NEXT = "next"  # next(name): the name's value in the next state (step properties)

# Deepest nesting of parentheses, 'not' and unary '-' an expression may use. The parser and the
# interpreters recurse over the tree, so without a bound a pathological guard would crash the
# loader with RecursionError instead of a located error.
MAX_DEPTH = 64


def _tokenize(text: str) -> list[tuple[str, str, int]]:
    tokens = []
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            ch = text[pos]
            hint = "use 'and'/'or'/'not' instead of '&&'/'||'/'!'" if ch in "&|!" else (
                "use '==' to compare" if ch == "=" else "remove the character")
            raise ExprError(f"unexpected character {ch!r}", pos, hint)
        kind = m.lastgroup
        assert kind is not None  # every alternative of the token pattern is a named group
        if kind != "ws":
            value = m.group()
            if kind == "name" and value in _KEYWORDS:
                kind = value
            tokens.append((kind, value, pos))
        pos = m.end()
    tokens.append(("end", "", len(text)))
    return tokens


class _Parser:
    def __init__(self, text: str):
        self.tokens = _tokenize(text)
        self.i = 0
        self.depth = 0

    def nest(self, pos: int) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise ExprError(f"expression nested more than {MAX_DEPTH} levels deep", pos,
                            "simplify the expression")

    def peek(self) -> tuple[str, str, int]:
        return self.tokens[self.i]

    def take(self) -> tuple[str, str, int]:
        tok = self.tokens[self.i]
        self.i += 1
        return tok

    def expect_op(self, value: str) -> None:
        kind, got, pos = self.take()
        if got != value or kind != "op":
            raise ExprError(f"expected {value!r} but found {got or 'end of expression'!r}", pos,
                            f"add the missing {value!r}")

    def parse(self) -> Expr:
        if self.peek()[0] == "end":
            raise ExprError("empty expression", 0, "write a condition such as 'x > 1'")
        node = self.parse_implies()
        kind, value, pos = self.peek()
        if kind != "end":
            raise ExprError(f"unexpected {value!r} after a complete expression", pos,
                            "join conditions with 'and' / 'or'")
        return node

    def parse_implies(self) -> Expr:
        pos = self.peek()[2]
        left = self.parse_or()
        if self.peek()[0] != "implies":
            return left
        self.take()
        self.nest(pos)
        right = self.parse_implies()  # right-associative, as in logic
        self.depth -= 1
        # Desugared here, so no interpreter or code generator needs to know the operator.
        return BoolOp("or", (Not(left, pos), right), pos)

    def parse_or(self) -> Expr:
        pos = self.peek()[2]
        items = [self.parse_and()]
        while self.peek()[0] == "or":
            self.take()
            items.append(self.parse_and())
        return items[0] if len(items) == 1 else BoolOp("or", tuple(items), pos)

    def parse_and(self) -> Expr:
        pos = self.peek()[2]
        items = [self.parse_not()]
        while self.peek()[0] == "and":
            self.take()
            items.append(self.parse_not())
        return items[0] if len(items) == 1 else BoolOp("and", tuple(items), pos)

    def parse_not(self) -> Expr:
        if self.peek()[0] == "not":
            pos = self.take()[2]
            self.nest(pos)
            node = Not(self.parse_not(), pos)
            self.depth -= 1
            return node
        return self.parse_cmp()

    def parse_cmp(self) -> Expr:
        left = self.parse_sum()
        kind, value, pos = self.peek()
        if kind == "op" and value in COMPARE_OPS:
            self.take()
            right = self.parse_sum()
            nxt = self.peek()
            if nxt[0] == "op" and nxt[1] in COMPARE_OPS:
                raise ExprError("comparisons cannot be chained", nxt[2],
                                "write 'a < b and b < c'")
            return Compare(value, left, right, pos)
        return left

    def parse_sum(self) -> Expr:
        node = self.parse_term()
        while self.peek()[0] == "op" and self.peek()[1] in "+-":
            _, op, pos = self.take()
            node = Arith(op, node, self.parse_term(), pos)
        return node

    def parse_term(self) -> Expr:
        node = self.parse_unary()
        while self.peek()[0] == "op" and self.peek()[1] in "*/":
            _, op, pos = self.take()
            node = Arith(op, node, self.parse_unary(), pos)
        return node

    def parse_unary(self) -> Expr:
        if self.peek()[:2] == ("op", "-"):
            pos = self.take()[2]
            self.nest(pos)
            node = Neg(self.parse_unary(), pos)
            self.depth -= 1
            return node
        return self.parse_atom()

    def parse_atom(self) -> Expr:
        kind, value, pos = self.take()
        if kind == "num":
            number = float(value) if any(c in value for c in ".eE") else int(value)
            return Const(number, pos)
        if kind == "str":
            return Const(value[1:-1], pos)
        if kind in ("true", "false"):
            return Const(kind == "true", pos)
        if kind == "name" and value == NEXT and self.peek()[:2] == ("op", "("):
            self.take()
            inner_kind, inner, inner_pos = self.take()
            if inner_kind != "name":
                raise ExprError(f"next() takes a name, not {inner or 'end of expression'!r}", inner_pos,
                                "write next(<member>.<field>), e.g. next(dsc.mode)")
            self.expect_op(")")
            return Var(f"{NEXT}({inner})", pos)
        if kind == "name":
            return Var(value, pos)
        if kind == "op" and value == "(":
            self.nest(pos)
            node = self.parse_implies()
            self.expect_op(")")
            self.depth -= 1
            return node
        found = value or "end of expression"
        raise ExprError(f"expected a value but found {found!r}", pos,
                        "complete the expression (a name, number, 'text', true or false)")


def parse(text: str) -> Expr:
    """Parse expression text into an AST; raise :class:`ExprError` with the offset of a problem."""
    if not isinstance(text, str):
        raise ExprError(f"an expression must be text, not {type(text).__name__}", 0,
                        "quote the expression")
    return _Parser(text).parse()


# ---------------------------------------------------------------- type checking

def typecheck(expr: Expr, symbols: Mapping[str, Type]) -> Type:
    """Return the type of ``expr``; raise :class:`ExprError` for unknown names or type errors."""

    if isinstance(expr, Const):
        v = expr.value
        if isinstance(v, bool):
            return BOOL
        if isinstance(v, int):
            return INT
        if isinstance(v, float):
            return FLOAT
        return STRING
    if isinstance(expr, Var):
        if expr.name not in symbols:
            close = _closest(expr.name, symbols)
            hint = f"did you mean {close!r}?" if close else "declare it or fix the spelling"
            raise ExprError(f"unknown name {expr.name!r}", expr.pos, hint)
        return symbols[expr.name]
    if isinstance(expr, Not):
        _want_bool(expr.operand, symbols, "'not'")
        return BOOL
    if isinstance(expr, BoolOp):
        for item in expr.operands:
            _want_bool(item, symbols, f"'{expr.op}'")
        return BOOL
    if isinstance(expr, Neg):
        t = typecheck(expr.operand, symbols)
        if not t.numeric:
            raise ExprError(f"'-' needs a number, not {t}", expr.pos)
        return t
    if isinstance(expr, Arith):
        lt, rt = typecheck(expr.left, symbols), typecheck(expr.right, symbols)
        if not (lt.numeric and rt.numeric):
            raise ExprError(f"'{expr.op}' needs numbers, not {lt} and {rt}", expr.pos)
        return FLOAT if FLOAT in (lt, rt) or expr.op == "/" else INT
    if isinstance(expr, Compare):
        return _check_compare(expr, symbols)
    raise TypeError(f"not an expression node: {expr!r}")


def _want_bool(expr: Expr, symbols: Mapping[str, Type], where: str) -> None:
    t = typecheck(expr, symbols)
    if t != BOOL:
        raise ExprError(f"{where} needs a boolean, not {t}", _pos(expr),
                        "compare the value, e.g. 'x > 0'")


def _check_compare(expr: Compare, symbols: Mapping[str, Type]) -> Type:
    lt, rt = typecheck(expr.left, symbols), typecheck(expr.right, symbols)
    if lt.numeric and rt.numeric:
        return BOOL
    ordered = expr.op not in ("==", "!=")
    if lt.kind == "enum" or rt.kind == "enum":
        enum_t, other, other_expr = (lt, rt, expr.right) if lt.kind == "enum" else (rt, lt, expr.left)
        if ordered:
            raise ExprError(f"'{expr.op}' cannot order enum values", expr.pos, "use '==' or '!='")
        if other == enum_t:
            return BOOL
        if other == STRING and isinstance(other_expr, Const):
            if other_expr.value not in enum_t.values:
                raise ExprError(f"{other_expr.value!r} is not one of {', '.join(enum_t.values)}",
                                other_expr.pos, f"use one of {', '.join(enum_t.values)}")
            return BOOL
    elif lt == BOOL and rt == BOOL and not ordered:
        return BOOL
    raise ExprError(f"cannot compare {lt} with {rt} using '{expr.op}'", expr.pos,
                    "compare values of the same type")


def _pos(expr: Expr) -> int:
    return getattr(expr, "pos", 0)


def _closest(name: str, symbols: Mapping[str, Any]) -> str | None:
    import difflib
    found = difflib.get_close_matches(name, list(symbols), n=1, cutoff=0.7)
    return found[0] if found else None


def names(expr: Expr) -> frozenset[str]:
    """The variable names an expression reads."""
    if isinstance(expr, Var):
        return frozenset([expr.name])
    if isinstance(expr, (Not, Neg)):
        return names(expr.operand)
    if isinstance(expr, BoolOp):
        return frozenset().union(*(names(e) for e in expr.operands))
    if isinstance(expr, (Compare, Arith)):
        return names(expr.left) | names(expr.right)
    return frozenset()


def render(expr: Expr) -> str:
    """Canonical text of an expression (fully parenthesised where precedence needs it)."""
    if isinstance(expr, Const):
        v = expr.value
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return f"'{v}'"
        return repr(v)
    if isinstance(expr, Var):
        return expr.name
    if isinstance(expr, Not):
        return f"not {_wrap(expr.operand)}"
    if isinstance(expr, Neg):
        return f"-{_wrap(expr.operand)}"
    if isinstance(expr, BoolOp):
        return f" {expr.op} ".join(_wrap(e) for e in expr.operands)
    return f"{_wrap(expr.left)} {expr.op} {_wrap(expr.right)}"


def _wrap(expr: Expr) -> str:
    text = render(expr)
    return f"({text})" if isinstance(expr, (BoolOp, Compare, Arith)) else text


# ---------------------------------------------------------------- interpreters

T = TypeVar("T")


class Backend(Protocol[T]):
    """What an interpreter provides; :func:`fold` drives it over an AST."""

    def const(self, value: bool | int | float | str, context: Type | None) -> T: ...
    def var(self, name: str) -> T: ...
    def not_(self, operand: T) -> T: ...
    def and_(self, operands: list[T]) -> T: ...
    def or_(self, operands: list[T]) -> T: ...
    def compare(self, op: str, left: T, right: T) -> T: ...
    def arith(self, op: str, left: T, right: T) -> T: ...
    def neg(self, operand: T) -> T: ...


def fold(expr: Expr, backend: Backend[T], symbols: Mapping[str, Type] | None = None) -> T:
    """Interpret ``expr`` with ``backend``. ``symbols`` lets string constants learn their enum."""

    def go(e: Expr, context: Type | None = None) -> T:
        if isinstance(e, Const):
            return backend.const(e.value, context)
        if isinstance(e, Var):
            return backend.var(e.name)
        if isinstance(e, Not):
            return backend.not_(go(e.operand))
        if isinstance(e, BoolOp):
            parts = [go(x) for x in e.operands]
            return backend.and_(parts) if e.op == "and" else backend.or_(parts)
        if isinstance(e, Neg):
            return backend.neg(go(e.operand))
        if isinstance(e, Arith):
            return backend.arith(e.op, go(e.left), go(e.right))
        if isinstance(e, Compare):
            lctx = _enum_of(e.right, symbols)
            rctx = _enum_of(e.left, symbols)
            return backend.compare(e.op, go(e.left, lctx), go(e.right, rctx))
        raise TypeError(f"not an expression node: {e!r}")

    return go(expr)


def _enum_of(expr: Expr, symbols: Mapping[str, Type] | None) -> Type | None:
    if symbols and isinstance(expr, Var):
        t = symbols.get(expr.name)
        if t is not None and t.kind == "enum":
            return t
    return None


Env = Mapping[str, Any]
Fn = Callable[[Env], Any]

_CMP = {"==": operator.eq, "!=": operator.ne, "<": operator.lt, "<=": operator.le,
        ">": operator.gt, ">=": operator.ge}


def _div(a: float, b: float) -> float:
    # Total division (x / 0 = 0), the same convention the Z3 backend encodes, so the two
    # interpreters agree on every input.
    return a / b if b != 0 else 0.0


_ARITH = {"+": operator.add, "-": operator.sub, "*": operator.mul, "/": _div}


class PythonBackend:
    """Compiles an expression into a closure ``env -> value`` (no ``eval``, no AST walk at run time)."""

    def const(self, value, context):
        return lambda env: value

    def var(self, name):
        return lambda env: env[name]

    def not_(self, operand):
        return lambda env: not operand(env)

    def and_(self, operands):
        ops = tuple(operands)
        return lambda env: all(f(env) for f in ops)

    def or_(self, operands):
        ops = tuple(operands)
        return lambda env: any(f(env) for f in ops)

    def compare(self, op, left, right):
        fn = _CMP[op]
        return lambda env: fn(left(env), right(env))

    def arith(self, op, left, right):
        fn = _ARITH[op]
        return lambda env: fn(left(env), right(env))

    def neg(self, operand):
        return lambda env: -operand(env)


def compile_python(expr: Expr) -> Fn:
    """A fast Python callable for ``expr``."""
    return fold(expr, PythonBackend())


def evaluate(expr: Expr, env: Env) -> Any:
    """Evaluate ``expr`` once in ``env`` (convenience for tests and tools)."""
    return compile_python(expr)(env)

