# Operating regimes. [FM] "Operating Regimes" and Figure 9 "Three different operating regimes".
# With three spacecraft each allowed_roles entry is a combination of three roles, in any order
# of the members (the members run identical code).
kind: regimes
regimes:
  - id: ground_controlled
    title: "Ground-controlled"
    # "the roles and mission modes on each spacecraft can only be set by the ground and
    # autonomous transitions between them are prohibited" ... "it would be perfectly safe to set
    # both roles to active" at large separation (environment assumption ground.both_active_far).
    allowed_roles: [[active, active, active], [active, active, passive], [active, passive, passive],
                    [passive, passive, passive]]
    autonomous_transitions: false
    fault_response: false
    # "counter is reset upon entry into the ground-controlled regime" [FM] Fault Response
    # Implementation. DECISION: the CAM-per-episode flag and the off-nominal priority of the
    # episode reset here too: entering this regime ends an off-nominal episode.
    reset_on_entry: [power_cycle_counters, cam_done, episode_priority]
  - id: autonomous_nominal
    title: "Autonomous nominal"
    # "autonomous maneuvers are allowed and autonomous FM safeguards are enabled" ... "The
    # formation will remain in this regime with its current roles until either a fault is
    # detected, or the ground commands it back". Roles are fixed: one active, two passive.
    allowed_roles: [[active, passive, passive]]
    autonomous_transitions: true
    fault_response: true
    reset_on_entry: []
  - id: autonomous_offnominal
    title: "Autonomous off-nominal"
    # "formation roles for VISORS can only be passive-passive, active-passive, or
    # passive-active" ... "if another anomaly occurs while still in this regime, the fault
    # detection and response logic will only prescribe a response to it if it is considered a
    # higher priority fault" (gating: fault_response.yaml offnominal_gate).
    allowed_roles: [[passive, passive, passive], [active, passive, passive]]
    autonomous_transitions: true
    fault_response: true
    reset_on_entry: []
initial: ground_controlled
transitions:
  # The mission begins ground-controlled; once both spacecraft are operational the ground
  # starts the autonomous nominal regime.
  - {id: go_autonomous, from: ground_controlled, to: autonomous_nominal, trigger: cmd_regime_autonomous_nominal, kind: command}
  # A fault response is executed -> off-nominal; the ground is alerted.
  - {id: fault, from: autonomous_nominal, to: autonomous_offnominal, trigger: fault_response, kind: autonomous}
  # The ground takes back control from either autonomous regime.
  - {id: ground_takes_nominal, from: autonomous_nominal, to: ground_controlled, trigger: cmd_regime_ground_controlled, kind: command}
  - {id: ground_takes_offnominal, from: autonomous_offnominal, to: ground_controlled, trigger: cmd_regime_ground_controlled, kind: command}
