# The safety principles of spec/visors for three members. The formation ones count over the
# members (formation.active, formation.maneuvering, formation.autonomous: the observables of
# any number of spacecraft), so they read the same for N = 2, 3, 4; the per-member ones name
# each spacecraft. `visors-logic prove spec/hub3` proves each for all depths.
kind: properties
properties:
  - id: formation.at_most_max_active
    text: while any member is in an autonomous regime, at most max_active (1) members are active
    cite: "[FM] Table 2 principle 5: 'This mechanism prevents too many spacecraft maneuvering concurrently'"
    always: "formation.autonomous > 0 implies formation.active <= formation.max_active"

  - id: formation.never_two_maneuvering
    text: while any member is in an autonomous regime, no two members maneuver
    cite: "[FM] 'the relative orbit is not designed for both spacecraft to maneuver at the same time'"
    always: "formation.autonomous > 0 implies formation.maneuvering <= 1"

  - id: regimes.offnominal_roles
    text: while any member is off-nominal at most one member is active
    cite: "[FM] Operating Regimes: off-nominal roles are 'passive-passive, active-passive, or passive-active'"
    always: >-
      (hub.regime == 'autonomous_offnominal' or r1.regime == 'autonomous_offnominal'
        or r2.regime == 'autonomous_offnominal') implies formation.active <= 1

  - id: modes.single_cam_per_episode
    text: at most one autonomous entry into Escape (CAM) per member and episode
    cite: "[FM] 'future autonomous transitions to Escape mode prevented since one CAM should be sufficient'"
    always: "hub.cams <= 1 and r1.cams <= 1 and r2.cams <= 1"

  - id: bus.no_autonomous_into_frp
    text: the bus enters Fine Reference Point only on a ground command
    cite: "[FM] Figure 4: 'there are no autonomous transitions into FRP'"
    step: >-
      ((hub.bus != 'fine_reference_point' and next(hub.bus) == 'fine_reference_point') implies hub.ground_command == 'bus')
      and ((r1.bus != 'fine_reference_point' and next(r1.bus) == 'fine_reference_point') implies r1.ground_command == 'bus')
      and ((r2.bus != 'fine_reference_point' and next(r2.bus) == 'fine_reference_point') implies r2.ground_command == 'bus')
