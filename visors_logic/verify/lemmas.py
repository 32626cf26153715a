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

from .formation import FormationModel, Frame

Pred = Callable[[FormationModel, Frame], Any]


def _fresh_slots(model: FormationModel, f: Frame, c: int) -> list:
    """Per slot of direction ``c``: a role message its receiver would accept (epoch-wise)."""
    receiver = f.members[model.directions[c][1]]
    return [z3.And(valid, epoch > receiver["epoch"]) for valid, epoch, _ in f.channels[c]]


def _fresh(model: FormationModel, f: Frame, c: int):
    """Some role message on direction ``c`` is in flight that its receiver would accept."""
    return z3.Or(*_fresh_slots(model, f, c))


def _outside(model: FormationModel, f: Frame):
    """Some member is outside the ground-controlled regime(s)."""
    ground = model.spec.facts.ground_regimes
    return z3.Or(*[z3.Not(model.in_regimes(m, ground)) for m in f.members])


def _handovers(model: FormationModel, f: Frame, c: int):
    """The distinct handovers in flight on direction ``c`` the receiver would accept: copies
    of one message share its epoch (a sender's epoch grows with every handover it sends), so
    fresh slots are counted once per epoch. For two members a direction holds at most one."""
    fresh = _fresh_slots(model, f, c)
    if model.n == 2:
        return z3.If(z3.Or(*fresh), 1, 0)
    epochs = [epoch for _, epoch, _ in f.channels[c]]
    terms = []
    for k, ok in enumerate(fresh):
        earlier = [z3.And(fresh[j], epochs[j] == epochs[k]) for j in range(k)]
        terms.append(z3.If(z3.And(ok, z3.Not(z3.Or(*earlier))) if earlier else ok, 1, 0))
    return z3.Sum(*terms)


def _tokens(model: FormationModel, f: Frame):
    """The maneuvering roles that exist: members holding one, and handovers in flight."""
    a = model.enc.role_c(model.enc.active)
    terms = [z3.If(m["role"] == a, 1, 0) for m in f.members]
    terms += [_handovers(model, f, c) for c in range(len(model.directions))]
    return z3.Sum(*terms)


def orbit_key(name: str) -> str | None:
    """The template of a per-member (``m<x>.``) or per-direction (``ch<c>.``) candidate: the
    candidates of one template are images of one another under a permutation of the members
    (the members are identical; the symmetric group moves any member to any member and any
    direction to any direction). None for the others (``formation.*`` lemmas and properties:
    engine.houdini checks whether each equals its images and adds them when not)."""
    for prefix in ("m", "ch"):
        if name.startswith(prefix):
            head, dot, rest = name[len(prefix):].partition(".")
            x, _, y = head.partition("to")  # a channel of more than two members: <x>to<y>
            if dot and x.isdigit() and (not y or (prefix == "ch" and y.isdigit())):
                return f"{prefix}*.{rest}"
    return None


def candidates(model: FormationModel) -> dict[str, Pred]:
    spec, enc = model.spec, model.enc
    fr = spec.fault_response
    out: dict[str, Callable[..., Any]] = {}  # lambdas binding loop values as defaults (m=m) are not inferable as Pred
    active = enc.role_c(enc.active)
    boot_role = enc.role_c(enc.passive)
    hosts = enc.bus_c(spec.bus.hosts_software)
    priorities = sorted({-1, fr.l1.priority, fr.l3.priority, *(r.priority for r in fr.l2.rows)})
    ground = spec.facts.ground_regimes
    for x in model.members:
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
    names = model.channel_names()
    for c, (x, y) in enumerate(model.directions):
        # Messages from x carry epochs x has used; a fresh one means x has demoted itself.
        out[f"ch{names[c]}.epochs_not_above_sender"] = lambda M, f, c=c, x=x: z3.And(
            *[z3.Implies(valid, epoch <= f.members[x]["epoch"]) for valid, epoch, _ in f.channels[c]])
        # While a member is outside the ground regime, no ground role assignment has happened
        # since autonomy began (both assumptions), so a fresh message is a demotion's handover.
        out[f"ch{names[c]}.fresh_epoch_is_sender_epoch"] = lambda M, f, c=c, x=x, y=y: z3.Implies(
            _outside(M, f), z3.And(*[
                z3.Implies(z3.And(valid, epoch > f.members[y]["epoch"]), epoch == f.members[x]["epoch"])
                for valid, epoch, _ in f.channels[c]]))
        out[f"ch{names[c]}.fresh_means_sender_passive"] = lambda M, f, c=c, x=x: z3.Implies(
            z3.And(_outside(M, f), _fresh(M, f, c)), f.members[x]["role"] != active)
        # A fresh message is at most its receiver's epoch + what the other members have used.
        out[f"ch{names[c]}.fresh_above_every_member"] = lambda M, f, c=c: z3.Implies(
            _outside(M, f), z3.And(*[
                z3.Implies(ok, z3.And(*[epoch >= m["epoch"] for m in f.members]))
                for ok, (_, epoch, _) in zip(_fresh_slots(M, f, c), f.channels[c])]))
    out["formation.tokens_within_max_active_outside_ground"] = lambda M, f: z3.Implies(
        _outside(M, f), _tokens(M, f) <= M.max_active)
    out["formation.active_has_no_fresh_message"] = lambda M, f: z3.Implies(_outside(M, f), z3.And(*[
        z3.Implies(f.members[x]["role"] == active,
                   z3.Not(z3.Or(*[_fresh(M, f, c) for c in range(len(M.directions))])))
        for x in M.members]))
    out["formation.too_many_active_only_on_ground"] = lambda M, f: z3.Implies(
        M.too_many_active(f), z3.And(*[M.in_regimes(m, ground) for m in f.members]))
    return out
