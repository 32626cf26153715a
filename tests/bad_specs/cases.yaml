# Broken-spec corpus for tests/test_spec_errors.py.
#
# Each case is a small patch applied to a fresh copy of spec/visors:
#   file:   the spec file to patch (relative to the spec directory)
#   find:   text that must occur exactly once in that file ...
#   replace: ... and what it becomes              (or  delete: true  to remove the file)
# and what the loader must report - at least one diagnostic with all of:
#   expect_file:     the file it names ("." = the spec directory itself)
#   expect_at:       text that occurs once in the PATCHED file; the diagnostic's line is the
#                    line where that text starts (omit for a file-level error: line 0)
#   expect_column_at: optional; the column is where this text first starts on that line
#   expect_message:  a substring of the message
#   expect_hint:     optional substring of the fix hint (every diagnostic must have a hint)
# Lines are computed from the patched text, so the corpus survives edits elsewhere in the spec.

# ---------------------------------------------------------------- typos in keys and ids
- id: typo_key_in_transition
  file: modes.yaml
  find: "    trigger: cmd_formation_acquired\n"
  replace: "    triger: cmd_formation_acquired\n"
  expect_file: modes.yaml
  expect_at: "triger: cmd_formation_acquired"
  expect_column_at: "triger"
  expect_message: "unknown key 'triger'"
  expect_hint: "did you mean 'trigger'"

- id: typo_key_top_level
  file: bus.yaml
  find: "hosts_software: fine_reference_point"
  replace: "host_software: fine_reference_point"
  expect_file: bus.yaml
  expect_at: "host_software: fine_reference_point"
  expect_column_at: "host_software"
  expect_message: "unknown key 'host_software'"
  expect_hint: "did you mean 'hosts_software'"

- id: typo_file_kind
  file: regimes.yaml
  find: "kind: regimes"
  replace: "kind: regime"
  expect_file: regimes.yaml
  expect_at: "kind: regime"
  expect_column_at: "regime"
  expect_message: "unknown or missing file kind 'regime'"
  expect_hint: "did you mean 'regimes'"

- id: unknown_mode_in_transition
  file: modes.yaml
  find: "    from: preliminary_operations\n    to: standby\n"
  replace: "    from: preliminary_operations\n    to: standbye\n"
  expect_file: modes.yaml
  expect_at: "to: standbye"
  expect_column_at: "standbye"
  expect_message: "unknown mode 'standbye'"
  expect_hint: "did you mean 'standby'"

- id: unknown_trigger_in_transition
  file: modes.yaml
  find: "    trigger: cmd_formation_acquired\n"
  replace: "    trigger: cmd_formation_acquird\n"
  expect_file: modes.yaml
  expect_at: "trigger: cmd_formation_acquird"
  expect_column_at: "cmd_formation_acquird"
  expect_message: "unknown trigger 'cmd_formation_acquird'"
  expect_hint: "did you mean 'cmd_formation_acquired'"

- id: unknown_bus_state
  file: bus.yaml
  find: "{id: deploy, from: launch, to: sun_point,"
  replace: "{id: deploy, from: launch, to: sunpoint,"
  expect_file: bus.yaml
  expect_at: "to: sunpoint"
  expect_column_at: "sunpoint"
  expect_message: "unknown bus state 'sunpoint'"
  expect_hint: "did you mean 'sun_point'"

- id: unknown_status_in_monitor
  file: monitors.yaml
  find: "  - status: prop_sw_error\n"
  replace: "  - status: prop_sw_eror\n"
  expect_file: monitors.yaml
  expect_at: "status: prop_sw_eror"
  expect_column_at: "prop_sw_eror"
  expect_message: "unknown status 'prop_sw_eror'"
  expect_hint: "did you mean 'prop_sw_error'"

- id: unknown_channel_in_condition
  file: monitors.yaml
  find: "{channel: prop_pressure_atm, compare:"
  replace: "{channel: prop_presure_atm, compare:"
  expect_file: monitors.yaml
  expect_at: "prop_presure_atm, compare"
  expect_column_at: "prop_presure_atm"
  expect_message: "unknown channel or status 'prop_presure_atm'"
  expect_hint: "did you mean 'prop_pressure_atm'"

