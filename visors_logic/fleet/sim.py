"""The N-spacecraft closed loop of seed 002: truth, AFF, per-member EIF, centre, controller.

[AFF] Sections II-III: a propagator (here :class:`visors_logic.fleet.crtbp.Propagator`, Eq. 1,
or the free-body dynamics of the paper's 2D study, Section III.C) moves the N bodies under
thrust, constant biases and white noise; every ``aff_period_s`` each member takes its AFF
measurement(s) (Eqs. 6-7), runs its extended information filter (Eqs. 8-12) with the
broadcast thrust of every member, computes its local virtual centre (Eqs. 13-20), and fires
its thrust-limited controller when its local error leaves the ellipsoid
(:mod:`.control`). Architectures (Section III.C, Fig. 7):

* ``switched``: one AFF sensor, the periodic schedule of :mod:`.schedule` (optimised per member
  on the reference geometry, or ``round_robin``);
* ``fixed``: ``sensors`` = n > 1 concurrent sensors, member i sensing i+1..i+n (mod N), so each
  member is sensed by exactly n others;
* ``leader_follower``: member ``leader`` never maneuvers (q = infinity); every follower senses
  the leader only and uses it alone as its centre.

``weighting``: ``identity`` (W_i = I, "unweighted"), ``information`` (W_i = Y_i, "weighted",
Q_i of Eq. 19 with ``q``; diverges in closed loop, see :mod:`.centre`) or
``information_decoupled`` (Y_i without its position-velocity cross terms). With ``fixed``
sensors a member's centre uses the remotes it senses only (Section III.A: unobserved states
carry no information and "may be reduced"). Seconds per simulated hour (3D, CRTBP, 1 s
ticks, shared 2-core machine, ``benchmarks/bench_fleet.py``, results/fleet.json): 6.1 (N = 2),
7.1 (4), 7.8 (8), 21.6 (16); the truth propagation is 65%, 64%, 57% and 22% of it. With every
member's spec Agent in the loop (``spec``, :mod:`.logic`) the CPU time is 1.2, 1.3, 2.1 and 2.0
times the bare loop's.

Errors recorded (the paper's Fig. 7 "RMS position error" is not defined there): ``formation_err``
against the true centralised centre (the best-fit translation of the formation) and
``local_err``, each member's true e_ii from the centre its architecture tells it to hold (for
leader-follower: from the leader). Each controller plans with its authority on its own error
(:func:`.centre.own_authority`, :mod:`.control`).

Faults (item 5 of issue 12): ``no_correction`` (the member stops
maneuvering and broadcasts no maneuver, still transmitting its AFF signal) and
``stuck_thrusters`` (it still plans and broadcasts maneuvers that do not happen).

With ``spec``, each member's Agent also gets its centre cost (Eq. 13, the ``costs`` below) in the
channel the spec declares with ``meaning: formation_cost`` (spec/aff5: the formation-cost safe
mode of [AFF] Section III.C; :mod:`.logic`).

Response (``response``; issue 12 item 5, the half after detection): ``none`` (the default; the
monitor only reports), ``spec`` (with ``spec``: the same exclusion, made when the status the
spec's roles.yaml ``exclusion`` names is lost in observer i's Agent's diagnosis of j; see
:mod:`.logic`) or ``exclude``: when observer i's :class:`.monitor.CorrectionMonitor`
flags remote j (either alarm, after its persistence), i drops j from its virtual centre for
the rest of the run (sticky): j's weight in Eqs. 13-20 is removed (the centre's ``mask``), so
the centre and Eq. 13's cost are over the remaining members, and i's controller authority
(:func:`.centre.own_authority`) is recomputed for the members it now uses. i keeps measuring
j on its schedule: the filter's state still holds j (its estimate is what collision
awareness and the monitor read), the schedule is optimised once on the reference geometry,
and dropping j would change the measurement sequence of the healthy remotes mid-run. An
exclusion that would leave an observer with no remote in its centre is not made.

The simulation is deterministic for a seed; every number is in SI units.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import aff, relative
from .centre import local_centres, own_authority
from .control import EllipsoidController
from .crtbp import DEFAULT_ORDER, Lissajous, Propagator
from .filter import FilterBank
from .monitor import CorrectionMonitor, MonitorConfig
from .schedule import Problem, optimise


@dataclass
class Fault:
    member: int
    at_s: float
    kind: str = "no_correction"  # | stuck_thrusters


@dataclass
class FleetConfig:
    n: int = 8
    dim: int = 2
    dynamics: str = "free"  # | crtbp (dim 3)
    duration_s: float = 3600.0
    tick_s: float = 1.0
    aff_period_s: float = 4.0
    mass_kg: float = 50.0
    thrust_n: float = 1e-3
    bias_range_n: tuple[float, float] = (20e-6, 25e-6)
    noise_n: float = 1e-6
    e_max_m: float = 1.0
    architecture: str = "switched"  # | fixed | leader_follower
    sensors: int = 1
    weighting: str = "identity"  # | information
    q: float = 1.0
    leader: int = 0
    schedule: str = "optimal"  # | round_robin
    schedule_period: int = 0  # 0: N - 1
    schedule_dwell: int = 1
    filter_correlated: bool = False  # the common-w_i coupling in Q (False: the paper's block-diagonal Eq. 4)
    filter_noise_n: float = 20e-6  # design process noise: mean NIS = dim with the 20-25 uN biases (measured 1.92 in 2D)
    range_sigma_m: float = aff.RANGE_SIGMA_M
    angle_sigma_arcsec: float = 1.0
    noiseless: bool = False  # perfect measurements (the filter still needs a small R)
    init_pos_sigma_m: float = 0.1
    init_vel_sigma_m_s: float = 1e-4
    est_pos_sigma_m: float = 0.05
    est_vel_sigma_m_s: float = 1e-4
    formation: np.ndarray | None = None  # (N, dim) reference positions in the centre frame
    formation_radius_m: float = 100.0
    lissajous_m: tuple[float, float] = (1.0e8, 1.0e8)
    crtbp_order: int = DEFAULT_ORDER
    faults: list[Fault] = field(default_factory=list)
    monitor: MonitorConfig = field(default_factory=MonitorConfig)
    response: str = "none"  # | exclude: an observer drops a flagged remote from its centre (sticky) | spec
    # the spec whose runtime Agent every member hosts (an ir.Spec with ``n`` spacecraft; None:
    # no member logic in the loop), see :mod:`.logic`; ``response: spec`` excludes by its diagnoses
    spec: Any = None
    seed: int = 1
    name: str = "fleet"


def layout(n: int, dim: int, radius_m: float, seed: int = 0, min_sep_frac: float = 0.25) -> np.ndarray:
    """A pseudo-random sparse aperture (Fig. 1 right of [AFF]): n points in a disc/ball of
    ``radius_m``, at least ``min_sep_frac`` * radius apart (the paper's advice: no two
    reference states too close relative to the fleet), centred on their mean."""
    rng = np.random.default_rng(seed)
    pts: list[np.ndarray] = []
    sep = min_sep_frac * radius_m
    while len(pts) < n:
        p = rng.uniform(-radius_m, radius_m, size=dim)
        if np.linalg.norm(p) <= radius_m and all(np.linalg.norm(p - q) >= sep for q in pts):
            pts.append(p)
        sep *= 0.999  # never stuck for large n
    out = np.array(pts)
    return out - out.mean(axis=0)


@dataclass
class FleetResult:
    config: FleetConfig
    t: np.ndarray  # epoch times (s)
    formation_err: np.ndarray  # (epochs, N) true |x_j - r_j - c| (c: true centralised centre)
    est_err: np.ndarray  # (epochs, N) RMS position estimation error of member i's filter
    centre_spread: np.ndarray  # (epochs,) max distance between members' local centres (inertial)
    cost: np.ndarray  # (epochs, N) member i's centre cost (Eq. 13)
    fuel_m_s: np.ndarray  # (N,) delta-v spent (sum over axes of |u| dt)
    firings: np.ndarray  # (N,)
    monitor: CorrectionMonitor
    schedules: list[list[int]]
    filter_updates: int
    wall_s: float
    truth_wall_s: float
    # (epochs, N) |true e_ii| (Eq. 15): member i's position error from the centre *it* is told to
    # hold (its own weights and mask, Eq. 17, applied to the true relative states): for W_i = I
    # the same as formation_err; for leader-follower the follower's error from the leader and 0
    # for the leader
    local_err: np.ndarray
    # (epochs,) max_i |local centre i - the true centralised centre| (inertial; the unweighted
    # mean of Ref. 13, which every local centre should equal for W_i = I, [AFF] Section III.A)
    centre_err: np.ndarray
    # (N, N) when observer i excluded member j from its centre (nan: never; response: exclude)
    excluded_at: np.ndarray | None = None
    # (epochs, N) |x_j - r_j - c_h|, c_h the true centralised centre of the members without a
    # fault in ``config.faults`` (the formation the healthy members can keep)
    healthy_err: np.ndarray | None = None
    # the members' spec logic (config.spec): :meth:`.logic.FleetLogic.summary`, and its wall time
    logic: dict | None = None
    logic_wall_s: float = 0.0

    def healthy(self) -> np.ndarray:
        faulty = {f.member for f in self.config.faults}
        return np.array([m not in faulty for m in range(self.config.n)])

    def rms_formation_error(self, settle_s: float = 0.0) -> float:
        keep = self.t >= settle_s
        return float(np.sqrt(np.mean(self.formation_err[keep] ** 2)))

    def rms_local_error(self, settle_s: float = 0.0) -> float:
        """RMS over members and epochs of |true e_ii| (see ``local_err``)."""
        keep = self.t >= settle_s
        return float(np.sqrt(np.mean(self.local_err[keep] ** 2)))

    def summary(self) -> dict:
        c = self.config
        faulty = {f.member for f in c.faults}
        healthy = np.array([m not in faulty for m in range(c.n)])
        return {
            "name": c.name, "n": c.n, "dim": c.dim, "dynamics": c.dynamics,
            "architecture": c.architecture, "weighting": c.weighting, "sensors": c.sensors,
            "duration_s": c.duration_s, "wall_s": round(self.wall_s, 3),
            "rms_formation_error_m": self.rms_formation_error(),
            "rms_local_error_m": self.rms_local_error(),
            "max_formation_error_m": float(self.formation_err.max()),
            "rms_estimation_error_m": float(np.sqrt(np.mean(self.est_err ** 2))),
            "max_centre_spread_m": float(self.centre_spread.max()),
            "mean_fuel_m_s": float(self.fuel_m_s.mean()),
            "fuel_m_s": [float(x) for x in self.fuel_m_s],
            "firings": [int(x) for x in self.firings],
            "faults": [{"member": f.member, "at_s": f.at_s, "kind": f.kind,
                        "first_alarm_s": self.monitor.first_alarm(f.member, healthy)} for f in c.faults],
            "false_alarms": int(sum(1 for j in range(c.n) if healthy[j]
                                    and not math.isnan(self.monitor.first_alarm(j, healthy)))),
            "formation_break_s": _nanmin(self.monitor.break_first[healthy]),
            "filter_updates": self.filter_updates,
            **(self._response_summary(healthy) if c.response != "none" else {}),
            **({"logic": self.logic, "logic_wall_s": round(self.logic_wall_s, 3)} if self.logic is not None else {}),
        }

    def _response_summary(self, healthy: np.ndarray) -> dict:
        ex = self.excluded_at if self.excluded_at is not None else np.full((self.config.n,) * 2, np.nan)
        pairs = [(int(i), int(j)) for i, j in zip(*np.nonzero(~np.isnan(ex)))]
        return {"response": self.config.response,
                "exclusions": [{"observer": i, "member": j, "at_s": float(ex[i, j])} for i, j in pairs],
                "false_exclusions": sum(1 for i, j in pairs if healthy[i] and healthy[j])}


def _nanmin(x: np.ndarray) -> float:
    x = x[~np.isnan(x)]
    return float(x.min()) if len(x) else float("nan")


def _exclude(flags: np.ndarray, t: float, excluded_at: np.ndarray, base_mask: np.ndarray,
             others: np.ndarray) -> bool:
    """Observer i excludes member j at ``t`` where ``flags[i, j]`` (N, N) and j is not excluded
    yet (sticky), unless that would leave i no remote in its centre. True if one was made."""
    rows = np.arange(len(others))[:, None]
    still = np.isnan(excluded_at[rows, others])  # (N, N-1): not yet excluded
    flagged = flags[rows, others] & still
    if not flagged.any():
        return False
    new_mask = base_mask & still & ~flagged
    made = False
    for obs in np.flatnonzero(flagged.any(axis=1)):
        if new_mask[obs].any():  # never exclude an observer's last remote
            excluded_at[obs, others[obs][flagged[obs]]] = t
            made = True
    return made


def _used(excluded_at: np.ndarray, base_mask: np.ndarray, others: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """After exclusions: each observer's centre mask (N, N-1) and its Eq. 13 cost weights."""
    keep = np.isnan(excluded_at[np.arange(len(others))[:, None], others])
    return base_mask & keep, keep.astype(float)


