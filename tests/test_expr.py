"""The guard/condition expression language: precedence, located errors, types, no eval.

Expected values are computed in this file by a tiny reference evaluator over trees the test
builds itself; the parser under test only ever sees text.
"""
from __future__ import annotations

import builtins
import operator

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from visors_logic.spec import expr as E

SYMBOLS = {
    "a": E.BOOL, "b": E.BOOL, "c": E.BOOL,
    "x": E.INT, "y": E.INT, "t": E.FLOAT,
    "mode": E.enum("standby", "transfer", "science", "safe"),
    "role": E.enum("active", "passive"),
    "cam_done": E.BOOL, "transfer_target": E.enum("science", "standby"),
}


def value(text, **env):
    tree = E.parse(text)
    E.typecheck(tree, SYMBOLS)
    return E.evaluate(tree, env)


def error(text, symbols=SYMBOLS):
    with pytest.raises(E.ExprError) as info:
        E.typecheck(E.parse(text), symbols)
    return info.value


# ------------------------------------------------------------------ precedence

def test_and_binds_tighter_than_or():
    tree = E.parse("a or b and c")
    assert isinstance(tree, E.BoolOp) and tree.op == "or"
    assert isinstance(tree.operands[1], E.BoolOp) and tree.operands[1].op == "and"
    assert value("a or b and c", a=True, b=False, c=False) is True
    assert value("(a or b) and c", a=True, b=False, c=False) is False


def test_not_binds_tighter_than_and():
    tree = E.parse("not a and b")
    assert isinstance(tree, E.BoolOp) and tree.op == "and"
    assert isinstance(tree.operands[0], E.Not)
    assert value("not a and b", a=False, b=False) is False
    assert value("not (a and b)", a=False, b=False) is True


def test_comparison_binds_tighter_than_not_and_or():
    assert value("not x > 3", x=5) is False
    assert value("x > 3 and y < 2 or a", x=5, y=1, a=False) is True
    tree = E.parse("x > 3 and y < 2")
    assert all(isinstance(o, E.Compare) for o in tree.operands)


def test_arithmetic_precedence():
    assert value("1 + 2 * 3 == 7") is True
    assert value("(1 + 2) * 3 == 9") is True
    assert value("10 - 4 - 3 == 3") is True        # left associative
    assert value("-x * 2 == -6", x=3) is True
    assert value("2 * -x + 1 == -5", x=3) is True
    assert value("8 / 2 / 2 == 2") is True


def test_or_is_flat_and_left_to_right():
    tree = E.parse("a or b or c")
    assert tree.op == "or" and len(tree.operands) == 3


def test_chained_comparison_is_rejected():
    err = error("1 < x < 3")
    assert "chained" in err.message
    assert err.pos == len("1 < x ")


# ------------------------------------------------------------------ errors with positions

@pytest.mark.parametrize("text,pos,needle", [
    ("x >", 3, "expected a value"),
    ("x > ", 4, "expected a value"),
    ("(a and b", 8, "expected ')'"),
    ("a && b", 2, "unexpected character '&'"),
    ("a || b", 2, "unexpected character '|'"),
    ("!a", 0, "unexpected character '!'"),
    ("x = 1", 2, "unexpected character '='"),
    ("a b", 2, "unexpected 'b' after a complete expression"),
    ("", 0, "empty expression"),
    ("   ", 0, "empty expression"),
    ("a and", 5, "expected a value"),
    ("mode == 'safe", 8, "unexpected character"),
    ("x > 1 )", 6, "unexpected ')'"),
    ("a $ b", 2, "unexpected character '$'"),
])
def test_syntax_errors_have_positions(text, pos, needle):
    with pytest.raises(E.ExprError) as info:
        E.parse(text)
    assert needle in info.value.message
    assert info.value.pos == pos


def test_error_hints():
    with pytest.raises(E.ExprError) as info:
        E.parse("a && b")
    assert "'and'" in info.value.hint
    with pytest.raises(E.ExprError) as info:
        E.parse("x = 1")
    assert "==" in info.value.hint


def test_non_text_is_an_error():
    with pytest.raises(E.ExprError):
        E.parse(42)


