# spec/aff5's own copy of spec/visors/monitors.yaml (taken as it is, as `extends` did) plus the
# formation-cost monitor of [AFF] Section III.C (the channel formation_cost_m2, the status
# formation_intact and its monitor, marked "[AFF] Section III.C" below). Keep the rest equal to
# spec/visors/monitors.yaml (tests/fleet/test_formation_cost.py checks it).
#
# Fault detection (FD): telemetry channels, statuses, and the monitors that diagnose them.
# [FM] "Fault Detection Implementation", Table 3 "Subsystem and formation statuses diagnosis
# tables with sample entries" and Table 4 "List of statuses used to represent the local's and
# formation's health". FD reads the telemetry database at 1 Hz; a condition that holds
# continuously for at least its persistence duration diagnoses its status; the conditions of one
# status combine by OR/AND. FD hands a diagnosis to FR only when it differs from the previous one.
#
# DECISION (persistence): "if it evaluates to true for longer than the persistence duration"
# is read on the 1 Hz samples as "true on every sample spanning at least the duration": a
# condition first true at t0 counts from the sample at t0 + persistence (60 s later for 1 min).
#
# Where the papers give a threshold it is used exactly (Table 3 rows are marked "[FM] Table 3").
# Every other threshold is an ASSUMPTION, marked so: the papers name the status but not its
# monitor ("sample entries"); the values are placeholders chosen to be plausible for the
# hardware and are expected to be tuned before flight ("tuning the FD thresholds before flight
# based on real subsystem telemetry", [FM] Future Work) - which is why they are parameters.
kind: monitors

channels:
  # --- local subsystem telemetry ---
  - {id: prop_temperature_c, type: float, unit: degC, source: local, nominal: 20.0, title: "Temperature of prop system"}
  - {id: prop_pressure_atm, type: float, unit: atm, source: local, nominal: 2.0, title: "Pressure of prop system"}
  - {id: prop_heartbeat_age_s, type: float, unit: s, source: local, nominal: 0.0, title: "Age of the prop controller's last heartbeat"}
  - {id: isl_radio_current_a, type: float, unit: A, source: local, nominal: 0.4, title: "ISL (XLINK) radio supply current"}
  - {id: isl_heartbeat_age_s, type: float, unit: s, source: local, nominal: 0.0, title: "Age of the ISL driver's last heartbeat"}
  - {id: science_current_a, type: float, unit: A, source: local, nominal: 0.5, title: "Science instrument supply current"}
  - {id: science_heartbeat_age_s, type: float, unit: s, source: local, nominal: 0.0, title: "Age of the science instrument's last heartbeat"}
  - {id: fsw_assert, type: bool, source: local, nominal: false, title: "FSW assert raised (the app is about to stop)"}
  - {id: nav_converged, type: bool, source: local, nominal: true, title: "Relative navigation filter converged"}
  - {id: planner_ok, type: bool, source: local, nominal: true, title: "Guidance produced a valid maneuver plan"}
  - {id: adcs_pointing_error_deg, type: float, unit: deg, source: local, nominal: 0.1, title: "ADCS pointing error"}
  - {id: gnc_time_to_risk_s, type: float, unit: s, source: local, nominal: 1.0e9,
     title: "GNC-046 service: time until RN separation incl. 3-sigma drops below 5 m (1e9 = none in 24 h)"}
  # --- from the remote over the ISL (its own self-diagnosis, principle 1) ---
  # `meaning:` tells the runtime's telemetry database which channel it fills from the link:
  # the time since the last message ([FM] Table 3 "time since last remote message"), the
  # remote's shutdown notice ([FM] Strategy for Responding to Faults) and the statuses it
  # shares in its state of health ([FM] Figure 10, principle 1).
  - {id: time_since_remote_msg_s, type: float, unit: s, source: remote, nominal: 0.0, title: "Time since last message from remote", meaning: since_remote}
  - {id: remote_shutdown_notice, type: bool, source: remote, nominal: false,
     title: "The last message from the remote was its emergency shutdown notice", meaning: remote_shutdown}
  - {id: remote_maneuver_planning_ok, type: bool, source: remote, nominal: true, title: "Remote's maneuver planning status", meaning: remote_planning}
  - {id: remote_maneuver_execution_ok, type: bool, source: remote, nominal: true, title: "Remote's maneuver execution status", meaning: remote_execution}
  # --- [AFF] Section III.C: the formation's own health, from the member's virtual centre ---
  # "If two or more spacecraft experience a similar fault, the formation will break. In this
  # case, such a fault is detectable by evaluating the center state cost in Eq. 13." The fleet
  # simulation (visors_logic/fleet/logic.py) writes each member's unweighted Eq. 13 cost
  # (|e_ii|^2 + sum_j |e_ji|^2 over the positions of its local centre's errors, m^2) here.
  - {id: formation_cost_m2, type: float, unit: m2, source: local, nominal: 0.0,
     title: "Virtual-centre cost of the formation ([AFF] Eq. 13)", meaning: formation_cost}

