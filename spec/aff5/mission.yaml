# A five-spacecraft formation kept by the AFF virtual centre (seed 002) and fault-managed with
# the VISORS architecture: every member hosts the same FD/FR/role logic, one Agent per
# spacecraft inside `visors-logic fleet` (scenarios/aff/*_spec.yaml).
#   [AFF]    McLoughlin, Campbell, "Precision Formation Keeping at L2 Using the Autonomous
#            Formation Flying Sensor" (seed 002): N members, each its own extended information
#            filter and local virtual centre (Eqs. 8-20); Section III.C on faults.
#   [FM]     Paletta, Arunkumar, Lightsey, "Development of an Autonomous Distributed Fault
#            Management Architecture for Spacecraft Formations Involving Proximity Operations".
#   [CONOPS] Lightsey et al., "Concept of Operations for the VISORS Mission" (AAS GNC 2022).
# DECISION ([FM] "This multi-agent fault handling strategy can be applied to PFF missions with
# arbitrary numbers of spacecraft"; [AFF] Section III: the members are identical, each runs the
# same estimator and controller): the member's own logic (FD, FR, modes, bus) is spec/visors's,
# the bus and modes taken as they are (`extends`), as in spec/hub3. What is the fleet's own is
# here: the members, the role protocol for N (roles.yaml), the regimes' role combinations, the
# assumptions, what the properties count, the exclusion of a remote from the virtual centre
# (roles.yaml `exclusion`), the response [AFF] Section III.C implies for a member that stops
# correcting, and [AFF] Section III.C's formation-cost safe mode: monitors.yaml and
# fault_response.yaml are spec/visors's plus the centre-cost channel (Eq. 13), its monitor and
# the L2 row that sets a failed formation to Safe (tests/fleet/test_formation_cost.py).
kind: mission
name: aff5
title: "AFF formation of five (VISORS fault management in the seed-002 fleet, N = 5)"
description: >
  [AFF] Fig. 6 studies five spacecraft; Section III.C: "a fault is considered to be equivalent
  to a spacecraft performing no correction maneuvers while still transmitting the GPS-type AFF
  signal" and "If two or more spacecraft experience a similar fault, the formation will break".
  Each member's correction monitor (visors_logic/fleet/monitor.py) fills the telemetry channel
  spec/visors reads for the remote's maneuver execution, one per remote; FD diagnoses
  maneuver_execution_remote per pair and the exclusion section takes that remote out of the
  member's virtual centre. Each member's centre cost (Eq. 13) fills formation_cost_m2; when it
  stays above its threshold the member's FD loses formation_intact and FR sets it to Safe
  ("once the cost rises above a certain threshold, the formation can be set to a safe mode").
spacecraft:
  - {id: m1, title: "Member 1"}
  - {id: m2, title: "Member 2"}
  - {id: m3, title: "Member 3"}
  - {id: m4, title: "Member 4"}
  - {id: m5, title: "Member 5"}
extends:
  spec: ../visors
  # monitors and fault_response are this spec's own: spec/visors's plus the formation-cost
  # monitor and its safe-mode row ([AFF] Section III.C, "the formation can be set to a safe mode")
  files: [bus, modes]
fd_period_s: 1.0            # [FM] Fault Detection Implementation: "nominal rate of 1Hz"
references:
  - {id: AFF, title: "Precision Formation Keeping at L2 Using the Autonomous Formation Flying Sensor"}
  - {id: FM, title: "Development of an Autonomous Distributed Fault Management Architecture for Spacecraft Formations Involving Proximity Operations"}
  - {id: CONOPS, title: "Concept of Operations for the VISORS Mission: a Two Satellite CubeSat Formation Flying Telescope"}
