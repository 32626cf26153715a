"""A monitor for the fault the paper's architecture cannot detect (issue 12 item 5).

[AFF] Section III.C: "a fault is considered to be equivalent to a spacecraft performing no
correction maneuvers while still transmitting the GPS-type AFF signal ... equivalent to the
faulty spacecraft being designated a leader ... the formation is stable. However, the fault is
not detectable under the current architecture. If two or more spacecraft experience a similar
fault, the formation will break. In this case, such a fault is detectable by evaluating the
center state cost in Eq. 13."

Why it is detectable after all: a healthy member fires as soon as its local error e_ii
reaches its ellipsoid (Section III), and broadcasts its maneuver (assumption 4). Each member i
also holds the *remote* errors e_ji of Eq. 15 (its estimate of where j is against i's local
centre). A member whose remote error stays outside its ellipsoid by a margin, for longer than
a healthy member would take to react, while it broadcasts no maneuver, is not correcting. The
faulty member is the de-facto leader, so the others follow it, but they follow with a lag:
with N members the centre moves only 1/N of the faulty member's drift, so its error grows to
(N-1)/N of its drift from the others before they react; healthy members have errors of at
most e_max (plus estimation error, cm) by construction.

:class:`CorrectionMonitor` implements, per observer i and remote j:

* ``divergence``: |e_ji / e_max| > ``factor`` (ellipsoid norm) with no maneuver broadcast by
  j over the last ``grace_s``, held for ``persistence_s``: j is "not correcting";
* ``innovation``: the mean NIS of i's last ``window`` measurements of j above
  ``nis_threshold`` (chi-square: the 1e-9 upper quantile of the mean of ``window`` draws;
  the filter's design noise makes the mean NIS = dim in healthy runs): j does not
  move as broadcast (a thruster that fails while its commands are still sent);
* the paper's own formation-break signal: i's centre cost (Eq. 13) above ``break_cost_m2``
  (default 4 N e_max^2: healthy members keep |e| <= e_max, so a healthy cost is <= N e_max^2).

The margin ``factor`` = 1.1: a healthy member fires when *its own* estimate of its error
reaches the ellipsoid, and the observers' local centres agree with its own to a few cm (the
``max_centre_spread_m`` of identity-weighted runs: 6 cm for 8 members at 100 m), so 10% of a
1 m ellipsoid is a margin of about twice that. The monitor is meant for identity weighting,
where the local centres agree; with information weighting they differ by metres.

Feeding the spec's FD/FR: :meth:`CorrectionMonitor.channels` gives, for an observer, the
telemetry a spec's FD monitors read (the channel ``remote_maneuver_execution_ok`` of
spec/visors/monitors.yaml, here one per remote member, and ``formation_cost_m2``), so a
monitor ``{channel: remote_maneuver_execution_ok, compare: "==", value: false,
persistence_s: 0}`` diagnoses ``maneuver_execution_remote`` for that member exactly as the
two-member spec does. A fleet scenario with ``spec:`` does exactly that (:mod:`.logic`: every
member hosts the spec's Agent, fed these verdicts per remote; ``response: spec`` excludes a
remote when the spec's roles.yaml ``exclusion`` status is lost); ``response: exclude``
(:mod:`.sim`) is the same exclusion built in: an observer drops a flagged member from its
virtual centre for the rest of the run. The persistence is applied here, as the remote's own
status is in the two-member spec (principle 1: the monitor applies its persistence before
reporting), so the spec's monitor has persistence 0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from statistics import NormalDist

import numpy as np


@dataclass
class MonitorConfig:
    factor: float = 1.1
    grace_s: float = 600.0
    persistence_s: float = 120.0
    window: int = 10
    nis_threshold: float = 0.0  # 0: derived from the chi-square quantile (see chi2_mean_quantile)
    break_cost_m2: float = 0.0  # 0: 4 N min(e_max)^2 (every member two ellipsoid radii out)


def chi2_mean_quantile(dof: int, window: int, tail: float = 1e-9) -> float:
    """Upper ``tail`` quantile of the mean of ``window`` independent chi-square(``dof``) draws,
    i.e. chi-square(dof * window) / window, by the Wilson-Hilferty cube-root approximation
    (no scipy; within 1% of the exact quantile for k >= 10 degrees of freedom)."""
    k = dof * window
    z = NormalDist().inv_cdf(1.0 - tail)
    c = 2.0 / (9.0 * k)
    return k * (1.0 - c + z * math.sqrt(c)) ** 3 / window


@dataclass
class CorrectionMonitor:
    """Per-observer, per-remote monitors (observer i, remote member j, j != i)."""

    n: int
    dim: int
    e_max: np.ndarray
    cfg: MonitorConfig = field(default_factory=MonitorConfig)

    def __post_init__(self) -> None:
        n = self.n
        self.last_burn = np.zeros(n)  # last time each member broadcast a maneuver
        self.since = np.full((n, n), np.nan)  # when the divergence condition started
        self.div_alarm = np.zeros((n, n), dtype=bool)
        self.div_first = np.full((n, n), np.nan)
        self.nis_buf = np.zeros((n, n, self.cfg.window))  # ring buffers of NIS per (observer, remote)
        self.nis_count = np.zeros((n, n), dtype=int)
        self.nis_alarm = np.zeros((n, n), dtype=bool)
        self.nis_first = np.full((n, n), np.nan)
        self.cost = np.zeros(n)
        self.break_first = np.full(n, np.nan)
        if not self.cfg.nis_threshold:
            self.cfg.nis_threshold = chi2_mean_quantile(self.dim, self.cfg.window)
        if not self.cfg.break_cost_m2:
            self.cfg.break_cost_m2 = 4.0 * n * float(self.e_max.min()) ** 2

    def maneuvers(self, t: float, thrusting: np.ndarray) -> None:
        """Members that broadcast a nonzero thrust in the step ending at t."""
        self.last_burn[thrusting] = t

    def observe(self, t: float, others: np.ndarray, remote_err: np.ndarray, cost: np.ndarray,
                targets: np.ndarray, nis: np.ndarray) -> None:
        """Every observer at time t: ``others`` (N, N-1) the remote members, ``remote_err``
        (N, N-1, dim) its remote position errors e_ji, ``cost`` (N,) its centre cost (Eq. 13),
        and for this step's measurements ``targets`` (N, sensors) with their NIS (same shape)."""
        cfg = self.cfg
        n = self.n
        rows = np.arange(n)[:, None]
        norm = np.sqrt(((remote_err / self.e_max) ** 2).sum(axis=2))
        quiet = t - self.last_burn[others] > cfg.grace_s
        cond = (norm > cfg.factor) & quiet
        since = self.since[rows, others]
        since = np.where(cond & np.isnan(since), t, since)
        since = np.where(cond, since, np.nan)
        self.since[rows, others] = since
        held = np.where(np.isnan(since), -np.inf, t - np.where(np.isnan(since), 0.0, since))
        alarm = cond & (held >= cfg.persistence_s)
        self.div_alarm[rows, others] = alarm
        first = self.div_first[rows, others]
        self.div_first[rows, others] = np.where(alarm & np.isnan(first), t, first)
        for k in range(targets.shape[1]):
            j = targets[:, k]
            ok = ~np.isnan(nis[:, k])
            i = np.flatnonzero(ok)
            j = j[ok]
            self.nis_buf[i, j, self.nis_count[i, j] % cfg.window] = nis[ok, k]
            self.nis_count[i, j] += 1
            full = self.nis_count[i, j] >= cfg.window
            alarm_n = full & (self.nis_buf[i, j].mean(axis=1) > cfg.nis_threshold)
            self.nis_alarm[i, j] = alarm_n
            fst = self.nis_first[i, j]
            self.nis_first[i, j] = np.where(alarm_n & np.isnan(fst), t, fst)
        self.cost[:] = cost
        brk = (cost > cfg.break_cost_m2) & np.isnan(self.break_first)
        self.break_first[brk] = t

    def channels(self, i: int) -> dict:
        """Observer i's telemetry for a spec's FD: per remote, is its maneuver execution OK."""
        ok = {int(j): not (self.div_alarm[i, j] or self.nis_alarm[i, j]) for j in range(self.n) if j != i}
        return {"remote_maneuver_execution_ok": ok, "formation_cost_m2": float(self.cost[i])}

    def first_alarm(self, j: int, healthy: np.ndarray | None = None) -> float:
        """First time any (healthy) observer raised either alarm on member j (nan: never)."""
        obs = np.arange(self.n) if healthy is None else np.flatnonzero(healthy)
        obs = obs[obs != j]
        t = np.concatenate([self.div_first[obs, j], self.nis_first[obs, j]])
        t = t[~np.isnan(t)]
        return float(t.min()) if len(t) else float("nan")