# The subsystems FD diagnoses and L1 turns off or power cycles: [FM] Table 4 (Prop, ISL,
# Science Instr.). `meaning: link` marks the inter-satellite link: a member sends no state of
# health while it is off ([FM] Figure 10: status sharing goes over the ISL).
subsystems:
  - {id: prop, title: "Propulsion"}
  - {id: isl, title: "Inter-satellite link (XLINK radio)", meaning: link}
  - {id: science, title: "Science instrument"}

statuses:
  # Subsystem statuses (local), [FM] Table 4. true = the error is present.
  - {id: prop_hw_error, group: subsystem, polarity: fault, subsystem: prop, error: hw, title: "Prop HW Error"}
  - {id: prop_sw_error, group: subsystem, polarity: fault, subsystem: prop, error: sw, title: "Prop SW Error"}
  - {id: isl_hw_error, group: subsystem, polarity: fault, subsystem: isl, error: hw, title: "ISL HW Error"}
  - {id: isl_sw_error, group: subsystem, polarity: fault, subsystem: isl, error: sw, title: "ISL SW Error"}
  - {id: science_hw_error, group: subsystem, polarity: fault, subsystem: science, error: hw, title: "Science Instr. HW Error"}
  - {id: science_sw_error, group: subsystem, polarity: fault, subsystem: science, error: sw, title: "Science Instr. SW Error"}
  # Formation statuses (whole formation), [FM] Table 4, in the order of the L2 table inputs.
  # true = working (the table's 1); the monitor diagnoses the "Not Running/Not Working" fault.
  # `meaning:` app: the status the FSW assert handler reads (false: the app is stopping, [FM]
  # Multi-Agent Fault Handling); planning / execution: the own statuses a member sends in its
  # state of health, which the remote reads as its *_remote statuses ([FM] Figure 10). `mirror:`
  # is the same status in the remote's view ([FM] Table 4 "(Local)"/"(Remote)"): the L2 table's
  # congruence is checked on mirrored views; a formation status without one (ISL Connected) is
  # shared by both views.
  - {id: fsw_app_local, group: formation, polarity: working, title: "FSW App Running (Local)", meaning: app, mirror: fsw_app_remote}
  - {id: isl_connected, group: formation, polarity: working, title: "ISL Connected"}
  - {id: fsw_app_remote, group: formation, polarity: working, title: "FSW App Running (Remote)"}
  - {id: maneuver_planning_local, group: formation, polarity: working, title: "Maneuver Planning Working (Local)", meaning: planning, mirror: maneuver_planning_remote}
  - {id: maneuver_planning_remote, group: formation, polarity: working, title: "Maneuver Planning Working (Remote)"}
  - {id: maneuver_execution_local, group: formation, polarity: working, title: "Maneuver Execution Working (Local)", meaning: execution, mirror: maneuver_execution_remote}
  - {id: maneuver_execution_remote, group: formation, polarity: working, title: "Maneuver Execution Working (Remote)"}
  # [AFF] Section III.C: "If this cost gets large, the formation can be considered to have
  # failed". A status of the whole formation, seen alike from every pair (no mirror, as ISL
  # Connected): each pair's database holds the member's own cost.
  - {id: formation_intact, group: formation, polarity: working, title: "Formation intact (virtual-centre cost, [AFF] Eq. 13)"}
  # Formation safety (L3): "imminent collision / passive safety violation" [FM] Figure 11.
  - {id: collision_risk, group: safety, polarity: fault, title: "Collision risk (passive safety violation)"}

