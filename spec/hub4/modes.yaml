# Payload mission modes. [CONOPS] "Mission Modes" and Figure 7 "Payload Defined Mission Modes";
# [FM] Figure 8 "Payload defined nominal and off-nominal mission modes".
# All modes exist only while the bus is in Fine Reference Point (bus.yaml hosts_software).
kind: modes
# `meaning:` tells the backends (proofs, runtime, simulation) which mode is which of the
# [CONOPS] modes they refer to (visors_logic/spec/vocabulary.py); the ids are free.
modes:
  - id: preliminary_operations
    title: "Preliminary Operations"
    # Initial default mode on first FRP entry; payload subsystems off by default; commissioning.
    # Maneuvers in this mode are ground-planned and ground-commanded only. [CONOPS]
    nominal: false
    maneuvers: false
  - id: standby
    title: "Standby"
    # ~200 m minimum cross-track separation, several days of passive safety, ~weekly
    # formation keeping. [CONOPS] Table 3, Figure 8.
    nominal: true
    maneuvers: true
    meaning: standby  # what the backends call Standby: [CONOPS] Mission Modes, Table 3 (Standby)
  - id: transfer
    title: "Transfer"
    # Reconfigures Standby <-> Science over 5-10 orbits keeping >= 2 orbits of passive safety.
    # [CONOPS] Table 3, Figure 9.
    nominal: true
    maneuvers: true
    meaning: transfer  # what the backends call Transfer: [CONOPS] Mission Modes, Table 3 (Transfer)
  - id: science
    title: "Science"
    # ~40 m at alignment, 20 m minimum cross-track, 10 orbits, one 10 s observation per orbit.
    # [CONOPS] Table 3, Figure 10, Table 1 (GNC-009/012/013).
    nominal: true
    maneuvers: true
    meaning: science  # what the backends call Science: [CONOPS] Mission Modes, Table 3 (Science)
  - id: safe
    title: "Safe"
    # No maneuvers; non-critical subsystems powered down. Exit only by ground command, except
    # Safe -> Escape on collision risk. [FM] Nominal and Off-Nominal Mission Modes.
    nominal: false
    maneuvers: false
    meaning: safe  # what the backends call Safe: [FM] Nominal and Off-Nominal Mission Modes (Safe)
  - id: escape
    title: "Escape"
    # Plan and execute one collision avoidance maneuver (GNC-047), then back to Safe.
    nominal: false
    maneuvers: true
    meaning: escape  # what the backends call Escape: [FM] Figure 8; [CONOPS] Figure 12 (Escape: one CAM)
initial: preliminary_operations
# "after the conclusion of commissioning activities, the default mission mode on reboot will be
# changed to Safe mode" [CONOPS] Mission Modes.
boot_default_after_commissioning: safe

# State that mode transitions read and write, besides mode, role and regime.
variables:
  # Which orbit a Transfer is heading for. [CONOPS]: Transfer is entered to go to Science, to
  # go back to Standby after the campaign, or on an early exit from Science.
  # `meaning: transfer_target` tells the simulation's GNC which variable names the target mode.
  - {id: transfer_target, type: enum, values: [science, standby], initial: science, meaning: transfer_target}
  # A CAM has been flown in this off-nominal episode (reset on entry to ground_controlled,
  # regimes.yaml). Guards the single autonomous Escape per episode.
  - {id: cam_done, type: bool, initial: false}

