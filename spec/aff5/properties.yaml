# The formation principles of spec/visors for the fleet, written over counts so they read the
# same for any N (the per-member ones of spec/hub3 would name every member). `check` validates
# them; `prove spec/aff5` proves them (N = 5 costs about 20 s of Houdini, README "Formations of
# N members"); spec/aff16 is not meant to be proved.
kind: properties
properties:
  - id: formation.at_most_max_active
    text: while any member is in an autonomous regime, at most max_active (1) members are active
    cite: "[FM] Table 2 principle 5: 'This mechanism prevents too many spacecraft maneuvering concurrently'"
    always: "formation.autonomous > 0 implies formation.active <= formation.max_active"

  - id: formation.never_two_maneuvering
    text: while any member is in an autonomous regime, no two members make FM-governed maneuvers
    cite: "[FM] Table 2 principle 5; roles.yaml: the role governs formation maneuvers, not [AFF]'s station keeping"
    always: "formation.autonomous > 0 implies formation.maneuvering <= 1"
