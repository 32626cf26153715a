# Formation roles. [FM] "VISORS GNC Requirements and Relative Orbit Design": a chief-deputy
# architecture with only one spacecraft allowed to maneuver at any given time; the chief is
# called "passive" (never maneuvers), the deputy "active". Roles are interchangeable, and the
# relative orbit is NOT designed for both to maneuver at once.
kind: roles
roles:
  - {id: active, maneuvers: true, title: "Active (deputy): maneuvers, controls the relative orbit"}
  - {id: passive, maneuvers: false, title: "Passive (chief): never maneuvers"}
role_switch:
  # DECISION (N members; [FM] principle 5 "This mechanism prevents too many spacecraft
  # maneuvering concurrently when they are not supposed to"): at most one member is active, as
  # on VISORS: the hub-and-reflector orbits are designed for one maneuvering member at a time.
  # With three members the L2 table runs per pair (the local member and one remote, [FM]
  # Figure 6: each member keeps the latest diagnosis of every remote), and a handover is
  # addressed to the remote of that pair only, so it moves the one role from its sender to
  # one receiver.
  # DECISION (what a handover is sent to, with more than two members; principle 5 "Only a
  # currently active spacecraft can delegate its role to a currently passive spacecraft", one
  # role to one spacecraft): addressed, to the remote of the pair the FR call was about.
  # (broadcast: to every remote; two passive members that both judge themselves healthy then
  # both promote - compared by proof in tests/verify/test_n_members.py.)
  handover: addressed
  max_active: 1
  # DECISION (principle 5, [FM] Table 2: only a currently active member delegates its role, and
  # "it demotes itself to passive before promoting the other"): true. The demotion and the
  # sending of the role-switch command happen in the same step, demotion first. (false: the
  # sender sends the command and demotes itself only at the start of its next step; compared by
  # proof in verification/designs/promote_before_demote.)
  demote_before_promote: true
  # DECISION (the papers give no message format; [FM] Figure 6: temporary ISL outages "are
  # almost certain to occur on orbit", so a command may arrive late or twice): epochs: true.
  # Every role-switch command (and shutdown notice that delegates) carries an epoch: the
  # sender's epoch + 1. A receiver accepts it only when the epoch is strictly greater than its
  # own, so a stale, duplicated or reordered command is never accepted. (false: any role
  # message accepted by accept_when promotes, and no epoch changes; compared by proof in
  # verification/designs/no_epochs_duplicating_link and no_epochs_dropping_link.)
  epochs: true
  # DECISION (open question 7, messages in flight when the ground takes back control): every
  # ground role assignment carries an epoch greater than any the members have used (declared as
  # the environment assumption ground.role_epoch_fresh), so commands still in flight are stale.
  epoch_initial: 0
  # DECISION (open question 1, what RecvSwitch means; [FM] Figure 13 and principle 5): a passive
  # member promotes itself ONLY on a received, fresh role-switch command from the active remote
  # (or a shutdown notice that carries the delegation). Its own table row saying recv_switch
  # means "expect it"; promoting on one's own row would make both members active while the
  # remote has not yet demoted. (self_promote: a passive member whose own row says recv_switch
  # also promotes itself when accept_when holds; compared by proof in
  # verification/designs/recv_switch_self_promote.)
  recv_switch: on_command
  # DECISION (accept_when; principles 1 and 3 of [FM] Table 2, [FM] Operating Regimes):
  # a member refuses a handover unless it judges itself healthy (principle 1 and 3: only a
  # healthy member assumes responsibility) and is in an autonomous regime (in the
  # ground-controlled regime only the ground sets roles).
  accept_when: "role == 'passive' and regime != 'ground_controlled' and maneuver_planning_local and maneuver_execution_local"
  # DECISION (open question 7, does a role survive an app restart or reboot): no. The HSA boots
  # passive, in the ground-controlled regime (the ground just commanded FRP, so it is in the
  # loop); the epoch is kept in non-volatile memory so old commands stay stale.
  role_on_boot: passive
  regime_on_boot: ground_controlled
