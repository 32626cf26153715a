"""Table checks by Z3 over the IR: the L2 table and the FD monitor table.

The L2 response of a member is taken from :class:`~.encode.MemberEncoding` (the same encoding
the formation proofs use), over symbolic inputs, so each check is one solver query however
large the table grows. Each check returns a :class:`TableVerdict` with a witness input when it
fails.
"""
from __future__ import annotations

from dataclasses import dataclass

import z3

from ..semantics.exprs import interpret, z3_vars
from ..semantics.member import MemberEncoding
from ..semantics.ops import Z3Ops
from ..spec import ir


@dataclass
class TableVerdict:
    holds: bool
    witness: dict | None = None
    detail: str = ""


def mirror_map(spec: ir.Spec) -> dict[str, str]:
    """Each L2 input's counterpart in the remote's view (``spec.facts.mirror``: FSW App Local
    <-> FSW App Remote, ...); an input without one is shared by both views (the link)."""
    inputs = spec.fault_response.l2.inputs
    mirror = spec.facts.mirror
    return {n: mirror[n] if mirror.get(n) in inputs else n for n in inputs}


class L2Checker:
    def __init__(self, spec: ir.Spec):
        self.spec = spec
        self.ops = Z3Ops()
        self.enc = MemberEncoding(spec, self.ops)
        self.inputs = spec.fault_response.l2.inputs
        self.rows = spec.fault_response.l2.rows

    def bits(self, prefix: str) -> dict:
        return {n: z3.Bool(f"{prefix}{n}") for n in self.inputs}

    def l2(self, statuses: dict, role):
        """(level, role response, mode response) of the L2 block for ``role``."""
        full = {s.id: z3.BoolVal(s.polarity == "working") for s in self.spec.statuses}
        full.update(statuses)
        dec, _ = self.enc._level("L2", full, role, [], [])
        return dec

    def _witness(self, model, bits: dict) -> dict:
        return {"inputs": "".join("1" if z3.is_true(model.eval(bits[n], True)) else "0"
                                  for n in self.inputs)}

    def complete(self) -> TableVerdict:
        b = self.bits("x_")
        s = z3.Solver()
        s.add(*[z3.Not(self.enc.row_matches(r, b)) for r in self.rows])
        if s.check() == z3.sat:
            w = self._witness(s.model(), b)
            return TableVerdict(False, w, f"no row matches input {w['inputs']}")
        return TableVerdict(True)

    def deterministic(self) -> TableVerdict:
        b = self.bits("x_")
        for i, ri in enumerate(self.rows):
            for rj in self.rows[i + 1:]:
                s = z3.Solver()
                s.add(self.enc.row_matches(ri, b), self.enc.row_matches(rj, b))
                if s.check() == z3.sat:
                    w = self._witness(s.model(), b)
                    w["rows"] = [ri.index, rj.index]
                    return TableVerdict(False, w, f"rows {ri.index} ({ri.pattern}) and {rj.index} "
                                        f"({rj.pattern}) both match {w['inputs']}; the runtime "
                                        f"takes the first")
        return TableVerdict(True)

    def role_wellformed(self) -> TableVerdict:
        b = self.bits("x_")
        enc = self.enc
        act = self.l2(b, enc.role_c(enc.active))
        pas = self.l2(b, enc.role_c(enc.passive))
        s = z3.Solver()
        s.add(z3.Or(act["role_resp"] == enc.rresp("recv_switch"), pas["role_resp"] == enc.rresp("send_switch")))
        if s.check() == z3.sat:
            m = s.model()
            w = self._witness(m, b)
            bad = "active gets recv_switch" if z3.is_true(m.eval(act["role_resp"] == enc.rresp("recv_switch"))) \
                else "passive gets send_switch"
            return TableVerdict(False, w, f"{bad} on input {w['inputs']}")
        return TableVerdict(True)

    def mirror_map(self) -> dict[str, str]:
        return mirror_map(self.spec)

    def congruent(self) -> TableVerdict:
        """Mirrored views give paired role responses and equal mode responses.

        Only where both views can be consistent: every shared input (the link) working and at
        least one member's software running; with the link down principle 4 governs and the
        formation proofs check both members' choices.
        """
        enc = self.enc
        mirror = self.mirror_map()
        b = self.bits("x_")
        mb = {n: b[mirror[n]] for n in self.inputs}
        shared = [n for n in self.inputs if mirror[n] == n]
        app = self.spec.facts.app_status
        app_pair = [b[app], b[mirror[app]]] if app in b else []
        pre = [b[n] for n in shared] + ([z3.Or(*app_pair)] if app_pair else [])
        a = self.l2(b, enc.role_c(enc.active))
        p = self.l2(mb, enc.role_c(enc.passive))
        send, recv, none = enc.rresp("send_switch"), enc.rresp("recv_switch"), enc.rresp("no_switch")
        paired = z3.Or(z3.And(a["role_resp"] == send, p["role_resp"] == recv),
                       z3.And(a["role_resp"] == none, p["role_resp"] == none))
        same_mode = a["mode_resp"] == p["mode_resp"]
        s = z3.Solver()
        s.add(*pre)
        s.add(z3.Not(z3.And(paired, same_mode)))
        if s.check() == z3.sat:
            m = s.model()
            w = self._witness(m, b)
            w["mirror"] = "".join("1" if z3.is_true(m.eval(mb[n], True)) else "0" for n in self.inputs)
            w["active"] = {"role_response": str(m.eval(a["role_resp"])), "mode_response": str(m.eval(a["mode_resp"]))}
            w["passive"] = {"role_response": str(m.eval(p["role_resp"])), "mode_response": str(m.eval(p["mode_resp"]))}
            return TableVerdict(False, w, f"active sees {w['inputs']} -> {w['active']}, passive sees "
                                f"{w['mirror']} -> {w['passive']}")
        return TableVerdict(True)


def fd_single_definition(spec: ir.Spec) -> TableVerdict:
    seen: dict[str, int] = {}
    for m in spec.monitors:
        seen[m.status] = seen.get(m.status, 0) + 1
    twice = sorted(s for s, n in seen.items() if n > 1)
    missing = sorted(s.id for s in spec.statuses if s.id not in seen)
    if twice or missing:
        return TableVerdict(False, {"defined_twice": twice, "undefined": missing},
                            f"defined twice: {twice}; no monitor: {missing}")
    return TableVerdict(True)


def fd_conditions_can_fire(spec: ir.Spec) -> TableVerdict:
    """Every condition (and every AND-combination) is satisfiable by some telemetry."""
    ops = Z3Ops()
    symbols = {c.id: c.type for c in spec.channels}
    symbols.update({s.id: _bool() for s in spec.statuses})
    env = z3_vars(symbols, ops, "t_")
    dead = []
    for m in spec.monitors:
        terms = [interpret(c.expr, ops, env, symbols) for c in m.conditions]
        for c, t in zip(m.conditions, terms):
            s = z3.Solver()
            s.add(t)
            if s.check() == z3.unsat:
                dead.append(f"{m.status}: {c.text}")
        if m.combine == "and" and len(terms) > 1:
            s = z3.Solver()
            s.add(*terms)
            if s.check() == z3.unsat:
                dead.append(f"{m.status}: the AND of its conditions")
    if dead:
        return TableVerdict(False, {"never_fire": dead}, "can never fire: " + "; ".join(dead))
    return TableVerdict(True)


def _bool():
    from ..spec import expr as E
    return E.BOOL
