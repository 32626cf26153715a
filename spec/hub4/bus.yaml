# BCT XB1 bus states. [FM] Figure 4 "BCT bus mission modes"; [CONOPS] Figure 6 "XB1 Spacecraft
# Bus States". The hosted software application (HSA), and so all of this logic, runs only in
# Fine Reference Point. There is no autonomous transition INTO FRP: only a ground command.
kind: bus
states:
  - {id: launch, title: "Launch"}
  - {id: sun_point, title: "Sun Point"}
  - {id: fine_reference_point, title: "Fine Reference Point (FRP)"}
  - {id: survival, title: "Survival"}
initial: launch
hosts_software: fine_reference_point
transitions:
  # Deployment: the bus powers on and enters Sun Point by itself. [CONOPS] Mission Modes.
  - {id: deploy, from: launch, to: sun_point, trigger: deployed, kind: autonomous}
  # "Once the spacecraft is in its Sun Point State, it can receive a ground command to
  # transition into the Fine Reference Point State." [CONOPS] Mission Modes.
  - {id: enter_frp, from: sun_point, to: fine_reference_point, trigger: cmd_enter_frp, kind: command}
  # Bus-level fault (undervoltage, invalid attitude, ...) -> Sun Point, HSA off. [FM] Figure 4.
  # It can come suddenly or with a ~5 minute warning. [CONOPS] Risk Categorization.
  - {id: bus_fault, from: fine_reference_point, to: sun_point, trigger: bus_fault, kind: autonomous, warning_s: [0, 300]}
  # Battery below a critical level -> Survival, from Sun Point or FRP. [CONOPS] Mission Modes.
  # DECISION: the warning of [CONOPS] Risk Categorization ("temporary faults in FFFs can either
  # occur suddenly or can have a 5-minute warning from the BCT Bus before it goes into the Bus
  # Safe State") also applies to FRP -> Survival. The paper does not say which bus state "the Bus
  # Safe State" is, and both exits from FRP are the bus safing itself and switching the payload
  # off; a battery discharging below its threshold is also the exit most likely to be announced.
  # [0, 300] keeps "suddenly" as well, so this only adds behaviour: the simulation may inject
  # either; the proofs are unaffected (the formation model gives every step an arbitrary bus
  # warning, whatever warning_s says).
  - {id: low_battery_frp, from: fine_reference_point, to: survival, trigger: low_battery, kind: autonomous, warning_s: [0, 300]}
  - {id: low_battery_sp, from: sun_point, to: survival, trigger: low_battery, kind: autonomous}
  # Recharged above threshold -> Sun Point, waiting for ground contact. [CONOPS] Mission Modes.
  - {id: recharged, from: survival, to: sun_point, trigger: recharged, kind: autonomous}
  # DECISION: the ground may also take the bus out of FRP on purpose. Neither paper names this
  # command ([FM] Figure 4 and [CONOPS] Figure 6 show only the ground command INTO FRP and the
  # bus's own exits). Kept because the XB1 is commanded from the ground (the papers' FRP entry is
  # such a command), because operators and tests need to produce the FRP exit of [FM] FMECA
  # scenario 13 on purpose, and because it adds nothing to what is proved: its effect is that of
  # the autonomous bus_fault edge above without a warning (FRP -> Sun Point, the HSA stops), which
  # the formation model already lets happen at any step.
  - {id: exit_frp, from: fine_reference_point, to: sun_point, trigger: cmd_exit_frp, kind: command}
