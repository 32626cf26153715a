# Formation roles in the AFF fleet. [FM] "VISORS GNC Requirements and Relative Orbit Design":
# a chief-deputy architecture, "active" maneuvers, "passive" never does; roles interchangeable.
kind: roles
roles:
  - {id: active, maneuvers: true, title: "Active: the one member the FM protocol lets make formation maneuvers (CAM, reconfiguration)"}
  - {id: passive, maneuvers: false, title: "Passive: makes no FM-governed maneuver"}
role_switch:
  # DECISION (what the role governs in an AFF fleet; [AFF] Section III: every member fires its
  # own thrust-limited controller when its local error leaves the ellipsoid, and Eq. 17 makes
  # all members' corrections part of the one virtual centre; [FM] principle 5 and the L3 logic:
  # only the active member flies the collision avoidance maneuver): the role is [FM]'s
  # authority over the maneuvers the fault manager commands (the CAM of L3, a reconfiguration),
  # one member at a time as in spec/hub3; [AFF]'s station-keeping corrections belong to every
  # member's GNC and are not gated on it. The fleet loop records roles, it does not switch
  # controllers on them (README "Fleets (seed 002)").
  handover: addressed
  max_active: 1
  # DECISION (principle 5, [FM] Table 2: "it demotes itself to passive before promoting the
  # other"): true, as spec/visors.
  demote_before_promote: true
  # DECISION (as spec/visors: [FM] Figure 6 outages; a stale or duplicated handover is refused).
  epochs: true
  epoch_initial: 0
  # DECISION (open question 1 of spec/visors): a passive member promotes only on a received,
  # fresh handover addressed to it.
  recv_switch: on_command
  # DECISION (principles 1 and 3 of [FM] Table 2): only a member that judges itself healthy and
  # is in an autonomous regime takes the role.
  accept_when: "role == 'passive' and regime != 'ground_controlled' and maneuver_planning_local and maneuver_execution_local"
  role_on_boot: passive
  regime_on_boot: ground_controlled
# DECISION (issue 12 item 5; [AFF] Section III.C: a member "performing no correction maneuvers
# while still transmitting the GPS-type AFF signal" is "equivalent to the faulty spacecraft
# being designated a leader", and "If two or more spacecraft experience a similar fault, the
# formation will break"): a member takes out of its virtual centre (Eqs. 13-20 over the rest,
# for the rest of the run) every remote whose status below it has lost, i.e. the pair's
# diagnosis says that remote's maneuver execution is not working. It keeps measuring it
# (collision awareness). The fleet (visors_logic/fleet/sim.py) reads this from the IR only.
exclusion:
  status: maneuver_execution_remote
  cite: "[AFF] Section III.C (a member that stops correcting is a de-facto leader; two break the formation)"
