# Environment assumptions (spec/hub3's, for sixteen members; the ground never makes two members
# active here: regimes.yaml): what the world outside one member's software is allowed to do. The
# proofs (visors-logic prove) list, for each property, the assumptions it needed; dropping one
# must give a counterexample. Each is a named, documented rule the operators must keep.
kind: assumptions
assumptions:
  - id: ground.role_epoch_fresh
    text: >
      Every ground role assignment carries an epoch strictly greater than every member's reported
      epoch, so role-switch commands still in flight become stale (a message carries at most
      its sender's epoch, and epochs never decrease).
    cite: "DECISION for open question 7 (roles.yaml)"
  - id: ground.autonomy_needs_one_active
    text: >
      The ground starts the autonomous nominal regime on a member only when max_active members
      (roles.yaml) are active and the others passive and all report the same role epoch, with no
      role command in that step. This is a procedure the ground can follow from telemetry alone:
      assign all roles in one step with one fresh epoch, check the roles and epochs reported
      back, then start autonomy. (Equal epochs mean no role message in flight is fresh: a message carries at most
      its sender's epoch. An earlier version asked the ground to know that no acceptable message
      was in flight, which it cannot observe.)
    cite: "[FM] Operating Regimes: the autonomous nominal regime keeps 'its current roles'"
  - id: ground.no_roles_in_autonomy
    text: >
      The ground sets roles only while every member is in the ground-controlled regime.
    cite: "[FM] Operating Regimes: roles 'can only be set by the ground' there; fixed in autonomy"
  - id: link.bounded
    text: >
      The inter-satellite link may drop, delay, duplicate and reorder messages, but holds at most
      a bounded number of messages per direction.
    cite: "[FM] Figure 6: temporary outages 'are almost certain to occur on orbit'"
# What the inter-satellite link may do to role messages (role-switch commands, delegating
# shutdown notices, role-switch flags); the formation model's channel, the fuzzer's link and the
# simulated ISL all read it, and it is the default of `prove --bound`.
# DECISION ([FM] Figure 6: temporary outages "are almost certain to occur on orbit"; [FM] gives
# no link-layer guarantees, so the proofs assume the worst the papers allow): the link may drop,
# delay, duplicate and reorder messages; it holds at most 2 role messages per direction (a
# member sends at most one per step, and a handover needs at most two in flight: a handover and
# its answer), see link.bounded.
link:
  capacity: 2
  drop: true
  delay: true
  duplicate: true
  reorder: true
