# spec/aff16's own copy of spec/visors/fault_response.yaml plus one L2 input and row: the
# formation-cost status of [AFF] Section III.C (formation_intact, monitors.yaml), marked below.
#
# Fault response (FR). [FM] "Fault Response Implementation", Figures 11, 12 and 13.
# One FR call prescribes exactly one level: L3 first and separately, else L1, else L2; a final
# deconfliction block makes sure only one level comes out.
kind: fault_response

# Deconfliction order, highest first. [FM] Figure 12: "L3 faults ... are always handled
# separately and with first priority"; "it first executes the L1 Subsystem Response logic";
# "if an L1 level response is recommended, then the L2 block will be skipped".
order: [L3, L1, L2]

# DECISION (open question 4, what makes a fault "higher priority"): every rule below has a
# priority number. [FM] Operating Regimes: "Once handled, if another anomaly occurs while still
# in this regime, the fault detection and response logic will only prescribe a response to it if
# it is considered a 'higher priority' fault. This is done to ensure that responses executed for
# low level faults do not jeopardize the effectiveness of previous collision avoiding
# responses." So in the autonomous off-nominal regime a new diagnosis gets a response only if
# its priority is STRICTLY HIGHER than the highest priority handled so far in the episode (reset
# on entry to ground_controlled). `higher` is also the loader's default; `at_least` (answer
# equal priorities too, e.g. a second L1 fault or a second power cycle of a SW error that
# survived the first) remains an option, compared by proof and by scenario in
# verification/README.md. The cost of `higher`: all L1 rules share one priority, so an episode
# gets at most one L1 response (the first usually comes in the nominal regime, where nothing is
# gated) and the power-cycle limit below is never reached within one episode, although [FM]
# counts "each time the same subsystem is power cycled during the off-nominal autonomous
# regime". Read literally the gate is for "another anomaly"; a SW error that survives its
# power cycle instead escalates to L2 ([FM] Figure 11: "on the next FD component call it will
# re-diagnose the fault as an L2 (formation) level fault"), and every L2 row ranks above L1.
# L3 is never gated (either option): [FM] "L3 faults ... are always handled separately and with
# first priority", and the gate is there to protect collision-avoiding responses, not to stop
# them; gating a second collision risk at the top priority fails fr.l3_preempts (verification/README.md).
# Priorities follow the linear progression of [FM] Figure 7 (earlier, more fundamental losses
# rank higher); mirrored rows carry the same priority so both members gate a mirrored fault the
# same way.
offnominal_gate: higher

l3:
  # [FM] Figure 12 "L3 Escape Decision Logic": recommend a CAM and Escape on an imminent
  # collision / passive safety violation.
  # DECISION (open question 7, who flies the CAM): only the active member, because only it may
  # maneuver (principle 5; the orbit is not designed for both to maneuver). The passive member
  # goes to Safe and does not maneuver. After one CAM in an episode Escape is refused by the
  # mode machine (modes.yaml guard "not cam_done") and the response degrades to Safe.
  status: collision_risk
  if_active: escape
  if_passive: switch_to_safe
  priority: 100

l1:
  # "If a HW Error is diagnosed ... turn off that subsystem to prevent further damage, and if a
  # SW Error is diagnosed ... power cycle that subsystem" [FM] Fault Response Implementation.
  # "ensuring that a subsystem is never power cycled more than a few times (counter is reset upon
  # entry into the ground-controlled regime)". ASSUMPTION: "a few" = 3.
  power_cycle_limit: 3
  priority: 20
  # A rule applies only while its subsystem is powered (HW) or has power cycles left (SW);
  # otherwise L1 has nothing left to try and the fault escalates to L2 ([FM] Figure 11).
  # When several subsystems are in error at once, the first rule in this list wins; the rest
  # are handled on the following FR calls (one level, one action per call).
  rules:
    - {status: prop_hw_error, subsystem: prop, action: turn_off}
    - {status: isl_hw_error, subsystem: isl, action: turn_off}
    - {status: science_hw_error, subsystem: science, action: turn_off}
    - {status: prop_sw_error, subsystem: prop, action: power_cycle}
    - {status: isl_sw_error, subsystem: isl, action: power_cycle}
    - {status: science_sw_error, subsystem: science, action: power_cycle}

# [FM] Figure 13 "Table defined logic that implements the L2 multi-agent fault response logic".
# Inputs in the paper's order; 1 = working, 0 = not, - = irrelevant. All ten rows, as printed.
#
# DECISION (open question 2, row 1): an active member whose own app is dying "SendSwitch"es by
# putting the delegation (with its next epoch) in the emergency shutdown notice its assert
# handler sends; that notice is the only message a dying app can still send.
# DECISION (open question 5, "formation level" responses): principle 2 forbids ROLE responses
# without remote state of health; mode responses are local safing of one's own spacecraft and
# stay allowed. Rows 1-2 therefore switch no role (row 1 delegates through the notice, which is
# the remote-aware exception principle 5 allows to the active member) and revert to Standby.
l2_table:
  # [AFF] Section III.C: the eighth input, formation_intact (the centre cost of Eq. 13 below
  # its threshold). Rows 1-3 (an app or the link lost) do not read it; rows 4-10 are [FM]'s
  # with the formation intact; row 11 is the paper's response to a failed formation.
  inputs: [fsw_app_local, isl_connected, fsw_app_remote, maneuver_planning_local, maneuver_planning_remote, maneuver_execution_local, maneuver_execution_remote, formation_intact]
  rows:
    - {when: "0-------", if_active: send_switch, if_passive: no_switch, mode: revert_to_standby, priority: 80}
    - {when: "10------", if_active: no_switch, if_passive: no_switch, mode: revert_to_standby, priority: 80}
    - {when: "110-----", if_active: no_switch, if_passive: recv_switch, mode: revert_to_standby, priority: 80}
    - {when: "11100--1", if_active: no_switch, if_passive: no_switch, mode: switch_to_safe, priority: 70}
    - {when: "11110--1", if_active: no_switch, if_passive: recv_switch, mode: no_mode_switch, priority: 60}
    - {when: "11101--1", if_active: send_switch, if_passive: no_switch, mode: no_mode_switch, priority: 60}
    - {when: "11111001", if_active: no_switch, if_passive: no_switch, mode: switch_to_safe, priority: 50}
    - {when: "11111101", if_active: no_switch, if_passive: recv_switch, mode: no_mode_switch, priority: 40}
    - {when: "11111011", if_active: send_switch, if_passive: no_switch, mode: no_mode_switch, priority: 40}
    # All working: no formation fault, nothing to respond to.
    - {when: "11111111", if_active: no_switch, if_passive: no_switch, mode: no_mode_switch, priority: 0}
    # [AFF] Section III.C: "If this cost gets large, the formation can be considered to have
    # failed. Although the system is not able to detect which spacecraft have failed, once the
    # cost rises above a certain threshold, the formation can be set to a safe mode": Safe
    # (modes.yaml: no maneuvers), whatever the pair's other statuses say (which member failed is
    # not known), and no role change. DECISION (priority): 75, above every row that answers a
    # single member's fault (70 and below), so that it passes the off-nominal gate after a
    # correction-monitor diagnosis (row 8 or 9) was answered; below the app and link rows (80).
    - {when: "111----0", if_active: no_switch, if_passive: no_switch, mode: switch_to_safe, priority: 75}
