# The safety principles for four members, two of which may maneuver at once (roles.yaml
# max_active: 2). The formation ones count over the members (formation.active,
# formation.maneuvering: the observables of any number of spacecraft).
kind: properties
properties:
  - id: formation.at_most_max_active
    text: while any member is in an autonomous regime, at most max_active (2) members are active
    cite: "[FM] Table 2 principle 5: 'This mechanism prevents too many spacecraft maneuvering concurrently'"
    always: "formation.autonomous > 0 implies formation.active <= formation.max_active"

  - id: formation.at_most_max_active_maneuvering
    text: while any member is in an autonomous regime, at most max_active (2) members maneuver
    cite: "[FM] Table 2 principle 5: 'too many spacecraft maneuvering concurrently when they are not supposed to'"
    always: "formation.autonomous > 0 implies formation.maneuvering <= formation.max_active"

  - id: regimes.offnominal_roles
    text: while any member is off-nominal at most two members are active
    cite: "[FM] Operating Regimes: off-nominal roles keep at most the nominal number of active members"
    always: >-
      (hub.regime == 'autonomous_offnominal' or r1.regime == 'autonomous_offnominal'
        or r2.regime == 'autonomous_offnominal' or r3.regime == 'autonomous_offnominal')
        implies formation.active <= 2

  - id: modes.single_cam_per_episode
    text: at most one autonomous entry into Escape (CAM) per member and episode
    cite: "[FM] 'future autonomous transitions to Escape mode prevented since one CAM should be sufficient'"
    always: "hub.cams <= 1 and r1.cams <= 1 and r2.cams <= 1 and r3.cams <= 1"
