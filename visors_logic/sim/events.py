"""Event stepping: skip the seconds in which nothing can change an agent's state.

The engine ticks both agents at 1 Hz. Most seconds of a long run are *quiet*: both agents are at
a fixed point of their step (same state before and after, nothing logged, no FR decision, only
the periodic state-of-health message out, with the same content as the previous ones), their
telemetry will not change, no FD persistence timer is running, and the only traffic on the ISL
is those state-of-health messages. The payload step (runtime.step.Runtime.step) is a pure
function of (state, inputs) with no clock, so while the inputs stay the same every further tick
repeats the last one: the only things that move are counters (message sequence numbers, FD
persistence run lengths of conditions already held, the link's statistics) and the time of the
last remote message. EventStepper checks these conditions after each normal tick, finds the next
second at which anything *can* happen -- a fault or ground command, a bus event, an ISL outage
boundary, a navigation measurement, a GNC-046 evaluation, a GNC event check, a guidance re-plan or
burn, a telemetry value or an FD condition changing (found by bisection: the time-dependent
channels are monotonic between events) -- and fast-forwards to the second before it, updating
those counters exactly as the skipped ticks would have. The engine then ticks normally again.

Tick only when something can change an agent: a second at which only the simulation's own GNC
has work (a burn or a re-plan, a navigation slot with a GNC-046 evaluation or a GNC event check)
is a *GNC-only* second: the agents' (quiet) tick of that second is fast-forwarded like the others
and only the GNC part of the engine's step runs. The navigation measurements and the 60 s
orbit_reached checks of a Transfer are flown inside the skip itself (_fly_slots); a check that
succeeds queues its event and ends the skip, so the agents tick the next second. So are the
GNC-046 evaluations while no risk is predicted: one that finds none again leaves the agents'
gnc_time_to_risk_s where it was; one that finds a risk is undone, and its slot is a GNC-only
second as before. A 24 h nominal
campaign ticks the agents 28 times (the 1 Hz reference: 172,802; benchmarks/bench_sim.py).
A link with random misbehaviour (loss, duplicates, reordering) draws from the simulation's
random stream for every message: its skips fly the link second by second (the agents' quiet
ticks are still not run, _fast_forward_random).

Exactness is tested against the 1 Hz run (Simulation(..., event_stepping=False)) on every
scenario: same decisions and events at the same seconds, same timelines, burns, link statistics
and trajectories (tests/sim/test_events.py).
"""
from __future__ import annotations

import copy
import math
from dataclasses import fields, replace
from typing import Any

import numpy as np

from ..runtime.messages import StateOfHealth
from . import gnc as G
from . import kalman_jit

NAV_SLOT_S = 10.0


def slot_at_or_after(x: float, next_nav: float) -> float:
    """The first 10 s navigation slot at or after x on the grid through next_nav (the compiled
    skip, _kalman_kernel._fly, steps the same grid by the same formula)."""
    return next_nav + NAV_SLOT_S * math.ceil((x - next_nav) / NAV_SLOT_S - 1e-12)


_SOH_FIELDS = tuple(f.name for f in fields(StateOfHealth))


def _with_seq(message, seq: int):
    """``dataclasses.replace(message, seq=seq)``; a state of health (every message a quiet skip
    repeats) built from its field list, read once, without replace's per-call introspection."""
    if type(message) is StateOfHealth:
        values: list[Any] = [seq if f == "seq" else getattr(message, f) for f in _SOH_FIELDS]
        return StateOfHealth(*values)
    return replace(message, seq=seq)


def _soh_key(message) -> tuple:
    if type(message) is not StateOfHealth:
        return ("other", id(message))
    return (message.sender, message.maneuver_planning_ok, message.maneuver_execution_ok, message.role,
            message.mode, message.regime, message.epoch)


