"""The fixed words of the spec language: response vocabularies and the meanings ids may carry.

One module, read by the schema, the loader, the IR's derived facts (:mod:`.facts`) and every
backend, so a vocabulary is written once and in one order. The order of each tuple is the
order of the generated code's enumerations (``codegen``: C enums, F' enums, Python constants),
so it is part of the generated artifacts: append, never reorder.

Vocabularies of the fault response ([FM] "Fault Response Implementation", Figures 11-13):

* :data:`LEVELS`: ``none`` and the three response levels;
* :data:`ROLE_RESPONSES`: the L2 table's role responses (NoSwitch, SendSwitch, RecvSwitch);
* :data:`MODE_RESPONSES`: the L2 table's and L3's mode responses;
* :data:`L1_ACTIONS`: what L1 does to a subsystem ([FM]: HW error -> turn off, SW error ->
  power cycle).

Meanings (``meaning:`` in the spec): what a backend needs to know about an id, declared on the
id instead of recognised by its name, so no backend names a mission's mode, status, channel or
subsystem ([FM]/[CONOPS] give the VISORS names; another mission names them its own way):

* :data:`MODE_MEANINGS` on modes (modes.yaml): the [CONOPS] mission modes the properties, the
  fault responses and the simulation's GNC refer to;
* :data:`TRIGGER_MEANINGS` on on-board triggers (modes.yaml): which trigger a mode response
  fires, and which GNC event ends a Transfer, a campaign or a CAM;
* :data:`STATUS_MEANINGS` on statuses (monitors.yaml): the FSW app status the assert handler
  reads, and the local statuses a member shares in its state of health;
* :data:`CHANNEL_MEANINGS` on channels (monitors.yaml): the channels the telemetry database
  fills from the link, and ``formation_cost`` (the member's centre cost, [AFF] Eq. 13, which
  the fleet simulation writes);
* :data:`SUBSYSTEM_MEANINGS` on subsystems (monitors.yaml ``subsystems``): which subsystem is
  the inter-satellite link;
* :data:`VARIABLE_MEANINGS` on mode variables (modes.yaml ``variables``): which variable holds
  the mode a Transfer heads for.

DECISION (implicit meanings): a mode, on-board trigger or mode variable whose id *is* a meaning
word (a mode ``safe``, a trigger ``cam_complete``) has that meaning without declaring it, so small specs written
before meanings existed keep working; ``visors-logic check`` warns about each one
(:func:`visors_logic.spec.lint.implicit_meanings`) and ``check --strict`` refuses them. Every
other meaning must be declared. The shipped specs declare all of theirs.
"""
from __future__ import annotations

#: "no level", "no action": the value of a field when FR prescribes nothing.
NONE = "none"

#: Response levels, ``none`` first ([FM] Figure 12: L1 subsystem, L2 formation, L3 escape).
LEVELS = (NONE, "L1", "L2", "L3")
#: The three levels without ``none`` (fault_response.yaml ``order`` lists them).
RESPONSE_LEVELS = LEVELS[1:]
#: [FM] Figure 13 role responses (NoSwitch, SendSwitch, RecvSwitch).
ROLE_RESPONSES = ("no_switch", "send_switch", "recv_switch")
#: [FM] Figure 13 mode responses and the L3 response "CAM and switch to Escape".
MODE_RESPONSES = ("no_mode_switch", "revert_to_standby", "switch_to_safe", "escape")
#: What the L2 table may answer (no escape: that is L3's).
L2_MODE_RESPONSES = ("revert_to_standby", "switch_to_safe", "no_mode_switch")
#: What L3 may answer (fault_response.yaml ``l3``).
L3_RESPONSES = ("escape", "switch_to_safe", "no_mode_switch")
#: Mode responses that fire a mode trigger (all but ``no_mode_switch``).
FIRING_MODE_RESPONSES = ("switch_to_safe", "revert_to_standby", "escape")
#: L1 actions, ``none`` first ([FM]: HW error -> turn the subsystem off; SW error -> power cycle).
L1_ACTIONS = (NONE, "turn_off", "power_cycle")

#: The regime trigger every executed fault response fires (regimes.yaml ``trigger``); its
#: source regime is the autonomous nominal one ([FM] Figure 9: a fault takes the formation from
#: autonomous nominal to autonomous off-nominal).
FAULT_RESPONSE_TRIGGER = "fault_response"

#: What entering a regime may reset besides a mode variable (regimes.yaml ``reset_on_entry``).
REGIME_RESETS = ("power_cycle_counters", "episode_priority")

#: Mode meanings ([CONOPS] Mission Modes, Figure 7; [FM] Figure 8).
MODE_MEANINGS = ("standby", "transfer", "science", "safe", "escape")
#: Trigger meanings: the three firing mode responses, then the GNC events ([CONOPS]: the
#: Transfer's target orbit is reached; the commanded Science orbits are done; the CAM is done).
GNC_EVENTS = ("orbit_reached", "campaign_complete", "cam_complete")
TRIGGER_MEANINGS = FIRING_MODE_RESPONSES + GNC_EVENTS
#: Status meanings: ``app`` the local FSW app ([FM] Table 4 "FSW App Running (Local)", read by
#: the assert handler); ``planning`` / ``execution`` the local maneuver planning / execution
#: statuses a member sends in its state of health ([FM] Figure 10, principle 1).
STATUS_MEANINGS = ("app", "planning", "execution")
#: Channel meanings: what the telemetry database writes from the link ([FM] Table 3 "time since
#: last remote message"; the remote's shutdown notice; the remote's shared planning/execution),
#: and ``formation_cost``: the member's virtual-centre cost of [AFF] Eq. 13 (m^2), written by the
#: fleet simulation (visors_logic/fleet/logic.py; [AFF] Section III.C: "detectable by
#: evaluating the center state cost in Eq. 13").
CHANNEL_MEANINGS = ("since_remote", "remote_shutdown", "remote_planning", "remote_execution", "formation_cost")
#: Subsystem meanings: ``link`` is the inter-satellite link (no state of health goes out while
#: it is off).
SUBSYSTEM_MEANINGS = ("link",)
#: Mode-variable meanings: ``transfer_target`` is the enum variable naming the mode a Transfer
#: heads for ([CONOPS]: Transfer goes to Science, or back to Standby); its values are mode ids.
VARIABLE_MEANINGS = ("transfer_target",)

#: The meanings an id may have implicitly (its id is the meaning word), by kind.
IMPLICIT = {"mode": MODE_MEANINGS, "trigger": GNC_EVENTS, "variable": VARIABLE_MEANINGS}
