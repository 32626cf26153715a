# Fault response (FR). [FM] "Fault Response Implementation", Figures 11, 12 and 13.
# One FR call prescribes exactly one level: L3 first and separately, else L1, else L2; a final
# deconfliction block makes sure only one level comes out.
kind: fault_response

# Deconfliction order, highest first. [FM] Figure 12: "L3 faults ... are always handled
# separately and with first priority"; "it first executes the L1 Subsystem Response logic";
# "if an L1 level response is recommended, then the L2 block will be skipped".
order: [L3, L1, L2]

# DECISION (open question 4, what makes a fault "higher priority"): every rule below has a
# priority number. In the autonomous off-nominal regime a new diagnosis gets a response only if
# its priority is AT LEAST the highest priority handled so far in the episode (reset on entry
# to ground_controlled). "At least" rather than "strictly higher": the same fault diagnosed
# again after an unsuccessful response (a SW error that survives a power cycle) must get its
# next response, or the bounded power-cycle counter would mean nothing. Priorities follow the
# linear progression of [FM] Figure 7 (earlier, more fundamental losses rank higher); mirrored
# rows carry the same priority so both members gate a mirrored fault the same way.
offnominal_gate: at_least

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
  # [CONOPS] "the deputy performs the same assessment and determines that it is responsible for
  # the link failure. Thus, the deputy remains in Safe mode (disallowing it from executing an
  # escape maneuver)".
  active_override: {when: "isl_responsible and not isl_connected", response: switch_to_safe}

# [CONOPS] "the chief waits for a predefined buffer period (in case the fault on the deputy is
# short-lived) and then independently switches its role to become the new deputy. Then, the new
# deputy proceeds from Safe mode to Escape mode ... Next, the new deputy broadcasts a flag
# indicating the role switch" ... "auto-switching needs to be limited only to scenarios where a
# collision risk exists and there is an inter-satellite link failure".
# DECISION (open question 6): a non-responsible deputy keeps its role and follows L3 (escape);
# the flag is cleared (superseded) by any later role message with a higher epoch.
auto_switch:
  role: passive
  when: "collision_risk and not isl_connected and not isl_responsible"
  buffer_event: buffer_elapsed

# [CONOPS] "logic is implemented to enter a holding period following the detection of a fault on
# one spacecraft to determine if a dual spacecraft fault scenario is occurring".
holding:
  event: hold_elapsed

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
  inputs: [fsw_app_local, isl_connected, fsw_app_remote, maneuver_planning_local, maneuver_planning_remote, maneuver_execution_local, maneuver_execution_remote]
  rows:
    - {when: "0------", if_active: send_switch, if_passive: no_switch, mode: revert_to_standby, priority: 80}
    - {when: "10-----", if_active: no_switch, if_passive: no_switch, mode: revert_to_standby, priority: 80}
    - {when: "110----", if_active: no_switch, if_passive: recv_switch, mode: revert_to_standby, priority: 80}
    - {when: "11100--", if_active: no_switch, if_passive: no_switch, mode: switch_to_safe, priority: 70}
    - {when: "11110--", if_active: no_switch, if_passive: recv_switch, mode: no_mode_switch, priority: 60}
    - {when: "11101--", if_active: send_switch, if_passive: no_switch, mode: no_mode_switch, priority: 60}
    - {when: "1111100", if_active: no_switch, if_passive: no_switch, mode: switch_to_safe, priority: 50}
    - {when: "1111110", if_active: no_switch, if_passive: recv_switch, mode: no_mode_switch, priority: 40}
    - {when: "1111101", if_active: send_switch, if_passive: no_switch, mode: no_mode_switch, priority: 40}
    # All working: no formation fault, nothing to respond to.
    - {when: "1111111", if_active: no_switch, if_passive: no_switch, mode: no_mode_switch, priority: 0}