- id: unknown_regime_in_transition
  file: modes.yaml
  find: "    regimes: [autonomous_nominal]\n    cite: \"[CONOPS] 'After the last"
  replace: "    regimes: [autonomous_nominall]\n    cite: \"[CONOPS] 'After the last"
  expect_file: modes.yaml
  expect_at: "regimes: [autonomous_nominall]"
  expect_column_at: "autonomous_nominall"
  expect_message: "unknown regime 'autonomous_nominall'"
  expect_hint: "did you mean 'autonomous_nominal'"

- id: unknown_status_in_l2_inputs
  file: fault_response.yaml
  find: "inputs: [fsw_app_local, isl_connected,"
  replace: "inputs: [fsw_app_locl, isl_connected,"
  expect_file: fault_response.yaml
  expect_at: "inputs: [fsw_app_locl"
  expect_column_at: "fsw_app_locl"
  expect_message: "unknown status 'fsw_app_locl'"
  expect_hint: "did you mean 'fsw_app_local'"

- id: unknown_role_in_regime
  file: regimes.yaml
  find: "allowed_roles: [[passive, passive], [active, passive], [passive, active]]"
  replace: "allowed_roles: [[passive, passive], [active, pasive], [pasive, active]]"
  expect_file: regimes.yaml
  expect_at: "[[passive, passive], [active, pasive]"
  expect_column_at: "[active, pasive]"
  expect_message: "unknown role 'pasive'"
  expect_hint: "did you mean 'passive'"

# ---------------------------------------------------------------- wrong types
- id: wrong_type_persistence
  file: monitors.yaml
  find: "{channel: prop_temperature_c, compare: \">\", value: 50.0, persistence_s: 60,"
  replace: "{channel: prop_temperature_c, compare: \">\", value: 50.0, persistence_s: sixty,"
  expect_file: monitors.yaml
  expect_at: "persistence_s: sixty"
  expect_column_at: "sixty"
  expect_message: "must be a number, not text"

- id: wrong_type_boolean
  file: modes.yaml
  find: "    nominal: false\n    maneuvers: false\n  - id: standby"
  replace: "    nominal: maybe\n    maneuvers: false\n  - id: standby"
  expect_file: modes.yaml
  expect_at: "nominal: maybe"
  expect_column_at: "maybe"
  expect_message: "must be a boolean"

- id: wrong_type_threshold
  file: monitors.yaml
  find: "{channel: prop_pressure_atm, compare: \">\", value: 5.0,"
  replace: "{channel: prop_pressure_atm, compare: \">\", value: \"5 atm\","
  expect_file: monitors.yaml
  expect_at: "value: \"5 atm\""
  expect_column_at: "\"5 atm\""
  expect_message: "'prop_pressure_atm' is a number; '5 atm' is not"

- id: wrong_enum_value
  file: fault_response.yaml
  find: "{when: \"10-----\", if_active: no_switch, if_passive: no_switch, mode: revert_to_standby"
  replace: "{when: \"10-----\", if_active: no_switch, if_passive: no_switch, mode: revert_to_stanby"
  expect_file: fault_response.yaml
  expect_at: "mode: revert_to_stanby"
  expect_column_at: "revert_to_stanby"
  expect_message: "'revert_to_stanby' is not allowed"
  expect_hint: "did you mean 'revert_to_standby'"

- id: bad_enum_initial
  file: modes.yaml
  find: "values: [science, standby], initial: science, meaning: transfer_target}"
  replace: "values: [science, standby], initial: scienc, meaning: transfer_target}"
  expect_file: modes.yaml
  expect_at: "initial: scienc,"
  expect_column_at: "scienc,"
  expect_message: "initial value 'scienc' is not a enum{science, standby}"

# ---------------------------------------------------------------- L2 patterns
- id: l2_pattern_too_short
  file: fault_response.yaml
  find: "{when: \"0------\","
  replace: "{when: \"0-----\","
  expect_file: fault_response.yaml
  expect_at: "{when: \"0-----\","
  expect_column_at: "\"0-----\""
  expect_message: "pattern '0-----' has 6 characters for 7 inputs"