def test_deep_nesting_is_an_error_not_a_crash():
    for text in ["(" * 500 + "a" + ")" * 500, "not " * 2000 + "a", "-" * 2000 + "1"]:
        with pytest.raises(E.ExprError) as info:
            E.typecheck(E.parse(text), SYMBOLS)
        assert "nested" in info.value.message
    # moderate nesting is fine
    assert value("(" * 20 + "a" + ")" * 20, a=True) is True


# ------------------------------------------------------------------ type checking

def test_enum_literal_not_in_enum():
    err = error("mode == 'sience'")
    assert "'sience' is not one of standby, transfer, science, safe" in err.message
    assert err.pos == len("mode == ")
    err = error("'activ' != role")
    assert "'activ'" in err.message and err.pos == 0


def test_enum_ordering_is_rejected():
    for op in ("<", "<=", ">", ">="):
        err = error(f"mode {op} 'safe'")
        assert "cannot order enum values" in err.message
        assert err.pos == len("mode ")


def test_enums_of_different_types_do_not_compare():
    assert "cannot compare" in error("mode == role").message


def test_unknown_name_with_did_you_mean():
    err = error("not cam_dne")
    assert "unknown name 'cam_dne'" in err.message
    assert err.hint == "did you mean 'cam_done'?"
    assert err.pos == 4
    err = error("zzz and a")
    assert "unknown name 'zzz'" in err.message and "did you mean" not in err.hint


@pytest.mark.parametrize("text,needle", [
    ("a and x", "'and' needs a boolean"),
    ("not x", "'not' needs a boolean"),
    ("a + 1 > 0", "'+' needs numbers"),
    ("-a", "'-' needs a number"),
    ("a > b", "cannot compare bool with bool using '>'"),
    ("a == 1", "cannot compare bool with int"),
    ("x == 'science'", "cannot compare int with string"),
])
def test_type_errors(text, needle):
    assert needle in error(text).message


def test_result_types():
    assert E.typecheck(E.parse("x + 1"), SYMBOLS) == E.INT
    assert E.typecheck(E.parse("x / 2"), SYMBOLS) == E.FLOAT
    assert E.typecheck(E.parse("t * x"), SYMBOLS) == E.FLOAT
    assert E.typecheck(E.parse("x > t"), SYMBOLS) == E.BOOL
    assert E.typecheck(E.parse("mode"), SYMBOLS) == SYMBOLS["mode"]


def test_names():
    assert E.names(E.parse("a and (x > y or mode == 'safe')")) == {"a", "x", "y", "mode"}


# ------------------------------------------------------------------ no eval

@pytest.mark.parametrize("text", [
    "__import__('os')",
    "__import__('os').system('true')",
    "open('/etc/passwd')",
    "a.__class__",
    "[x for x in a]",
    "lambda: 1",
    "a if b else c",
    "x ** 2",
    "x[0]",
    "f(x)",
])
def test_python_syntax_is_not_an_expression(text):
    with pytest.raises(E.ExprError):
        E.typecheck(E.parse(text), SYMBOLS)


def test_never_calls_eval_exec_or_compile(monkeypatch):
    def forbidden(*args, **kwargs):
        raise AssertionError("eval/exec/compile used")
    for name in ("eval", "exec", "compile"):
        monkeypatch.setattr(builtins, name, forbidden)
    tree = E.parse("a and not b or x + 2 * y >= 7 and mode != 'safe'")
    E.typecheck(tree, SYMBOLS)
    fn = E.compile_python(tree)
    assert fn(dict(a=True, b=False, x=1, y=3, mode="standby")) is True
    assert E.evaluate(tree, dict(a=False, b=False, x=1, y=2, mode="standby")) is False
    with pytest.raises(E.ExprError):
        E.parse("__import__('os')")


# ------------------------------------------------------------------ python evaluation