monitors:
  - status: prop_hw_error
    combine: or
    conditions:
      - {channel: prop_temperature_c, compare: ">", value: 50.0, persistence_s: 60, cite: "[FM] Table 3"}
      - {channel: prop_pressure_atm, compare: ">", value: 5.0, persistence_s: 60, cite: "[FM] Table 3"}
  - status: prop_sw_error
    combine: or
    conditions:
      - {channel: prop_heartbeat_age_s, compare: ">", value: 5.0, persistence_s: 10, cite: "ASSUMPTION: hung controller = no heartbeat for 5 s, held 10 s"}
  - status: isl_hw_error
    combine: or
    conditions:
      - {channel: isl_radio_current_a, compare: ">", value: 1.5, persistence_s: 5, cite: "ASSUMPTION: overcurrent on the XLINK supply"}
  - status: isl_sw_error
    combine: or
    conditions:
      - {channel: isl_heartbeat_age_s, compare: ">", value: 5.0, persistence_s: 10, cite: "ASSUMPTION: hung ISL driver"}
  - status: science_hw_error
    combine: or
    conditions:
      - {channel: science_current_a, compare: ">", value: 2.0, persistence_s: 5, cite: "ASSUMPTION: overcurrent on the instrument supply"}
  - status: science_sw_error
    combine: or
    conditions:
      - {channel: science_heartbeat_age_s, compare: ">", value: 5.0, persistence_s: 10, cite: "ASSUMPTION: hung instrument software"}
  - status: fsw_app_local
    combine: or
    conditions:
      # The assert handler is the only code that sees its own app stop; [FM] Multi-Agent Fault
      # Handling: it "sends an emergency message alerting the remote that it is about to shutdown".
      - {channel: fsw_assert, compare: "==", value: true, persistence_s: 0, cite: "[FM] Strategy for Responding to Faults (assert handler)"}
  - status: isl_connected
    combine: or
    conditions:
      - {channel: time_since_remote_msg_s, compare: ">", value: 120.0, persistence_s: 0, cite: "[FM] Table 3"}
      - {channel: isl_hw_error, compare: "==", value: true, persistence_s: 120, cite: "[FM] Table 3"}
  - status: fsw_app_remote
    combine: or
    conditions:
      # DECISION (open question 3): the remote's shutdown notice marks its app as not running
      # at once, while the link still reads connected: that is row 3 of the L2 table. When the
      # 2-minute silence timeout then fires, the diagnosis changes to row 2 ("10-----"), which
      # asks for no role switch and the same Revert to Standby: nothing the first response did
      # is undone. A later message from the remote clears the notice.
      - {channel: remote_shutdown_notice, compare: "==", value: true, persistence_s: 0, cite: "[FM] Strategy for Responding to Faults"}
  - status: maneuver_planning_local
    combine: or
    conditions:
      - {channel: nav_converged, compare: "==", value: false, persistence_s: 300, cite: "ASSUMPTION: [FM] Table 1 needs a converged navigation filter; 5 min allowed to reconverge"}
      - {channel: planner_ok, compare: "==", value: false, persistence_s: 60, cite: "ASSUMPTION: guidance failing to plan for 1 min"}
  - status: maneuver_planning_remote
    combine: or
    conditions:
      # The remote applied its own persistence before reporting (principle 1), so none here.
      - {channel: remote_maneuver_planning_ok, compare: "==", value: false, persistence_s: 0, cite: "[FM] Figure 6 status sharing"}
  - status: maneuver_execution_local
    combine: or
    conditions:
      - {channel: prop_hw_error, compare: "==", value: true, persistence_s: 60, cite: "ASSUMPTION: [FM] a subsystem error 'will usually result in a formation error diagnosis if ... not able to be fixed in time'"}
      - {channel: prop_sw_error, compare: "==", value: true, persistence_s: 120, cite: "ASSUMPTION: long enough for power cycles to work"}
      - {channel: adcs_pointing_error_deg, compare: ">", value: 5.0, persistence_s: 60, cite: "ASSUMPTION: thrusters need attitude control (reaction wheels counter the nozzle moment, [CONOPS])"}
  - status: maneuver_execution_remote
    combine: or
    conditions:
      - {channel: remote_maneuver_execution_ok, compare: "==", value: false, persistence_s: 0, cite: "[FM] Figure 6 status sharing"}
  - status: formation_intact
    combine: or
    conditions:
      # [AFF] Section III.C: "once the cost rises above a certain threshold, the formation can be
      # set to a safe mode". ASSUMPTION (the paper gives no number): the threshold is
      # 2 N e_max^2 = 10 m^2 for N = 5 and the 1 m ellipse of [AFF] Section III.C: a healthy
      # member keeps |e| <= e_max, so a healthy cost is at most N e_max^2 = 5 m^2 (3.0-3.9 m^2
      # measured over 12 h, seeds 11-16), and the fleet's built-in formation-break mark is
      # 4 N e_max^2 = 20 m^2 (visors_logic/fleet/monitor.py); two non-correcting members (seeds
      # 11-16) put every member in Safe 31-47 min before that mark. Held 60 s so that one
      # estimate does not decide (tests/fleet/test_formation_cost.py).
      - {channel: formation_cost_m2, compare: ">", value: 10.0, persistence_s: 60, cite: "[AFF] Section III.C (center state cost, Eq. 13)"}
  - status: collision_risk
    combine: or
    conditions:
      # ASSUMPTION: "imminent" = the GNC-046 prediction falls inside the 2-orbit passive safety
      # margin the mission requires at all times ([CONOPS] GNC Requirements); 2 x 5801 s at 600 km.
      - {channel: gnc_time_to_risk_s, compare: "<", value: 11602.0, persistence_s: 0, cite: "[CONOPS] Table 2 GNC-046"}
