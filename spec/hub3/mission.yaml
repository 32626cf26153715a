# A three-spacecraft hub-and-reflectors formation flown with the VISORS fault-management
# architecture: the case the FM paper says its strategy covers and its Figure 6 draws.
#   [FM]     Paletta, Arunkumar, Lightsey, "Development of an Autonomous Distributed Fault
#            Management Architecture for Spacecraft Formations Involving Proximity Operations".
#   [CONOPS] Lightsey et al., "Concept of Operations for the VISORS Mission: a Two Satellite
#            CubeSat Formation Flying Telescope" (AAS GNC 2022).
#   [AFF]    McLoughlin, Campbell, "Distributed Estimate Fusion Filter for Large Spacecraft
#            Formations" (seed 002; a hub and many reflectors: Stellar Imager, MAXIM).
# The member's own logic (FD, FR, modes, bus) does not depend on how many members there are:
# it is spec/visors's, taken as it is (`extends`). What changes with N is the role protocol
# (roles.yaml: the handover is addressed to one remote, the pair the L2 call was about), the
# regimes' role combinations, the assumptions and what the properties count.
kind: mission
name: hub3
title: "Hub and two reflectors (VISORS fault management, N = 3)"
description: >
  [FM] "This multi-agent fault handling strategy can be applied to PFF missions with arbitrary
  numbers of spacecraft"; Figure 6 shows the health-sharing scheme for three. One hub (the
  detector) and two reflectors, identical hosted software, interchangeable roles; as on VISORS
  the relative orbits are designed for one maneuvering member at a time.
spacecraft:
  - {id: hub, title: "Hub (detector)"}
  - {id: r1, title: "Reflector 1"}
  - {id: r2, title: "Reflector 2"}
extends:
  spec: ../visors
  files: [bus, modes, monitors, fault_response]
fd_period_s: 1.0            # [FM] Fault Detection Implementation: "nominal rate of 1Hz"
references:
  - {id: FM, title: "Development of an Autonomous Distributed Fault Management Architecture for Spacecraft Formations Involving Proximity Operations"}
  - {id: CONOPS, title: "Concept of Operations for the VISORS Mission: a Two Satellite CubeSat Formation Flying Telescope"}
  - {id: AFF, title: "Distributed Estimate Fusion Filter for Large Spacecraft Formations"}