- id: l2_pattern_too_long
  file: fault_response.yaml
  find: "{when: \"1111111\","
  replace: "{when: \"11111111\","
  expect_file: fault_response.yaml
  expect_at: "{when: \"11111111\","
  expect_column_at: "\"11111111\""
  expect_message: "has 8 characters for 7 inputs"

- id: l2_pattern_bad_character
  file: fault_response.yaml
  find: "{when: \"10-----\","
  replace: "{when: \"10x----\","
  expect_file: fault_response.yaml
  expect_at: "{when: \"10x----\","
  expect_column_at: "\"10x----\""
  expect_message: "'10x----' has the wrong form"
  expect_hint: "use only 1 (working), 0 (not working) and - (irrelevant)"

# ---------------------------------------------------------------- duplicates
- id: duplicate_mode_id
  file: modes.yaml
  find: "  - id: transfer\n    title: \"Transfer\""
  replace: "  - id: standby\n    title: \"Transfer\""
  expect_file: modes.yaml
  expect_at: "standby\n    title: \"Transfer\""
  expect_column_at: "standby"
  expect_message: "duplicate mode id 'standby'"

- id: duplicate_transition_id
  file: modes.yaml
  find: "  - id: start_campaign\n"
  replace: "  - id: acquire_standby\n"
  expect_file: modes.yaml
  expect_at: "acquire_standby\n    from: standby"
  expect_column_at: "acquire_standby"
  expect_message: "duplicate mode transition id 'acquire_standby'"

- id: duplicate_yaml_key
  file: roles.yaml
  find: "  epoch_initial: 0\n"
  replace: "  epoch_initial: 0\n  epoch_initial: 1\n"
  expect_file: roles.yaml
  expect_at: "epoch_initial: 1"
  expect_column_at: "epoch_initial"
  expect_message: "duplicate key 'epoch_initial'"
  expect_hint: "remove or rename one of the two keys"

- id: status_monitored_twice
  file: monitors.yaml
  find: "  - status: science_sw_error\n"
  replace: "  - status: science_hw_error\n"
  expect_file: monitors.yaml
  expect_at: "science_hw_error\n    combine: or\n    conditions:\n      - {channel: science_heartbeat_age_s"
  expect_column_at: "science_hw_error"
  expect_message: "status 'science_hw_error' is diagnosed twice"

# ---------------------------------------------------------------- YAML syntax
- id: yaml_mapping_in_value
  file: bus.yaml
  find: "initial: launch\n"
  replace: "initial: launch: now\n"
  expect_file: bus.yaml
  expect_at: "initial: launch: now"
  expect_column_at: ": now"
  expect_message: "mapping values are not allowed here"

- id: yaml_unclosed_flow_sequence
  file: bus.yaml
  find: "  - {id: launch, title: \"Launch\"}\n"
  replace: "  - {id: launch, title: \"Launch\"\n"
  expect_file: bus.yaml
  expect_at: "  - {id: sun_point"
  expect_message: "invalid YAML"

- id: yaml_tab_indent
  file: mission.yaml
  find: "fd_period_s: 1.0"
  replace: "\tfd_period_s: 1.0"
  expect_file: mission.yaml
  expect_at: "\tfd_period_s"
  expect_column_at: "\tfd_period_s"
  expect_message: "cannot start any token"
  expect_hint: "tabs"

- id: yaml_python_tag
  file: mission.yaml
  find: "name: visors\n"
  replace: "name: !!python/object/apply:os.system [\"echo pwned\"]\n"
  expect_file: mission.yaml
  expect_at: "name: !!python"
  expect_column_at: "!!python"
  expect_message: "could not determine a constructor"
  expect_hint: "remove the YAML tag"

- id: yaml_control_character
  file: roles.yaml
  find: "  epoch_initial: 0\n"
  replace: "  epoch_initial: 0\x07\n"
  expect_file: roles.yaml
  expect_at: "epoch_initial: 0\x07"
  expect_column_at: "\x07"
  expect_message: "special characters are not allowed"

- id: yaml_recursive_alias
  file: mission.yaml
  find: "spacecraft:\n"
  replace: "loop: &loop [*loop]\nspacecraft:\n"
  expect_file: mission.yaml
  expect_at: "loop: &loop"
  expect_message: "recursive"