def _schedules(cfg: FleetConfig, refs: np.ndarray, a: np.ndarray, q: np.ndarray, r: np.ndarray) -> list[list[int]]:
    n, dim = cfg.n, cfg.dim
    out: list[list[int]] = []
    for i in range(n):
        others = [j for j in range(n) if j != i]
        if cfg.architecture == "leader_follower":
            out.append([others.index(cfg.leader)] if i != cfg.leader else list(range(n - 1)))
            continue
        if cfg.architecture == "fixed":
            out.append([others.index((i + k) % n) for k in range(1, cfg.sensors + 1)])
            continue
        period = cfg.schedule_period or (n - 1)
        if cfg.schedule == "round_robin":
            out.append([(k // cfg.schedule_dwell) % (n - 1) for k in range(period)])
            continue
        rel = refs[others, :dim] - refs[i, :dim]
        prob = Problem.from_geometry(rel, a, q, r, cfg.weighting, cfg.q)
        out.append(optimise(prob, period, cfg.schedule_dwell, restarts=0, seed=cfg.seed + i).sequence)
    return out


def _one_blas_thread():
    """A context that keeps BLAS single-threaded (threadpoolctl, the ``fleet`` extra), else a
    no-op. The loop's matrices are small (6(N-1) <= 90 square): multi-threaded BLAS only adds
    synchronisation, and on a loaded 2-core machine it made a 90 x 90 filter update 27 times
    slower (22.9 ms against 0.84 ms, benchmarks/bench_fleet.py)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - the extra is not installed
        import contextlib
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def run(cfg: FleetConfig, progress=None) -> FleetResult:
    """Simulate ``cfg``; ``progress(fraction)`` is called now and then."""
    with _one_blas_thread():
        return _run(cfg, progress)


def _run(cfg: FleetConfig, progress=None) -> FleetResult:
    wall0 = time.perf_counter()
    n, dim = cfg.n, cfg.dim
    s = 2 * dim
    if cfg.dynamics == "crtbp" and dim != 3:
        raise ValueError("the CRTBP truth is three-dimensional (dim: 3)")
    rng = np.random.default_rng(cfg.seed)
    refs_p = cfg.formation if cfg.formation is not None else layout(n, dim, cfg.formation_radius_m, cfg.seed)
    refs = np.hstack([refs_p, np.zeros((n, dim))])  # reference states r_jc (velocity zero)
    dist = relative.Disturbances.draw(n, dim, rng, cfg.bias_range_n, cfg.noise_n, cfg.mass_kg)
    accel_max = cfg.thrust_n / cfg.mass_kg
    # truth
    pos = refs_p + rng.normal(0, cfg.init_pos_sigma_m, size=(n, dim))
    vel = rng.normal(0, cfg.init_vel_sigma_m_s, size=(n, dim))
    prop = None
    origin_r = np.zeros(3)
    if cfg.dynamics == "crtbp":
        prop = Propagator(cfg.crtbp_order)
        origin_r, origin_v = Lissajous(*cfg.lissajous_m).state(0.0)
        pos = pos + origin_r
        vel = vel + origin_v
    # filters
    n_remote = n - 1
    a_f, _ = relative.stacked(n_remote, dim, cfg.aff_period_s)
    q_f = relative.process_cov(n_remote, dim, cfg.aff_period_s, cfg.tick_s, cfg.filter_noise_n / cfg.mass_kg,
                               cfg.filter_correlated)
    angle = cfg.angle_sigma_arcsec * aff.ARCSEC
    r_meas = np.zeros((dim, dim)) if cfg.noiseless else aff.noise_cov(dim, cfg.range_sigma_m, angle)
    r_filt = aff.noise_cov(dim, 1e-6, 1e-3 * aff.ARCSEC) if cfg.noiseless else r_meas
    p0 = np.kron(np.eye(n_remote), np.diag([cfg.est_pos_sigma_m**2] * dim + [cfg.est_vel_sigma_m_s**2] * dim))
    truth_state = np.hstack([pos, vel])
    others_of = [np.array([j for j in range(n) if j != i]) for i in range(n)]
    others = np.array(others_of)  # (N, N-1)
    x0 = np.stack([relative.relative_stack(truth_state, i) for i in range(n)])
    x0 = x0 + rng.multivariate_normal(np.zeros(x0.shape[1]), p0, size=n)
    bank = FilterBank(a_f, q_f, r_filt, dim, x0, p0)
    schedules = _schedules(cfg, refs, a_f, q_f, r_filt)
    q_of = np.full(n, float(cfg.q))
    mask: np.ndarray | None = None
    if cfg.architecture == "leader_follower":
        q_of[:] = 0.0
        q_of[cfg.leader] = math.inf
        mask = others == cfg.leader
    if cfg.architecture == "fixed":
        # [AFF] Section III.A: unobserved spacecraft carry no information; the centre (and the
        # filter's order) "may be reduced to eliminate the states corresponding to the
        # unobserved": with W_i = I they would otherwise enter with full weight.
        mask = np.zeros((n, n_remote), dtype=bool)
        for i, sq in enumerate(schedules):
            mask[i, sq] = True
    r_local = refs
    r_remote = refs[others]  # (N, N-1, s)
    rows = np.arange(n)
    sched = [np.asarray(sq) for sq in schedules]
    n_used = np.full(n, n_remote) if mask is None else mask.sum(axis=1)
    ctrl = EllipsoidController(n, dim, accel_max, np.full(dim, cfg.e_max_m),
                               own_authority(cfg.weighting, q_of, n_used, n_remote))
    mon = CorrectionMonitor(n, dim, np.full(dim, cfg.e_max_m), cfg.monitor)
    faults = sorted(cfg.faults, key=lambda f: f.at_s)
    stuck = np.zeros(n, dtype=bool)
    ticks_per_aff = max(1, round(cfg.aff_period_s / cfg.tick_s))
    total_ticks = int(round(cfg.duration_s / cfg.tick_s))
    hist = np.zeros((ticks_per_aff, n, dim))
    fuel = np.zeros(n)
    rec_t, rec_err, rec_est, rec_spread, rec_cost = [], [], [], [], []
    rec_loc, rec_cerr, rec_herr = [], [], []
    exclude = cfg.response == "exclude"
    if cfg.response not in ("none", "exclude", "spec"):
        raise ValueError(f"unknown response {cfg.response!r} (none | exclude | spec)")
    logic = None
    fd_period = 1.0
    fd_next = 1  # the next Agent tick is at fd_next * fd_period
    if cfg.spec is not None:
        from .logic import FleetLogic
        fd_period = float(cfg.spec.fd_period_s)
        logic = FleetLogic(cfg.spec, n)
        logic.bring_up(0.0)
        ok_before = np.ones((n, n), dtype=bool)
        cost_before = np.zeros(n)
    elif cfg.response == "spec":
        raise ValueError("response: spec needs a spec (FleetConfig.spec)")
    by_spec = cfg.response == "spec"
    centre_cost_over_used = exclude or by_spec
    logic_wall = 0.0
    excluded_at = np.full((n, n), np.nan)  # observer i excluded member j at (nan: not)
    base_mask = np.ones((n, n_remote), dtype=bool) if mask is None else mask.copy()
    use = np.ones((n, n_remote))  # the remotes in each member's Eq. 13 cost
    healthy = np.array([m not in {f.member for f in cfg.faults} for m in range(n)])
    updates = 0
    truth_wall = 0.0
    epoch = 0
    for k in range(total_ticks + 1):
        t = k * cfg.tick_s
        if logic is not None:
            # every member's Agent at each FD time of the tick that ended at t, after its AFF
            # epoch (if one ended at t): FD on the correction monitor's verdicts, FR, roles
            # (.logic). An FD time inside the tick reads the verdicts that held during it.
            tl = time.perf_counter()
            ok_now = ~(mon.div_alarm | mon.nis_alarm)
            cost_now = mon.cost.copy()
            while fd_next * fd_period <= t + 1e-9:
                t_fd = fd_next * fd_period
                at_end = t_fd > t - 1e-9
                logic.tick(t_fd, ok_now if at_end else ok_before, cost_now if at_end else cost_before)
                fd_next += 1
                if by_spec and _exclude(logic.lost, t_fd, excluded_at, base_mask, others):
                    mask, use = _used(excluded_at, base_mask, others)
                    ctrl.authority = own_authority(cfg.weighting, q_of, mask.sum(axis=1), n_remote)
            ok_before, cost_before = ok_now, cost_now
            logic_wall += time.perf_counter() - tl
        if k == total_ticks:
            break
        while faults and faults[0].at_s <= t:
            f = faults.pop(0)
            if f.kind == "no_correction":
                ctrl.enabled[f.member] = False
                ctrl.end[f.member] = -np.inf
                ctrl.sign[f.member] = 0.0
            else:
                stuck[f.member] = True
        cmd = ctrl.accel(t, cfg.tick_s)
        cmd[~ctrl.enabled] = 0.0
        if logic is not None:
            cmd[~logic.may_correct] = 0.0  # a member in a non-maneuvering mode of the spec
        applied = cmd.copy()
        applied[stuck] = 0.0
        fuel += np.abs(applied).sum(axis=1) * cfg.tick_s
        extra = applied + dist.accel(rng)
        tw = time.perf_counter()
        if prop is None:
            pos = pos + vel * cfg.tick_s + 0.5 * extra * cfg.tick_s**2
            vel = vel + extra * cfg.tick_s
        else:
            pos, vel = prop.step(pos, vel, cfg.tick_s, extra)
        truth_wall += time.perf_counter() - tw
        hist[k % ticks_per_aff] = cmd
        if (k + 1) % ticks_per_aff:
            continue
        # ---- an AFF epoch: every member measures, filters, computes its centre, decides
        te = (k + 1) * cfg.tick_s
        mon.maneuvers(te, np.abs(hist).sum(axis=(0, 2)) > 0)
        eff = relative.control_effect(hist, dim, cfg.tick_s)  # (N, s), linear in u: u_ji = u_j - u_i
        bank.predict((eff[others] - eff[:, None, :]).reshape(n, -1))
        n_sensors = cfg.sensors if cfg.architecture == "fixed" else 1
        nis_k = np.full((n, n_sensors), np.nan)
        targets_k = np.zeros((n, n_sensors), dtype=int)
        for k_s in range(n_sensors):
            if cfg.architecture == "fixed":
                slots = np.array([sq[k_s] for sq in sched])
            else:
                slots = np.array([sq[epoch % len(sq)] for sq in sched])
            targets = others[rows, slots]
            p_rel = pos[targets] - pos
            z = aff.h_batch(p_rel)
            if not cfg.noiseless:
                z = z + rng.normal(size=z.shape) * np.sqrt(np.diag(r_meas))
            nis_now = bank.update(slots, z)
            nis_k[:, k_s] = np.where(bank.linear_ok, nis_now, np.nan)  # the monitor takes the linear ones
            targets_k[:, k_s] = targets
        updates += n * n_sensors
        x = bank.x
        xc = local_centres(x, bank.Y, r_local, r_remote, cfg.weighting, q_of, mask)
        e = xc + r_local  # e_ii (Eq. 15)
        for i in range(n):
            if logic is None or logic.may_correct[i]:
                ctrl.check(i, te, e[i, :dim], e[i, dim:])
        xs = x.reshape(n, n_remote, s)
        rerr = (xc[:, None, :] - (xs - r_remote))[:, :, :dim]  # e_ji (Eq. 15)
        eloc = e[:, :dim]
        if centre_cost_over_used:
            costs = (eloc * eloc).sum(axis=1) + ((rerr * rerr).sum(axis=2) * use).sum(axis=1)
        else:
            costs = (eloc * eloc).sum(axis=1) + (rerr * rerr).sum(axis=(1, 2))  # Eq. 13, unweighted
        mon.observe(te, others, rerr, costs, targets_k, nis_k)
        if exclude and _exclude(mon.div_alarm | mon.nis_alarm, te, excluded_at, base_mask, others):
            mask, use = _used(excluded_at, base_mask, others)
            ctrl.authority = own_authority(cfg.weighting, q_of, mask.sum(axis=1), n_remote)
        centres = pos + xc[:, :dim]
        est = np.sqrt(np.mean((xs[:, :, :dim] - (pos[others] - pos[:, None, :])) ** 2, axis=(1, 2)))
        c_true = (pos - refs_p).mean(axis=0)
        rec_t.append(te)
        rec_err.append(np.linalg.norm(pos - refs_p - c_true, axis=1))
        rec_est.append(est)
        d = centres[:, None, :] - centres[None, :, :]
        rec_spread.append(float(np.sqrt((d * d).sum(axis=2)).max()))
        rec_cost.append(costs)
        st = np.hstack([pos, vel])
        x_true = (st[others] - st[:, None, :]).reshape(n, -1)
        xc_true = local_centres(x_true, bank.Y, r_local, r_remote, cfg.weighting, q_of, mask)
        rec_loc.append(np.linalg.norm((xc_true + r_local)[:, :dim], axis=1))
        rec_cerr.append(float(np.linalg.norm(centres - c_true, axis=1).max()))
        c_h = (pos - refs_p)[healthy].mean(axis=0) if healthy.any() else c_true
        rec_herr.append(np.linalg.norm(pos - refs_p - c_h, axis=1))
        epoch += 1
        if progress is not None and epoch % 100 == 0:
            progress(te / cfg.duration_s)
    del origin_r
    return FleetResult(cfg, np.array(rec_t), np.array(rec_err), np.array(rec_est), np.array(rec_spread),
                       np.array(rec_cost), fuel, ctrl.firings.copy(), mon, schedules, updates,
                       time.perf_counter() - wall0, truth_wall, np.array(rec_loc), np.array(rec_cerr),
                       excluded_at, np.array(rec_herr), logic.summary() if logic is not None else None,
                       logic_wall)