@pytest.mark.parametrize("text,env,expected", [
    ("not cam_done", {"cam_done": False}, True),
    ("not cam_done", {"cam_done": True}, False),
    ("transfer_target == 'science'", {"transfer_target": "science"}, True),
    ("transfer_target == 'science'", {"transfer_target": "standby"}, False),
    ("role == 'passive' and mode != 'safe'", {"role": "passive", "mode": "science"}, True),
    ("t > 50.0", {"t": 50.0}, False),
    ("t > 50.0", {"t": 50.5}, True),
    ("t >= 50", {"t": 50.0}, True),
    ("x / 0 == 0", {"x": 7}, True),          # total division, the convention both backends use
    ("1e3 == 1000", {}, True),
    (".5 + .5 == 1", {}, True),
    ("true and not false", {}, True),
    ("a == b", {"a": True, "b": True}, True),
])
def test_evaluation_examples(text, env, expected):
    assert value(text, **env) is expected


# Random boolean/arithmetic trees built here, rendered as fully parenthesised text, and
# evaluated by this reference evaluator; the parser + python backend must agree.
_BOOL_OPS = {"and": all, "or": any}
_CMP = {"==": operator.eq, "!=": operator.ne, "<": operator.lt, "<=": operator.le,
        ">": operator.gt, ">=": operator.ge}

ints = st.recursive(
    st.one_of(st.integers(0, 9).map(lambda n: ("num", n)), st.sampled_from([("var", "x"), ("var", "y")])),
    lambda inner: st.one_of(
        st.tuples(st.sampled_from(["+", "-", "*"]), inner, inner),
        inner.map(lambda e: ("neg", e))),
    max_leaves=6)

bools = st.recursive(
    st.one_of(st.sampled_from([("var", "a"), ("var", "b"), ("var", "c"), ("lit", True), ("lit", False)]),
              st.tuples(st.just("cmp"), st.sampled_from(sorted(_CMP)), ints, ints)),
    lambda inner: st.one_of(
        inner.map(lambda e: ("not", e)),
        st.tuples(st.sampled_from(["and", "or"]), st.lists(inner, min_size=2, max_size=3))),
    max_leaves=8)


def render(e):
    tag = e[0]
    if tag == "num":
        return str(e[1])
    if tag == "var":
        return e[1]
    if tag == "lit":
        return "true" if e[1] else "false"
    if tag == "neg":
        return f"-({render(e[1])})"
    if tag == "not":
        return f"not ({render(e[1])})"
    if tag == "cmp":
        return f"({render(e[2])}) {e[1]} ({render(e[3])})"
    if tag in ("and", "or"):
        return f" {tag} ".join(f"({render(x)})" for x in e[1])
    return f"({render(e[1])}) {tag} ({render(e[2])})"


def reference(e, env):
    tag = e[0]
    if tag == "num":
        return e[1]
    if tag == "var":
        return env[e[1]]
    if tag == "lit":
        return e[1]
    if tag == "neg":
        return -reference(e[1], env)
    if tag == "not":
        return not reference(e[1], env)
    if tag == "cmp":
        return _CMP[e[1]](reference(e[2], env), reference(e[3], env))
    if tag in ("and", "or"):
        return _BOOL_OPS[tag](reference(x, env) for x in e[1])
    a, b = reference(e[1], env), reference(e[2], env)
    return {"+": a + b, "-": a - b, "*": a * b}[tag]


@settings(max_examples=150, deadline=None)
@given(bools, st.booleans(), st.booleans(), st.booleans(), st.integers(-5, 5), st.integers(-5, 5))
def test_python_backend_matches_reference(tree, a, b, c, x, y):
    env = dict(a=a, b=b, c=c, x=x, y=y)
    text = render(tree)
    parsed = E.parse(text)
    assert E.typecheck(parsed, SYMBOLS) == E.BOOL
    assert E.evaluate(parsed, env) == reference(tree, env)
    # the canonical rendering parses back to an expression with the same meaning
    again = E.parse(E.render(parsed))
    assert E.evaluate(again, env) == reference(tree, env)


@settings(max_examples=150, deadline=None)
@given(st.text(alphabet=st.sampled_from(list("ab xy()=!<>+-*/'notadr0123.&|_")), max_size=30))
def test_random_text_gives_expr_error_or_a_tree(text):
    try:
        tree = E.parse(text)
    except E.ExprError as exc:
        assert 0 <= exc.pos <= len(text)
        return
    try:
        E.typecheck(tree, SYMBOLS)
    except E.ExprError as exc:
        assert 0 <= exc.pos <= len(text)