- id: yaml_block_end
  file: assumptions.yaml
  find: "kind: assumptions\n"
  replace: "- kind: assumptions\n"
  expect_file: assumptions.yaml
  expect_at: "assumptions:\n  - id: ground.role_epoch_fresh"
  expect_column_at: "assumptions"
  expect_message: "expected <block end>"

- id: not_a_mapping
  file: fmeca.yaml
  find: "kind: fmeca\nmatrices:\n"
  replace: "- kind: fmeca\n- matrices:\n"
  expect_file: fmeca.yaml
  expect_at: "- kind: fmeca"
  expect_column_at: "- kind"
  expect_message: "a spec file must be a YAML mapping"

# ---------------------------------------------------------------- missing pieces
- id: missing_required_file
  file: regimes.yaml
  delete: true
  expect_file: "."
  expect_message: "no file of kind 'regimes'"
  expect_hint: "add regimes.yaml"

- id: missing_required_key
  file: modes.yaml
  find: "initial: preliminary_operations\n"
  replace: ""
  expect_file: modes.yaml
  expect_at: "kind: modes"
  expect_message: "missing the required key 'initial'"

- id: status_without_monitor
  file: monitors.yaml
  find: "  - {id: collision_risk, group: safety,"
  replace: "  - {id: adcs_hw_error, group: subsystem, polarity: fault, subsystem: adcs, error: hw}\n  - {id: collision_risk, group: safety,"
  expect_file: monitors.yaml
  expect_at: "{id: adcs_hw_error"
  expect_column_at: "adcs_hw_error"
  expect_message: "status 'adcs_hw_error' has no monitor"

- id: monitor_cycle
  file: monitors.yaml
  find: "{channel: isl_radio_current_a, compare: \">\", value: 1.5, persistence_s: 5,"
  replace: "{channel: isl_connected, compare: \"==\", value: false, persistence_s: 5,"
  expect_file: monitors.yaml
  expect_at: "status: isl_hw_error"
  expect_message: "cycle: isl_hw_error -> isl_connected -> isl_hw_error"

# ---------------------------------------------------------------- numbers that must agree
- id: rpn_mismatch
  file: fmeca.yaml
  find: "{id: \"1\", severity: 4, likelihood: 2, observability: 4, rpn: 32,"
  replace: "{id: \"1\", severity: 4, likelihood: 2, observability: 4, rpn: 33,"
  expect_file: fmeca.yaml
  expect_at: "rpn: 33"
  expect_column_at: "33"
  expect_message: "RPN 33 is not severity x likelihood x observability = 32"
  expect_hint: "rpn: 32"

- id: rating_out_of_range
  file: fmeca.yaml
  find: "{id: \"2\", severity: 3,"
  replace: "{id: \"2\", severity: 6,"
  expect_file: fmeca.yaml
  expect_at: "severity: 6"
  expect_column_at: "6,"
  expect_message: "6 is greater than the maximum of 5"

# ---------------------------------------------------------------- expressions
- id: guard_syntax_error
  file: modes.yaml
  find: "    guard: \"transfer_target == 'science'\"\n"
  replace: "    guard: \"transfer_target == = 'science'\"\n"
  expect_file: modes.yaml
  expect_at: "transfer_target == = 'science'"
  expect_column_at: "= 'science'"
  expect_message: "unexpected character '='"

- id: guard_c_operator
  file: modes.yaml
  find: "    guard: \"transfer_target == 'science'\"\n"
  replace: "    guard: \"transfer_target == 'science' && cam_done\"\n"
  expect_file: modes.yaml
  expect_at: "&& cam_done"
  expect_column_at: "&&"
  expect_message: "unexpected character '&'"
  expect_hint: "use 'and'/'or'/'not'"

- id: guard_unknown_name
  file: modes.yaml
  find: "{id: escape_from_safe, from: safe, to: escape, trigger: fr_escape, guard: \"not cam_done\""
  replace: "{id: escape_from_safe, from: safe, to: escape, trigger: fr_escape, guard: \"not cam_dne\""
  expect_file: modes.yaml
  expect_at: "guard: \"not cam_dne\""
  expect_column_at: "cam_dne"
  expect_message: "unknown name 'cam_dne'"
  expect_hint: "did you mean 'cam_done'"