class EventStepper:
    def __init__(self, sim):
        self.sim = sim
        self.quiet = {m: 0 for m in sim.members}
        self.key = {m: None for m in sim.members}
        self.last_msg = {m: None for m in sim.members}
        self.skipped = 0
        self._readers: dict[str, list[tuple[int, int]]] | None = None
        self._timer: dict[str, bool] = {}

    # ------------------------------------------------------------------ the quiet test
    def _fixed_point(self, ms, before, out) -> bool:
        st = ms.agent.state
        d = out.decision
        return (before == st and not out.log and (d is None or (d.level is None and not d.gated))
                and len(out.messages) <= 1 and all(type(m) is StateOfHealth for m in out.messages)
                and not ms.events and (not ms.pending_bus or ms.pending_bus[0][0] > 0))

    def _sends(self, ms) -> bool:
        a = ms.agent
        return a.state.app_running and a._isl_on()

    def quiet_until(self, step: int, before: dict | None, outs: dict | None, next_nav: float,
                    t_sched: float) -> tuple[int, int]:
        """(t_next, agent_limit): the next second the engine must process and the last second
        through which both agents are known to stay quiet (< step + 1: none, and t_next = step + 1
        is ticked). t_next <= agent_limit makes t_next a *GNC-only* second: only the simulation's
        own duties (a burn, a re-plan, a navigation slot, GNC-046) fall due there, the agents'
        ticks through it are quiet and are fast-forwarded instead of run. ``outs is None``: the
        agents were not ticked at ``step`` (it was GNC-only or fast-forwarded)."""
        sim = self.sim
        none = (step + 1, step)
        if outs is None:
            for m in self.quiet:
                self.quiet[m] += 1
        else:
            self._timer = {}  # the FD persistence runs moved: _prepare_inputs looks again
            assert before is not None
            for m, ms in sim.members.items():
                out = outs[m]
                key = _soh_key(out.messages[0]) if out.messages else None
                if self._fixed_point(ms, before[m], out):
                    self.quiet[m] = self.quiet[m] + 1 if key == self.key[m] else 1
                else:
                    self.quiet[m] = 0
                self.key[m] = key
                self.last_msg[m] = out.messages[0] if out.messages else None
        link = sim.link
        if any(q < link.delay + 1 for q in self.quiet.values()):
            return none
        t = float(step)
        agent_b = [t_sched]
        for a, b in link.outages:
            for x in (a, b):
                if x > t:
                    agent_b.append(x)
        sim_b = []
        keep = not link.allowed.drop and link.allowed.delay
        for m, ms in sim.members.items():
            if ms.events:
                return none  # GNC events for the agents' next tick
            other = next(o for o in sim.members.values() if o is not ms)
            q = link.queues[other.id]
            if any(type(x) is not StateOfHealth or _soh_key(x) != self.key[m] for _, x in q):
                return none
            blocked = not sim._radio_ok(ms) or not sim._radio_ok(other) or link.out(t)
            if keep and blocked and (self._sends(ms) or q):
                return none
            if ms.pending_bus:
                agent_b.append(ms.pending_bus[0][0])
            if "fsw_assert" in ms.faults:
                return none
            gd = ms.guidance
            if sim.rt.maneuvering(ms.agent.state):
                if "planner_fail" not in ms.faults:
                    sim_b.append(gd.next_cycle)
                if gd.plan:
                    sim_b.append(gd.plan[0].t)
            elif gd.plan or gd.context:
                return none
            sim_b.append(self._next_slot_due(ms, t, next_nav))

        def second(b: float) -> int:
            return int(max(t + 1.0, math.ceil(b - 1e-9)))

        agent_next = min(second(b) for b in agent_b if b < math.inf)
        sim_next = min((second(b) for b in sim_b if b < math.inf), default=agent_next)
        limit = agent_next - 1
        if limit < step + 1:
            return none
        hi = sim_next if sim_next <= limit else limit
        # the time-dependent inputs (telemetry channels, the time since the last remote message)
        # are monotonic between events: if they are unchanged at the last second to skip they are
        # unchanged all along; otherwise bisect for the last second at which they are
        self._prepare_inputs()
        if not self._inputs_unchanged(step + 1):
            return none
        if self._inputs_unchanged(hi):
            return min(sim_next, agent_next), hi
        lo = step + 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if self._inputs_unchanged(mid):
                lo = mid
            else:
                hi = mid
        return min(sim_next, lo + 1), lo

    def _next_slot_due(self, ms, t: float, next_nav: float) -> float:
        """First 10 s navigation/GNC slot after t at which this member has anything to do other
        than a navigation measurement (those are flown inside the skip, see fast_forward)."""
        sim = self.sim

        def slot(x: float) -> float:
            return slot_at_or_after(max(x, t + 1e-9, next_nav), next_nav)

        due = [math.inf]
        nav = ms.nav
        st = ms.agent.state
        if st.app_running:
            r = ms.risk
            if not self._risk_flies(ms):
                # (an evaluation that may change what the agents read: a GNC-only second)
                if r.stale or r.regrown(nav):
                    due.append(slot(t))
                else:
                    due.append(slot(r.t_eval + r.c.period_s))
            mode = sim.mode_meaning(st)
            if mode == "science":
                if ms.science_since is None:
                    due.append(slot(t))
                elif not ms.campaign_sent:
                    due.append(slot(ms.science_since + sim.gcfg.science_orbits * sim.period))
            elif ms.science_since is not None:
                due.append(slot(t))
            if mode == "transfer":
                target = sim.target_meaning(st)
                if ms.transfer_ctx != ("transfer", target):
                    due.append(slot(t))
                # (the 60 s orbit_reached checks are flown inside the skip, _fly_slots; with a
                # plan under way they wait for its burns or re-plan, bounds of the skip already)
            elif ms.transfer_ctx != ():
                due.append(slot(t))
        return min(due)

    def _risk_flies(self, ms) -> bool:
        """Whether this member's next GNC-046 evaluations (periodic, or sigma regrown) are flown
        inside a skip (_slot) instead of ending it: the built-in telemetry, a cached "no risk
        within the horizon", not stale (after a manoeuvre). An evaluation that finds no risk
        again leaves the gnc_time_to_risk_s channel where it was (NO_RISK_S), which is all the
        agents read of it; one that finds a risk is undone, and the slot becomes a GNC-only
        second as before (_evaluate_in_skip)."""
        r = ms.risk
        return r.result is None and not r.stale and self._builtin_telemetry

    @property
    def _builtin_telemetry(self) -> bool:
        from .engine import Simulation
        return self.sim.telemetry is Simulation.fault_telemetry

    def _evaluate_in_skip(self, ms, s: float) -> bool:
        """The member's GNC-046 evaluation at slot s inside a skip (the engine's own call; the
        member's risk flies), kept if it found no risk again; else undone (False: s must be a GNC-only second,
        where the engine evaluates again, on the same filter state: a prediction to s the
        evaluation made stays, and the engine's finds nothing left to predict)."""
        r = ms.risk
        before = (r.t_eval, r.sigma_eval, r.result, r.evaluations, r.stale)
        self.sim._evaluate_risk(ms, s)
        if r.result is None:
            return True
        r.t_eval, r.sigma_eval, r.result, r.evaluations, r.stale = before
        return False

    def _receives(self, ms, s: float) -> bool:
        """Whether the member gets the remote's state of health every second of a skip that
        contains second s (outage boundaries end skips, so the link state is that of s)."""
        sim = self.sim
        other = next(o for o in sim.members.values() if o is not ms)
        return self._sends(other) and sim._radio_ok(other) and sim._radio_ok(ms) and not sim.link.out(float(s))

    def _last_remote_time(self, ms, s: int) -> float:
        if self._receives(ms, float(s)):
            return float(s)
        return ms.agent.db.last_remote_time

    def _prepare_inputs(self) -> None:
        """Per member, before the _inputs_unchanged probes of one quiet_until: whether an FD
        persistence timer is running (then nothing may be skipped) and, per telemetry channel,
        the conditions that read it (only those can change when the channel does)."""
        sim = self.sim
        if self._readers is None:
            from ..spec import expr as E
            readers: dict[str, list[tuple[int, int]]] = {}
            for i, mon in enumerate(sim.spec.monitors):
                for j, c in enumerate(mon.conditions):
                    for name in ({c.channel} if c.channel else E.names(c.expr)):
                        readers.setdefault(name, []).append((i, j))
            self._readers = readers
        if self._timer:
            return  # unchanged since the last real tick (a skip never starts with a timer running)
        for m, ms in sim.members.items():
            fd = ms.agent.fd
            self._timer[m] = ms.agent.state.app_running and fd.timer_running()

    def _inputs_unchanged(self, s: int) -> bool:
        """At second s (with the telemetry the sim will write then), every FD condition is as true
        as it is now, and those true are already held past their persistence. Telemetry may move
        (a countdown, an age) as long as no condition changes: the FD statuses, and so the
        agent's step, stay the same; fast_forward writes the values of the last second. Only
        the conditions that read a channel whose value differs at s are evaluated."""
        sim = self.sim
        readers = self._readers
        assert readers is not None
        for m, ms in sim.members.items():
            agent = ms.agent
            if not agent.state.app_running:
                continue
            if self._timer[m]:
                return False  # a persistence timer is running
            values = agent.db.values
            new = sim._telemetry_values(ms, float(s))
            if "time_since_remote_msg_s" in values:
                new["time_since_remote_msg_s"] = max(0.0, s - self._last_remote_time(ms, s))
            changed = [k for k, v in new.items() if values.get(k, v) != v]
            if not changed:
                continue
            env = dict(values)
            env.update(new)
            env.update(agent.statuses)
            fd = agent.fd
            for k in changed:
                for i, j in readers.get(k, ()):
                    fn = fd._monitors[i][3][j][0]
                    if bool(fn(env)) != (fd._runs[i][j] > 0):
                        return False
        return True

    # ------------------------------------------------------------------ the skip
    def _transfer_checks(self, ms) -> bool:
        """Whether this member's GNC checks orbit_reached on the 60 s slots (gnc_events): in
        Transfer, context noted, not yet reached, no plan under way."""
        sim = self.sim
        st = ms.agent.state
        return (st.app_running and sim.mode_meaning(st) == "transfer" and not ms.reached_sent
                and not ms.guidance.plan and ms.transfer_ctx == ("transfer", sim.target_meaning(st)))

    def _fly_slots(self, step: int, t_end: int, next_nav: float) -> tuple[int, str, list]:
        """Fly the 10 s navigation/GNC slots in (step, t_end] that only the GNC sees.

        A measurement changes only its member's filter (own random stream), which the agents
        never read; an orbit_reached check of a Transfer (every 60 s) only reads that filter and
        only speaks to the agents when it succeeds. Both are flown here, in the engine's order
        (per member: measurement, GNC-046 due?, GNC events); so are GNC-046's evaluations that
        find no risk again (_risk_flies). Outcomes: "done" (all slots through t_end flown); "gnc"
        at slot s: a GNC-046 evaluation is due there that may change the agents' telemetry (a
        risk found, or expected: sigma grown past regrow_factor after a risk): s becomes a
        GNC-only second of the engine (its measurements are then no longer due: t_meas = s);
        "tick" at slot s: a check succeeded, the event is queued and the agents tick at s + 1.
        Returns (slot reached, outcome, [(time, sigma of each member)] after each slot that
        changed a filter) for the records.
        """
        from .engine import NAV_LINK_TIMEOUT_S
        sim = self.sim
        members = list(sim.members.values())
        changes: list = []
        receives = {ms.id: self._receives(ms, float(step + 1)) for ms in members}
        checking = [ms for ms in members if self._transfer_checks(ms)]

        s = slot_at_or_after(step + 1, next_nav) if next_nav <= step else next_nav
        revisit = math.inf  # a check moved a filter without a measurement: look at GNC-046 next slot
        # the GNC-046 evaluations flown inside the skip (_risk_flies; the others bound it): due by
        # the clock, or by sigma regrown -- now, or after a slot that changes the filter (the
        # slots with a measurement are visited anyway, those with a check moving it revisited)
        flying = [ms for ms in members if ms.agent.state.app_running and self._risk_flies(ms)]
        if any(ms.risk.regrown(ms.nav) for ms in flying):
            revisit = s
        risks = [ms.risk for ms in flying]
        # (faults, receptions and the link stay as they are through a skip)
        measuring = [(ms, ms.nav, receives[ms.id]) for ms in members if "nav_diverged" not in ms.faults]
        fly = self._batch(receives, checking)
        while s <= t_end:
            if fly is not None and revisit == math.inf:
                # the measurement-only slots compiled (_fly_batch); a slot left pending is measured
                # and its GNC-046 and GNC duties are done here
                s, pending = self._fly_batch(fly, s, t_end, next_nav, changes)
                if pending:
                    outcome, moved = self._slot(s, {ms.id: float(s) for ms in members}, checking, changes,
                                                measured=True)
                    revisit = s + NAV_SLOT_S if moved else math.inf
                    if outcome:
                        return int(s), outcome, changes
                    s += NAV_SLOT_S
                    continue
                if s > t_end:
                    break
            soonest = revisit
            for ms, nav, rx in measuring:
                due_at = nav.t_meas + nav.meas_period_s
                if due_at < soonest and (rx or due_at - ms.last_rx <= NAV_LINK_TIMEOUT_S):
                    soonest = due_at
            for r in risks:
                due_at = r.t_eval + r.c.period_s
                if due_at < soonest:
                    soonest = due_at
            if checking:
                soonest = min(soonest, 60.0 * math.ceil((s - 1e-9) / 60.0))
            if soonest == math.inf:
                break
            if soonest > s:
                s = slot_at_or_after(soonest, next_nav)
                continue
            outcome, moved = self._slot(s, {ms.id: float(s) if receives[ms.id] else ms.last_rx for ms in members},
                                        checking, changes)
            revisit = s + NAV_SLOT_S if moved else math.inf
            if outcome:
                return int(s), outcome, changes
            s += NAV_SLOT_S
        return t_end, "done", changes

    def _batch(self, receives: dict, checking: list):
        """(the members in record order, their Transfer checks), if a skip's measurement-only
        slots may be flown by the compiled batch (kalman_jit.flyer; _fly_batch): the compiled
        filter, the ROE plant on a chief that does not decay, every member receiving, none with
        a diverged navigation, all filters built-in ones of one configuration; else None. The
        checks: (whether checking, target ROE, tolerance) per member, as _gnc_events' (the
        members in ``checking`` have no plan)."""
        from .plant import RoePlant
        sim = self.sim
        if not G._JIT or kalman_jit.flyer() is None or type(sim.plant) is not RoePlant:
            return None
        if sim.plant.model.chief_a_rate_m_s:
            return None
        order = [sim.members[m] for m in sim.ids]
        first = order[0].nav
        for ms in order:
            n = ms.nav
            if (type(n) is not G.Navigation or not receives[ms.id] or "nav_diverged" in ms.faults
                    or (n.c is not first.c and n.c != first.c) or n.a != first.a or n.model is None):
                return None
        chk = np.array([any(ms is c for c in checking) for ms in order], dtype=np.bool_)
        targets = np.zeros((len(order), 6))
        tol = np.zeros(len(order))
        for f, ms in enumerate(order):
            if chk[f]:
                target = sim.target_meaning(ms.agent.state)
                targets[f] = sim.targets[target]
                tol[f] = ms.guidance.tolerance(target)
        return order, (chk, targets, tol, float(sim.a), G.ALONG_TRACK_TOLERANCE_FACTOR)

    def _fly_batch(self, batch: tuple, s: float, t_end: float, next_nav: float, changes: list) -> tuple[float, bool]:
        """Fly the measurement-only slots from slot s on in one compiled call (kalman_jit.flyer:
        the same truth, models, updates, draws and GNC-046 regrown test as _slot's), stopping
        before the first GNC-046 evaluation due by the clock, at t_end, or at a slot whose
        regrown test the bound does not settle (measured, then returned pending: its duties are
        _slot's). Appends the committed slots' sigma records to ``changes``; returns (the slot to
        go on from, pending)."""
        sim = self.sim
        order, checks = batch
        bound = math.inf
        limits = np.full(len(order), math.inf)
        for f, ms in enumerate(order):
            if ms.agent.state.app_running:
                r = ms.risk
                if r.stale:
                    return s, False
                bound = min(bound, r.t_eval + r.c.period_s)
                limits[f] = r.c.regrow_factor * r.sigma_eval
        navs = [ms.nav for ms in order]
        first = navs[0]
        period = first.meas_period_s
        horizon = min(bound, t_end + NAV_SLOT_S)
        kmax = max(1, min(64, int((horizon - s) / NAV_SLOT_S) + 1))
        # each filter's draws up to the bound: its own schedule (a measurement at the first slot
        # at or after each due time; _fly visits every one), drawn here from its generator
        avail = np.zeros(len(navs), dtype=np.int64)
        for f, n in enumerate(navs):
            due = n.t_meas + period
            u = s if due <= s else slot_at_or_after(due, next_nav)
            while u < bound and u <= t_end and avail[f] < kmax:
                avail[f] += 1
                u = slot_at_or_after(u + period, next_nav)
        noise = np.zeros((len(navs), max(1, int(avail.max())), 6))
        for f, n in enumerate(navs):
            need = int(avail[f])
            if need:
                ahead = n.ahead  # (the stream's draws in order: those taken before first)
                have = 0 if ahead is None else min(need, ahead.shape[0])
                if have:
                    noise[f, :have] = ahead[:have]
                    n.ahead = ahead[have:] if ahead.shape[0] > have else None
                if need > have:
                    noise[f, have:need] = n.rng.standard_normal((need - have, 6))
        used = np.zeros(len(navs), dtype=np.int64)
        t0, seg, x0 = sim.plant.segments[-1]
        m0 = np.stack([n.model.kernel_params for n in navs])
        tf = np.array([n.t for n in navs])
        tm = np.array([n.t_meas for n in navs])
        p = np.stack([n.P for n in navs])
        x = np.stack([n.x for n in navs])
        q = np.stack([n.Q for n in navs])
        bnd = np.array([n._bound if n._bound_of is n.P else math.nan for n in navs])  # (nan: _fly's)
        out_s = np.empty(kmax)
        out_p = np.empty((len(navs), kmax, 6, 6))
        out_upd = np.zeros((len(navs), kmax), dtype=np.bool_)
        chk, targets, tol, a_m, along = checks
        sc = np.array([float(t0), float(s), float(t_end), float(bound), float(next_nav), NAV_SLOT_S, float(period),
                       float(first.a), a_m, along])
        k, pending, s_next = kalman_jit.flyer()(seg.fly_params, x0, sc, m0, tf, tm, p, x, q, first._r_sd, limits,
                                                bnd, noise, avail, used, out_s, out_p, out_upd, chk, targets, tol)
        for f, n in enumerate(navs):
            if used[f] < avail[f]:  # the draws not used: the filter's next ones
                rest = noise[f, used[f]:avail[f]]
                n.ahead = rest if n.ahead is None else np.concatenate([rest, n.ahead])
        if k == 0:
            return float(s_next), False
        tokens = [tok() for tok in sim._sigma_tokens]
        for j in range(k):
            for f in range(len(navs)):
                if out_upd[f, j]:
                    tokens[f] = out_p[f, j]
            changes.append((float(out_s[j]), *tokens))
        for f, n in enumerate(navs):
            n.degraded = False
            done = np.flatnonzero(out_upd[f, :k])
            if done.size:
                n.P = n._bound_of = out_p[f, done[-1]]
                n._bound = float(bnd[f])
                n.x = x[f].copy()
                n.t = n.t_meas = float(tm[f])
                n.model = sim.plant.model_at(n.t)
                n.updates += int(done.size)
        return float(s_next), bool(pending)

    def _slot(self, s: float, last_rx: dict, checking: list, changes: list,
              measured: bool = False) -> tuple[str, bool]:
        """The GNC duties of navigation slot s inside a skip, in the engine's order (per member:
        measurement, GNC-046 evaluation if due and it flies, GNC events): ("gnc" | "tick" | "",
        whether an evaluation or a check moved a filter without a measurement). ``last_rx``: each
        member's last reception at s. ``measured``: the slot's measurements were made already
        (_fly_batch)."""
        from .engine import NAV_LINK_TIMEOUT_S
        sim = self.sim
        members = list(sim.members.values())
        moved = False
        if measured:
            did = True
        else:
            due = [ms.nav for ms in members if ms.nav.measurement_due(
                float(s), "nav_diverged" in ms.faults or s - last_rx[ms.id] > NAV_LINK_TIMEOUT_S)]
            if due:
                G.measure(due, float(s), sim.plant.mean_roe(float(s)), sim.plant.model_at(float(s)))
            did = bool(due)
        for ms in members:
            if ms.agent.state.app_running and ms.risk.due_for(float(s), ms.nav):
                if not self._risk_flies(ms):
                    if did:
                        changes.append((float(s), *(tok() for tok in sim._sigma_tokens)))
                    return "gnc", False
                m = ms.nav.t < s  # (the evaluation predicts the filter to s)
                did, moved = did or m, moved or m
                if not self._evaluate_in_skip(ms, float(s)):
                    return "gnc", False  # (the records stop before s: its changes are the engine's)
        fired = False
        if s % 60.0 == 0.0:
            for ms in checking:
                m = ms.nav.t < s
                sim._gnc_events(ms, float(s), sim._events)
                did, moved = did or m, moved or m
                fired = fired or bool(ms.events)
        if did:
            changes.append((float(s), *(tok() for tok in sim._sigma_tokens)))
        return ("tick" if fired else ""), moved

    @staticmethod
    def _news(ms, q, t: float) -> bool:
        """Whether the messages the member receives at t change its telemetry database (a lossy
        link may bring a state of health with new content only now): the runtime's own receive
        on a copy, compared channel by channel (the time since the last message aside)."""
        db = ms.agent.db
        probe = copy.copy(db)
        probe.values = dict(db.values)
        for due, message in q:
            if due > t:
                break
            probe.receive(message, t)
        return any(v != db.values.get(k) for k, v in probe.values.items() if k != "time_since_remote_msg_s")

    def _fast_forward_random(self, step: int, t_end: int, next_nav: float) -> tuple[int, str, list]:
        """The skip over a link with random misbehaviour (loss, duplicates, reordering): its
        draws come from the simulation's random stream in sending order, so it is flown second by
        second exactly as the 1 Hz loop does it (receptions, then the state-of-health sends of the
        quiet agents), without the ticks. What the link does decides the time since the last
        remote message: the FD conditions that read it are re-evaluated every second, and the
        skip stops before a second at which one would change (the engine ticks it). The 10 s
        slots are flown on the way (_slot). Returns (second reached, outcome, sigma changes) as
        _fly_slots; "stop": tick reached + 1."""
        sim = self.sim
        link = sim.link
        members = list(sim.members.values())
        changes: list = []
        checking = [ms for ms in members if self._transfer_checks(ms)]
        since = "time_since_remote_msg_s"
        readers = (self._readers or {}).get(since, ())
        if any(sim.spec.monitors[i].conditions[j].channel != since for i, j in readers):
            self._counters(step, step)
            return step, "stop", changes  # a condition mixing it with other channels: tick
        probes = {}
        for ms in members:
            agent = ms.agent
            if agent.state.app_running and since in agent.db.values:
                env = dict(agent.db.values)
                env.update(agent.statuses)
                fd = agent.fd
                conds = [(fd._monitors[i][3][j][0], fd._runs[i][j] > 0) for i, j in readers]
                probes[ms.id] = (env, conds)
        slot = next_nav if next_nav > step else slot_at_or_after(step + 1, next_nav)
        # radio states and outages only change at the skip's bounds: fixed for the whole skip
        out = link.out(float(step + 1))
        radio = {ms.id: sim._radio_ok(ms) for ms in members}
        other = {ms.id: sim.meanings.other(ms.id) for ms in members}
        senders = [ms for ms in members if self._sends(ms)]
        # what the queued states of health say is the same in all of them (quiet_until): once a
        # member got one in this skip, the later ones bring nothing new
        fresh = {ms.id: True for ms in members}
        for s in range(step + 1, t_end + 1):
            t = float(s)
            # would the reception at s change an FD condition on the time since the last message?
            for ms in members:
                if ms.id not in probes:
                    continue
                q = link.queues[ms.id]
                gets = bool(q) and q[0][0] <= t and radio[ms.id] and not out
                last = t if gets else ms.agent.db.last_remote_time
                env, conds = probes[ms.id]
                env[since] = max(0.0, t - last)
                if any(bool(fn(env)) != held for fn, held in conds) or (gets and fresh[ms.id]
                                                                         and self._news(ms, q, t)):
                    self._counters(step, s - 1)
                    return s - 1, "stop", changes
            for ms in members:
                inbox = link.receive(t, ms.id, radio[ms.id])
                if inbox:
                    ms.last_rx = t
                    fresh[ms.id] = False
                    if ms.agent.state.app_running:
                        for message in inbox:
                            ms.agent.db.receive(message, t)
            for ms in senders:
                ms.agent.seq += 1
                message = copy.copy(self.last_msg[ms.id])
                object.__setattr__(message, "seq", ms.agent.seq)  # (a frozen message: a new copy)
                link.send(t, ms.id, other[ms.id], [message], radio[ms.id])
            if t == slot:
                slot += NAV_SLOT_S
                outcome, _ = self._slot(t, {ms.id: ms.last_rx for ms in members}, checking, changes)
                if outcome:
                    self._counters(step, s)
                    return s, outcome, changes
        self._counters(step, t_end)
        return t_end, "done", changes

    def fast_forward(self, step: int, t_end: int, next_nav: float = math.inf,
                     gnc_only: bool = False) -> tuple[int, bool, list]:
        """Apply what the quiet ticks step + 1 .. t_end would have done, flying the navigation
        measurements due meanwhile. ``gnc_only``: t_end is a GNC-only second (quiet_until). The
        measurements may stop earlier at a slot s <= t_end where GNC-046 falls due
        (_measurements): s is then GNC-only (the agents are quiet through t_end). Returns
        (the second reached, whether it is GNC-only, sigma change points)."""
        # a GNC-only second's own slot duties come after its guidance (a burn first), as in
        # the 1 Hz loop: its section 5 flies them
        fly_to = t_end - 1 if gnc_only else t_end
        if not self.sim.link.predictable:
            reached, outcome, changes = self._fast_forward_random(step, fly_to, next_nav)
            if outcome == "done" and gnc_only:
                # the GNC-only second's own link traffic (its slot duties come after its guidance)
                reached, outcome, more = self._fast_forward_random(reached, t_end, math.inf)
                changes += more
                if outcome == "done":
                    return reached, True, changes
            return reached, outcome == "gnc", changes
        reached, outcome, changes = self._fly_slots(step, fly_to, next_nav)
        if outcome == "gnc":
            gnc_only = True
        elif outcome == "tick":
            gnc_only = False
        else:
            reached = t_end
        self._fast_forward(step, reached)
        return reached, gnc_only, changes

    def _fast_forward(self, step: int, t_end: int) -> None:
        sim = self.sim
        link = sim.link
        n = t_end - step
        d = link.delay
        members = list(sim.members.values())
        seq0 = {ms.id: ms.agent.seq for ms in members}
        for ms in members:  # ms sends, other receives
            other = next(o for o in members if o is not ms)
            q = link.queues[other.id]
            sends = self._sends(ms)
            blocked_tx = not sim._radio_ok(ms) or link.out(float(step + 1))
            blocked_rx = not sim._radio_ok(other) or link.out(float(step + 1))
            last = None  # (due, message) of the last delivered message
            while q and q[0][0] <= t_end:
                due, msg = q.popleft()
                if blocked_rx:
                    link.lost[msg.sender] = link.lost.get(msg.sender, 0) + 1
                else:
                    link.delivered[other.id] += 1
                    last = (due, msg)
            if sends:
                template = self.last_msg[ms.id]
                link.sent[ms.id] += n
                if blocked_tx:
                    link.lost[ms.id] += n
                else:
                    # sends at s = step+1 .. t_end, due s + d; those due by t_end are received
                    k_rx = max(0, n - d)
                    if k_rx:
                        if blocked_rx:
                            link.lost[ms.id] += k_rx
                        else:
                            link.delivered[other.id] += k_rx
                            s_last = step + k_rx
                            last = (float(s_last + d), _with_seq(template, seq0[ms.id] + (s_last - step)))
                    for s in range(max(step + 1, t_end - d + 1), t_end + 1):
                        q.append((float(s + d), _with_seq(template, seq0[ms.id] + (s - step))))
                ms.agent.seq += n
            if last is not None:
                other.last_rx = last[0]
                if other.agent.state.app_running:
                    other.agent.db.receive(last[1], last[0])
        self._counters(step, t_end)

    def _counters(self, step: int, t_end: int) -> None:
        """What quiet ticks step + 1 .. t_end leave in the agents besides the link: the telemetry
        of the last one, the FD persistence runs, the time since the last remote message."""
        sim = self.sim
        n = t_end - step
        self.skipped += n
        for ms in sim.members.values():
            agent = ms.agent
            # the telemetry the last skipped tick would have written (unchanged channels: nothing)
            changed = sim._telemetry(ms, float(t_end))
            if changed:
                agent.db.write(changed)
            if not agent.state.app_running:
                continue
            for runs in agent.fd._runs:
                for i, r in enumerate(runs):
                    if r > 0:
                        runs[i] = r + n
            db = agent.db
            if "time_since_remote_msg_s" in db.values:
                db.values["time_since_remote_msg_s"] = max(0.0, t_end - db.last_remote_time)
