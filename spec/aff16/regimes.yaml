# Operating regimes. [FM] "Operating Regimes" and Figure 9, as in spec/hub3, with sixteen members:
# each allowed_roles entry is a combination of sixteen roles, in any order of the members (the
# members run identical code).
kind: regimes
regimes:
  - id: ground_controlled
    title: "Ground-controlled"
    # "the roles and mission modes on each spacecraft can only be set by the ground and
    # autonomous transitions between them are prohibited". DECISION ([AFF] Section III: the
    # members fly 100 m apart in the sparse aperture of Fig. 1; [FM] "it would be perfectly safe
    # to set both roles to active" only at large separation): at most one active here too.
    allowed_roles: [[active, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive], [passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive]]
    autonomous_transitions: false
    fault_response: false
    reset_on_entry: [power_cycle_counters, cam_done, episode_priority]
  - id: autonomous_nominal
    title: "Autonomous nominal"
    # "The formation will remain in this regime with its current roles until either a fault is
    # detected, or the ground commands it back": one active, fifteen passive.
    allowed_roles: [[active, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive]]
    autonomous_transitions: true
    fault_response: true
    reset_on_entry: []
  - id: autonomous_offnominal
    title: "Autonomous off-nominal"
    # "formation roles ... can only be passive-passive, active-passive, or passive-active".
    allowed_roles: [[passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive], [active, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive, passive]]
    autonomous_transitions: true
    fault_response: true
    reset_on_entry: []
initial: ground_controlled
transitions:
  - {id: go_autonomous, from: ground_controlled, to: autonomous_nominal, trigger: cmd_regime_autonomous_nominal, kind: command}
  - {id: fault, from: autonomous_nominal, to: autonomous_offnominal, trigger: fault_response, kind: autonomous}
  - {id: ground_takes_nominal, from: autonomous_nominal, to: ground_controlled, trigger: cmd_regime_ground_controlled, kind: command}
  - {id: ground_takes_offnominal, from: autonomous_offnominal, to: ground_controlled, trigger: cmd_regime_ground_controlled, kind: command}