- id: guard_enum_literal_not_in_enum
  file: modes.yaml
  find: "    guard: \"transfer_target == 'standby'\"\n"
  replace: "    guard: \"transfer_target == 'orbit'\"\n"
  expect_file: modes.yaml
  expect_at: "transfer_target == 'orbit'"
  expect_column_at: "'orbit'"
  expect_message: "'orbit' is not one of science, standby"

- id: guard_type_error
  file: modes.yaml
  find: "{id: escape_from_safe, from: safe, to: escape, trigger: fr_escape, guard: \"not cam_done\""
  replace: "{id: escape_from_safe, from: safe, to: escape, trigger: fr_escape, guard: \"cam_done > 1\""
  expect_file: modes.yaml
  expect_at: "guard: \"cam_done > 1\""
  expect_column_at: "> 1"
  expect_message: "cannot compare bool with int"

- id: guard_not_boolean
  file: modes.yaml
  find: "{id: escape_from_safe, from: safe, to: escape, trigger: fr_escape, guard: \"not cam_done\""
  replace: "{id: escape_from_safe, from: safe, to: escape, trigger: fr_escape, guard: \"transfer_target\""
  expect_file: modes.yaml
  expect_at: "guard: \"transfer_target\""
  expect_message: "a bool is needed"

- id: accept_when_bad_literal
  file: roles.yaml
  find: "accept_when: \"role == 'passive' and"
  replace: "accept_when: \"role == 'pasive' and"
  expect_file: roles.yaml
  expect_at: "accept_when:"
  expect_column_at: "'pasive'"
  expect_message: "'pasive' is not one of active, passive"

# ---------------------------------------------------------------- meaning
- id: recv_switch_typo
  file: roles.yaml
  find: "  recv_switch: on_command\n"
  replace: "  recv_switch: on_comand\n"
  expect_file: roles.yaml
  expect_at: "recv_switch: on_comand"
  expect_column_at: "on_comand"
  expect_message: "'on_comand' is not allowed"
  expect_hint: "did you mean 'on_command'"

- id: role_switch_without_epochs_key
  file: roles.yaml
  find: "  epochs: true\n"
  replace: ""
  expect_file: roles.yaml
  expect_at: "demote_before_promote: true"
  expect_message: "missing the required key 'epochs'"
  expect_hint: "add 'epochs: ...'"

- id: link_capacity_zero
  file: assumptions.yaml
  find: "  capacity: 2\n"
  replace: "  capacity: 0\n"
  expect_file: assumptions.yaml
  expect_at: "capacity: 0"
  expect_column_at: "0"
  expect_message: "link.capacity"

- id: link_behaviour_not_boolean
  file: assumptions.yaml
  find: "  duplicate: true\n"
  replace: "  duplicate: sometimes\n"
  expect_file: assumptions.yaml
  expect_at: "duplicate: sometimes"
  expect_message: "must be a boolean"

- id: asymmetric_role_pairs
  file: regimes.yaml
  find: "allowed_roles: [[passive, passive], [active, passive], [passive, active]]"
  replace: "allowed_roles: [[passive, passive], [active, passive]]"
  expect_file: regimes.yaml
  expect_at: "allowed_roles: [[passive, passive], [active, passive]]"
  expect_message: "allows (active, passive) but not (passive, active)"

- id: l1_rule_wrong_subsystem
  file: fault_response.yaml
  find: "{status: prop_hw_error, subsystem: prop, action: turn_off}"
  replace: "{status: prop_hw_error, subsystem: isl, action: turn_off}"
  expect_file: fault_response.yaml
  expect_at: "{status: prop_hw_error, subsystem: isl"
  expect_column_at: "isl, action"
  expect_message: "'prop_hw_error' belongs to subsystem 'prop'"

- id: command_kind_on_autonomous_trigger
  file: modes.yaml
  find: "    trigger: campaign_complete\n    kind: autonomous\n"
  replace: "    trigger: campaign_complete\n    kind: command\n"
  expect_file: modes.yaml
  expect_at: "kind: command\n    sets: {transfer_target: standby}\n    regimes: [autonomous_nominal]"
  expect_message: "is command but trigger 'campaign_complete' comes from the autonomous"
