# A sixteen-spacecraft formation kept by the AFF virtual centre (seed 002) and fault-managed with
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
# fault_response.yaml are spec/aff5's (spec/visors's plus the centre-cost channel, its monitor
# with the threshold for N = 16, and the L2 row that sets a failed formation to Safe).
kind: mission
name: aff16
title: "AFF formation of sixteen (VISORS fault management in the seed-002 fleet, N = 16)"
description: >
  [AFF] Section III: "large spacecraft formations"; issue 12 item 6 asks for sixteen members
  with every member's logic in the loop for one simulated hour. Section III.C: "a fault is considered to be equivalent
  to a spacecraft performing no correction maneuvers while still transmitting the GPS-type AFF
  signal" and "If two or more spacecraft experience a similar fault, the formation will break".
  Each member's correction monitor (visors_logic/fleet/monitor.py) fills the telemetry channel
  spec/visors reads for the remote's maneuver execution, one per remote; FD diagnoses
  maneuver_execution_remote per pair and the exclusion section takes that remote out of the
  member's virtual centre.
spacecraft:
  - {id: m1, title: "Member 1"}
  - {id: m2, title: "Member 2"}
  - {id: m3, title: "Member 3"}
  - {id: m4, title: "Member 4"}
  - {id: m5, title: "Member 5"}
  - {id: m6, title: "Member 6"}
  - {id: m7, title: "Member 7"}
  - {id: m8, title: "Member 8"}
  - {id: m9, title: "Member 9"}
  - {id: m10, title: "Member 10"}
  - {id: m11, title: "Member 11"}
  - {id: m12, title: "Member 12"}
  - {id: m13, title: "Member 13"}
  - {id: m14, title: "Member 14"}
  - {id: m15, title: "Member 15"}
  - {id: m16, title: "Member 16"}
extends:
  spec: ../visors
  # monitors and fault_response are this spec's own (the formation-cost safe mode, [AFF] III.C)
  files: [bus, modes]
fd_period_s: 1.0            # [FM] Fault Detection Implementation: "nominal rate of 1Hz"
references:
  - {id: AFF, title: "Precision Formation Keeping at L2 Using the Autonomous Formation Flying Sensor"}
  - {id: FM, title: "Development of an Autonomous Distributed Fault Management Architecture for Spacecraft Formations Involving Proximity Operations"}
  - {id: CONOPS, title: "Concept of Operations for the VISORS Mission: a Two Satellite CubeSat Formation Flying Telescope"}
