# VISORS mission: what the formation is and which papers this spec encodes.
# Every other file in this directory cites the paper and figure/table it encodes:
#   [FM]     Paletta, Arunkumar, Lightsey, "Development of an Autonomous Distributed Fault
#            Management Architecture for Spacecraft Formations Involving Proximity Operations".
#   [CONOPS] Lightsey et al., "Concept of Operations for the VISORS Mission: a Two Satellite
#            CubeSat Formation Flying Telescope" (AAS GNC 2022).
# THE 2022 CONOPS VARIANT. Identical to spec/visors (the FM paper's architecture) except for the
# collision-avoidance logic of [CONOPS] "Fault Tolerant Collision Avoidance Logic" (Figure 22):
# the chief's auto-switch after a buffer on link loss with collision risk, the deputy that
# judges itself responsible staying in Safe, the role-switch flag, and the holding period.
# Everything else is kept equal so that `visors-logic prove` compares the two designs alone.
kind: mission
name: visors_conops2022
title: "VISORS, 2022 ConOps collision-avoidance variant"
description: >
  Two 6U CubeSats (BCT XB1 bus) fly 40 m apart to form one EUV telescope. Both run identical
  hosted software (HSA); roles (active/passive) are interchangeable. [FM] VISORS Mission Overview.
spacecraft:
  # [CONOPS] Spacecraft Description: detector spacecraft and optics spacecraft.
  - {id: dsc, title: "Detector Spacecraft"}
  - {id: osc, title: "Optics Spacecraft"}
fd_period_s: 1.0            # [FM] Fault Detection Implementation: "nominal rate of 1Hz"
references:
  - {id: FM, title: "Development of an Autonomous Distributed Fault Management Architecture for Spacecraft Formations Involving Proximity Operations"}
  - {id: CONOPS, title: "Concept of Operations for the VISORS Mission: a Two Satellite CubeSat Formation Flying Telescope"}