triggers:
  # Ground commands (source: ground) and on-board events (source: autonomous). `meaning:` names
  # the trigger each FR mode response fires ([FM] Figure 13 mode responses, Figure 12 L3) and the
  # GNC events of [CONOPS] Mission Modes (target orbit reached, campaign done, CAM done).
  - {id: cmd_start_campaign, source: ground, title: "Ground: initiate a science campaign"}
  - {id: cmd_end_science, source: ground, title: "Ground: exit Science mode early"}
  - {id: cmd_formation_acquired, source: ground, title: "Ground: commissioning done, go to Standby"}
  - {id: cmd_resume_standby, source: ground, title: "Ground: fault addressed, return to Standby"}
  - {id: orbit_reached, source: autonomous, title: "GNC: the Transfer's target relative orbit is attained", meaning: orbit_reached}
  - {id: campaign_complete, source: autonomous, title: "GNC: commanded number of Science orbits done", meaning: campaign_complete}
  - {id: fr_switch_to_safe, source: autonomous, title: "FR: mode response Switch to Safe", meaning: switch_to_safe}
  - {id: fr_revert_to_standby, source: autonomous, title: "FR: mode response Revert to Standby", meaning: revert_to_standby}
  - {id: fr_escape, source: autonomous, title: "FR: L3 response, CAM and Escape", meaning: escape}
  - {id: cam_complete, source: autonomous, title: "GNC: the collision avoidance maneuver is done", meaning: cam_complete}

# "while it is always possible to command a transition between any two modes, the transitions in
# Figure 7 are labeled as command if the only way to make the transition is by a ground command"
# [CONOPS] Mission Modes. So the ground may set any mode from any mode (trigger cmd_mode_<id>).
command_any_to_any: true

