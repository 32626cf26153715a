"""The Z3 interpreter of the expression language agrees with the Python one."""
import z3
from hypothesis import given, settings
from hypothesis import strategies as st

from visors_logic.semantics.exprs import interpret, z3_vars
from visors_logic.semantics.ops import PyOps, Z3Ops
from visors_logic.spec import expr as E

SYMBOLS = {"a": E.BOOL, "b": E.BOOL, "i": E.INT, "j": E.INT, "x": E.FLOAT,
           "m": E.enum("science", "standby", "safe")}

ints = st.integers(-4, 4)
# Dyadic values keep float arithmetic exact, so the reals of Z3 and Python floats agree.
halves = st.integers(-8, 8).map(lambda n: n / 2)


def numeric(depth):
    leaf = st.one_of(ints.map(lambda v: str(v)), halves.map(repr), st.sampled_from(["i", "j", "x"]))
    if depth == 0:
        return leaf
    sub = numeric(depth - 1)
    return st.one_of(leaf, st.tuples(sub, st.sampled_from("+-*"), sub).map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
                     sub.map(lambda s: f"-{s}"))


def boolean(depth):
    cmp = st.tuples(numeric(1), st.sampled_from(E.COMPARE_OPS), numeric(1)).map(lambda t: f"{t[0]} {t[1]} {t[2]}")
    enum_cmp = st.tuples(st.sampled_from(["==", "!="]), st.sampled_from(["science", "standby", "safe"])).map(
        lambda t: f"m {t[0]} '{t[1]}'")
    leaf = st.one_of(st.sampled_from(["a", "b", "true", "false"]), cmp, enum_cmp)
    if depth == 0:
        return leaf
    sub = boolean(depth - 1)
    return st.one_of(leaf, sub.map(lambda s: f"not ({s})"),
                     st.tuples(sub, st.sampled_from(["and", "or"]), sub).map(lambda t: f"({t[0]}) {t[1]} ({t[2]})"),
                     st.tuples(sub, st.sampled_from(["==", "!="]), sub).map(lambda t: f"({t[0]}) {t[1]} ({t[2]})"))


env_st = st.fixed_dictionaries({"a": st.booleans(), "b": st.booleans(), "i": ints, "j": ints, "x": halves,
                                "m": st.sampled_from(["science", "standby", "safe"])})


@settings(max_examples=300, deadline=None)
@given(boolean(2), env_st)
def test_z3_and_python_agree(text, env):
    tree = E.parse(text)
    assert E.typecheck(tree, SYMBOLS) == E.BOOL
    expected = E.evaluate(tree, env)
    ops = Z3Ops()
    zvars = z3_vars(SYMBOLS, ops, "v_")
    term = interpret(tree, ops, zvars, SYMBOLS)
    subs = [(zvars["a"], z3.BoolVal(env["a"])), (zvars["b"], z3.BoolVal(env["b"])),
            (zvars["i"], z3.IntVal(env["i"])), (zvars["j"], z3.IntVal(env["j"])),
            (zvars["x"], ops.real(env["x"])), (zvars["m"], ops.enum(SYMBOLS["m"].values, env["m"]))]
    value = z3.simplify(z3.substitute(term, *subs))
    assert z3.is_true(value) == bool(expected), (text, env, value)
    # The concrete instantiation of the same interpreter agrees as well.
    assert bool(interpret(tree, PyOps(), env, SYMBOLS)) == bool(expected)


def test_total_division_matches():
    tree = E.parse("x / 0 == 0")
    ops = Z3Ops()
    zvars = z3_vars({"x": E.FLOAT}, ops)
    solver = z3.Solver()
    solver.add(z3.Not(interpret(tree, ops, zvars, {"x": E.FLOAT})))
    assert solver.check() == z3.unsat
    assert E.evaluate(tree, {"x": 3.0}) is True
