"""Candidate strengthening lemmas, generated from the spec for Houdini.

Each candidate is a plausible invariant built from templates over the spec's names (roles,
regimes, subsystems, variables, priorities). Houdini keeps only those that are provably
inductive for the spec at hand, so a wrong candidate costs time, never soundness: a mutated
spec simply keeps fewer lemmas, and a property that then is not inductive is reported as
bounded or violated, never as proved.
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

import z3

from .formation import MEMBERS, FormationModel, Frame

Pred = Callable[[FormationModel, Frame], Any]


def _fresh(model: FormationModel, f: Frame, x: int):
    """Some role message from x is in flight that its receiver would accept (epoch-wise)."""
    receiver = f.members[1 - x]
    return z3.Or(*[z3.And(valid, epoch > receiver["epoch"]) for valid, epoch, _ in f.channels[x]])


def _outside(model: FormationModel, f: Frame):
    """Some member is outside the ground-controlled regime(s)."""
    ground = model.spec.facts.ground_regimes
    return z3.Or(*[z3.Not(model.in_regimes(m, ground)) for m in f.members])


def _tokens(model: FormationModel, f: Frame):
    a = model.enc.role_c(model.enc.active)
    terms = [z3.If(m["role"] == a, 1, 0) for m in f.members]
    terms += [z3.If(_fresh(model, f, x), 1, 0) for x in MEMBERS]
    return z3.Sum(*terms)


def candidates(model: FormationModel) -> dict[str, Pred]:
    spec, enc = model.spec, model.enc
    fr = spec.fault_response
    out: dict[str, Callable[..., Any]] = {}  # lambdas binding loop values as defaults (m=m) are not inferable as Pred
    active = enc.role_c(enc.active)
    boot_role = enc.role_c(enc.passive)
    hosts = enc.bus_c(spec.bus.hosts_software)
    priorities = sorted({-1, fr.l1.priority, fr.l3.priority, *(r.priority for r in fr.l2.rows)})
    ground = spec.facts.ground_regimes
    for x in MEMBERS:
        def m(f, x=x):
            return f.members[x]
        out[f"m{x}.stopped_app_holds_no_role"] = lambda M, f, m=m: z3.Or(m(f)["app"], m(f)["role"] == boot_role)
        out[f"m{x}.app_only_in_frp"] = lambda M, f, m=m: z3.Implies(m(f)["app"], m(f)["bus"] == hosts)
        out[f"m{x}.epoch_at_least_initial"] = lambda M, f, m=m: m(f)["epoch"] >= spec.role_switch.epoch_initial
        out[f"m{x}.priority_in_rule_set"] = lambda M, f, m=m: z3.Or(*[m(f)["prio"] == p for p in priorities])
        out[f"m{x}.cams_at_most_one"] = lambda M, f, m=m: z3.And(m(f)["cams"] >= 0, m(f)["cams"] <= 1)
        for v in spec.variables:
            if v.type.kind == "bool":
                out[f"m{x}.cam_implies_{v.id}"] = (
                    lambda M, f, m=m, v=v: z3.Implies(m(f)["cams"] >= 1, m(f)["vars"][v.id] == True))  # noqa: E712
                out[f"m{x}.{v.id}_implies_cam"] = (
                    lambda M, f, m=m, v=v: z3.Implies(m(f)["vars"][v.id] == True, m(f)["cams"] >= 1))  # noqa: E712
        for i, sub in enumerate(enc.d.subsystems):
            out[f"m{x}.cycles_{sub}_bounded"] = (
                lambda M, f, m=m, i=i: z3.And(m(f)["cycles"][i] >= 0, m(f)["cycles"][i] <= fr.l1.power_cycle_limit))
        # Messages from x carry epochs x has used; a fresh one means x has demoted itself.
        out[f"ch{x}.epochs_not_above_sender"] = lambda M, f, x=x: z3.And(
            *[z3.Implies(valid, epoch <= f.members[x]["epoch"]) for valid, epoch, _ in f.channels[x]])
        # While a member is outside the ground regime, no ground role assignment has happened
        # since autonomy began (both assumptions), so a fresh message is a demotion's handover.
        out[f"ch{x}.fresh_epoch_is_sender_epoch"] = lambda M, f, x=x: z3.Implies(_outside(M, f), z3.And(*[
            z3.Implies(z3.And(valid, epoch > f.members[1 - x]["epoch"]), epoch == f.members[x]["epoch"])
            for valid, epoch, _ in f.channels[x]]))
        out[f"ch{x}.fresh_means_sender_passive"] = lambda M, f, x=x: z3.Implies(
            z3.And(_outside(M, f), _fresh(M, f, x)), f.members[x]["role"] != active)
    out["formation.one_token_outside_ground"] = lambda M, f: z3.Implies(_outside(M, f), _tokens(M, f) <= 1)
    out["formation.active_has_no_fresh_message"] = lambda M, f: z3.Implies(_outside(M, f), z3.And(*[
        z3.Implies(f.members[x]["role"] == active, z3.Not(z3.Or(_fresh(M, f, 0), _fresh(M, f, 1))))
        for x in MEMBERS]))
    out["formation.both_active_only_on_ground"] = lambda M, f: z3.Implies(
        M.both_active(f), z3.And(*[M.in_regimes(m, ground) for m in f.members]))
    return out