transitions:
  # --- command-only transitions of [CONOPS] Figure 7 ---
  - id: acquire_standby
    from: preliminary_operations
    to: standby
    trigger: cmd_formation_acquired
    kind: command
    cite: "[CONOPS] 'each spacecraft is commanded to perform its initial formation acquisition and move into Standby mode'"
  # DECISION: Standby -> Transfer is command-only. [FM] says the autonomous nominal regime
  # transitions "Standby to Transfer to Science and back out"; [CONOPS] is specific: "Once a
  # ground command to initiate a science campaign is received, the formation enters Transfer
  # mode. From this point on, maneuvering and data collection proceed autonomously". Where the
  # two differ the more specific text wins; every later step of the campaign is autonomous.
  - id: start_campaign
    from: standby
    to: transfer
    trigger: cmd_start_campaign
    kind: command
    sets: {transfer_target: science}
    cite: "[CONOPS] Science Campaign: 'Once a ground command to initiate a science campaign is received, the formation enters Transfer mode'"
  - id: end_science_early
    from: science
    to: transfer
    trigger: cmd_end_science
    kind: command
    sets: {transfer_target: standby}
    cite: "[CONOPS] 'if the spacecraft receives a ground command to exit Science mode early'"
  - id: resume_standby
    from: safe
    to: standby
    trigger: cmd_resume_standby
    kind: command
    cite: "[CONOPS] Figure 12: 'The spacecraft cannot exit Safe mode without a ground command'"

  # --- autonomous nominal flow Standby -> Transfer -> Science -> Transfer -> Standby ---
  - id: arrive_science
    from: transfer
    to: science
    trigger: orbit_reached
    guard: "transfer_target == 'science'"
    kind: autonomous
    regimes: [autonomous_nominal]
    cite: "[CONOPS] 'After the last maneuver of the transfer is completed and the science relative orbit has been successfully attained, the two spacecraft enter Science mode'"
  - id: arrive_standby
    from: transfer
    to: standby
    trigger: orbit_reached
    guard: "transfer_target == 'standby'"
    kind: autonomous
    # DECISION: also in the off-nominal regime, so that a Revert to Standby response finishes.
    regimes: [autonomous_nominal, autonomous_offnominal]
    cite: "[CONOPS] 'Once the standby relative orbit is reached, the spacecraft enter Standby mode'"
  - id: campaign_done
    from: science
    to: transfer
    trigger: campaign_complete
    kind: autonomous
    sets: {transfer_target: standby}
    regimes: [autonomous_nominal]
    cite: "[CONOPS] 'After completing the commanded number of orbits in Science mode ... the formation automatically enters Transfer mode'"

  # --- fault responses (FR mode responses, [FM] Figure 13 and Figure 12) ---
  # Revert to Standby: "a transfer out to a larger holding relative orbit to slowly begin to
  # increase spacecraft separation" [FM] Figure 7. From Science that is a Transfer towards
  # Standby; a Transfer already under way turns round. In Standby there is nothing to do, and
  # Safe/Escape are left only by command or CAM completion.
  - id: revert_from_science
    from: science
    to: transfer
    trigger: fr_revert_to_standby
    kind: autonomous
    sets: {transfer_target: standby}
    regimes: [autonomous_nominal, autonomous_offnominal]
    cite: "[FM] Figure 13 mode response 'Revert to Standby'"
  - id: revert_in_transfer
    from: transfer
    to: transfer
    trigger: fr_revert_to_standby
    kind: autonomous
    sets: {transfer_target: standby}
    regimes: [autonomous_nominal, autonomous_offnominal]
    cite: "[FM] Figure 13 mode response 'Revert to Standby'"
  # Switch to Safe: "the payload entering Safe mode from any of the nominal payload mission modes
  # (Standby, Transfer, Science)" [CONOPS] Mission Modes.
  - {id: safe_from_standby, from: standby, to: safe, trigger: fr_switch_to_safe, kind: autonomous, regimes: [autonomous_nominal, autonomous_offnominal], cite: "[CONOPS] standard fault recovery sequence"}
  - {id: safe_from_transfer, from: transfer, to: safe, trigger: fr_switch_to_safe, kind: autonomous, regimes: [autonomous_nominal, autonomous_offnominal], cite: "[CONOPS] standard fault recovery sequence"}
  - {id: safe_from_science, from: science, to: safe, trigger: fr_switch_to_safe, kind: autonomous, regimes: [autonomous_nominal, autonomous_offnominal], cite: "[CONOPS] standard fault recovery sequence"}
  # Escape: only from Safe, and only if no CAM was flown yet in this off-nominal episode. [FM]
  # "Once the CAM has been executed, the spacecraft will transition back to Safe mode, with
  # future autonomous transitions to Escape mode prevented since one CAM should be sufficient".
  # Every autonomous entry into Escape goes through Safe: [CONOPS] "The sequence begins with the
  # payload entering Safe mode from any of the nominal payload mission modes (Standby, Transfer,
  # Science). Upon entering Safe mode, the state machine powers down all non-critical subsystems
  # and the GNC software will check to see if an escape maneuver is necessary. If a maneuver is
  # required, the payload will transition into Escape mode"; [FM] Safe "can be exited via ground
  # command, or if a collision risk is detected and a CAM maneuver needs to be executed – in
  # which case a transition to Escape mode occurs"; for the 2022 logic "the new deputy proceeds
  # from Safe mode to Escape mode". DECISION: in ONE FD cycle. The L3 response ("recommending a
  # CAM and switch to Escape mode", [FM] Fault Response Implementation) is one response of one
  # FR call, executed as Switch to Safe (safe_from_*) and then Safe -> Escape in the same step:
  # the text has the escape check happen "upon entering Safe mode", and FD passes a diagnosis to
  # FR only when it changes, so an unchanged collision risk would never be answered on a later
  # cycle. Never from Preliminary Operations (ground-run commissioning): it has no Safe edge.
  - {id: escape_from_safe, from: safe, to: escape, trigger: fr_escape, guard: "not cam_done", kind: autonomous, sets: {cam_done: true}, regimes: [autonomous_nominal, autonomous_offnominal], cite: "[CONOPS] 'If a maneuver is required, the payload will transition into Escape mode'; [FM] Safe 'can be exited ... if a collision risk is detected and a CAM maneuver needs to be executed'"}
  - id: cam_done_to_safe
    from: escape
    to: safe
    trigger: cam_complete
    kind: autonomous
    regimes: [autonomous_nominal, autonomous_offnominal]
    cite: "[CONOPS] 'Once the GNC algorithm specifies that the maneuver is complete, the spacecraft will transition back to Safe mode'"
