"""The spec's environment assumptions on ground commands, as predicates on a concrete World.

These are the predicates of :data:`visors_logic.verify.formation.ENV_ASSUMPTIONS` (same names,
same meaning, for any number of members), evaluated on the runtime state instead of Z3
terms. Each takes the world (its members' states and the role messages in flight on every
direction of the link) and the ground commands of one tick (member -> command, at most one
per member) and says whether the ground may send them. The fuzzer generates only ground
behaviour every assumption in force allows; dropping one (``--drop-assumption``) lets it
generate the behaviour the assumption forbids.

``link.bounded`` (the link holds a bounded number of messages) is enforced by the link, not
here: dropping it makes both link bounds unlimited.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping

from ..runtime.state import GroundCommand
from .harness import World

Ground = Mapping[str, GroundCommand]


def _role_epoch_fresh(world: World, ground: Ground) -> bool:
    """A ground role assignment's epoch exceeds every member's reported epoch (and so every
    epoch on the link: a message carries at most its sender's epoch)."""
    for cmd in ground.values():
        if cmd.kind == "role":
            if any(cmd.epoch <= world.state(x).epoch for x in world.ids):
                return False
    return True


def _roles_only_on_ground(world: World, ground: Ground) -> bool:
    """Roles are set only while every member is in a ground-controlled (non-autonomous) regime."""
    if any(cmd.kind == "role" for cmd in ground.values()):
        return all(world.state(x).regime in world.ground_regimes for x in world.ids)
    return True


def _autonomy_needs_one_active(world: World, ground: Ground) -> bool:
    """The autonomous nominal regime is started on a member only when exactly ``max_active``
    (roles.yaml) members are active and every other passive (two members, max_active 1: one
    active, the other passive), all report the same role epoch (what the ground sees after
    assigning all roles together with one fresh epoch, or after a completed handover), and no
    role command goes up in the same tick."""
    spec = world.spec
    nominal = spec.facts.nominal_regime
    starts = {t.trigger for t in spec.regime_transitions if t.kind == "command" and t.target == nominal}
    active, passive = spec.maneuvering_role, spec.non_maneuvering_role
    for cmd in ground.values():
        if cmd.kind == "regime" and cmd.name in starts:
            roles = [world.state(y).role for y in world.ids]
            if roles.count(active) != spec.role_switch.max_active or \
                    any(r not in (active, passive) for r in roles):
                return False
            # Without epochs (roles.yaml) there is nothing the ground could compare.
            if spec.role_switch.epochs and len({world.state(y).epoch for y in world.ids}) > 1:
                return False
            if any(c.kind == "role" for c in ground.values()):
                return False
    return True


GROUND_ASSUMPTIONS: dict[str, Callable[[World, Ground], bool]] = {
    "ground.role_epoch_fresh": _role_epoch_fresh,
    "ground.no_roles_in_autonomy": _roles_only_on_ground,
    "ground.autonomy_needs_one_active": _autonomy_needs_one_active,
}
LINK_BOUNDED = "link.bounded"


def droppable(spec) -> tuple[str, ...]:
    """The assumptions of ``spec`` the fuzzer enforces (and so can drop)."""
    declared = {a.id for a in spec.assumptions}
    names = [n for n in GROUND_ASSUMPTIONS if n in declared]
    if LINK_BOUNDED in declared:
        names.append(LINK_BOUNDED)
    return tuple(names)


def allowed(world: World, ground: Ground, in_force: tuple[str, ...]) -> bool:
    """Whether the ground may send ``ground`` (this tick's commands) under ``in_force``."""
    return all(GROUND_ASSUMPTIONS[n](world, ground) for n in in_force if n in GROUND_ASSUMPTIONS)


def violated(world: World, ground: Ground, names: tuple[str, ...]) -> list[str]:
    """Which of ``names`` the commands ``ground`` would violate (for reports)."""
    return [n for n in names if n in GROUND_ASSUMPTIONS and not GROUND_ASSUMPTIONS[n](world, ground)]
