"""The formation's true relative motion for the closed-loop simulation (the "plant").

Two interchangeable dynamics back ends, selected by a scenario's ``dynamics:`` key:

* ``roe`` (default, fast): the secular ROE model of :mod:`.roe` (J2 STM of Koenig et al. 2017 plus
  the differential-drag rate from the two ballistic coefficients), restarted at every impulse
  with the chief's mean elements carried forward. Exact between impulses for that model, so
  propagation costs one 6x6 STM per query and nothing per second. It omits short-period J2
  terms and relative effects of order e_c |x| and |x|^2 (sub-metre at 200 m).
* ``truth``: both spacecraft integrated in ECI with :func:`.truth.propagate` (two-body + J2 +
  drag with per-spacecraft ballistic coefficients, RK4 on an absolute 10 s node grid), in
  chunks up to the next multiple of ``chunk_s`` seconds; an impulse cuts the current chunk at its
  time and starts a new one (one partial RK4 step back onto the grid). States between nodes
  come from quintic Hermite dense output, computed only where asked (an impulse, a record time
  off the grid); the engine's queries (navigation slots every 10 s) fall on nodes, whose mean
  elements are computed for a whole chunk at once (vectorised), when first asked.
  The relative state reported is osculating (RTN from eci_to_rtn, ROE from roe_from_states);
  what the GNC sees is *mean*: the scenario's mean chief elements and mean ROE are mapped to
  osculating ECI states at the start, and every query of the GNC (mean_roe, model_at, history's
  ROE) maps the osculating states back to Brouwer mean elements with the first-order J2 map of
  meanosc.py (Schaub & Junkins 2009, App. F), so the GNC's mean-element model is not fed the
  ~2 m peak-to-peak short-period swing of the osculating a*da (ISSUE 10).

Both use the same convention: the ROE (and RTN) are those of the OSC relative to the DSC (the
geometric reference, whatever the roles). A DSC impulse changes the ROE by minus its GVE effect.
"""
from __future__ import annotations

import bisect
import math

import numpy as np

from .elements import (
    U,
    roe_from_states,
    state_to_nonsingular,
)
from .roe import ChiefOrbit, RelativeOrbitModel, differential_drag_rate, gve_matrix, roe_to_rtn
from .truth import ForceModel, apply_impulse_rtn, eci_to_rtn, propagate

#: Index of each spacecraft in the plant (the DSC is the geometric reference).
INDEX = {"dsc": 0, "osc": 1}


def chief_from_config(altitude_m: float, inclination_deg: float | None, e: float = 1e-3,
                      argp_deg: float = 90.0, raan_deg: float = 17.0, u0_deg: float = 0.0) -> ChiefOrbit:
    from .constants import R_EARTH_M
    from .elements import sun_synchronous_inclination
    a = R_EARTH_M + altitude_m
    inc = math.radians(inclination_deg) if inclination_deg is not None else sun_synchronous_inclination(a)
    w = math.radians(argp_deg)
    return ChiefOrbit(a, e * math.cos(w), e * math.sin(w), inc, math.radians(raan_deg), math.radians(u0_deg))


class RoePlant:
    """Fast secular ROE dynamics, restarted at impulses (module docstring)."""

    kind = "roe"

    def __init__(self, chief: ChiefOrbit, roe0: np.ndarray, ballistic: tuple[float, ...], j2: bool = True,
                 drag: bool = True):
        rate = differential_drag_rate(chief.a_m, chief.i_rad, ballistic[0], ballistic[1],
                                      chief.eccentricity) if drag else 0.0
        self.j2, self.da_rate = j2, rate
        self._last: tuple[float, RelativeOrbitModel, np.ndarray] | None = None
        self._model_memo: tuple[float, RelativeOrbitModel, RelativeOrbitModel] | None = None
        self.segments: list[tuple[float, RelativeOrbitModel, np.ndarray]] = [
            (0.0, RelativeOrbitModel(chief, j2=j2, da_rate_per_s=rate), np.asarray(roe0, float).copy())]

    @property
    def model(self) -> RelativeOrbitModel:
        """The model of the current segment (epoch = the last impulse)."""
        return self.segments[-1][1]

    def model_at(self, t: float) -> RelativeOrbitModel:
        """A relative orbit model with its epoch at ``t`` (for the on-board GNC's predictions;
        the last one is kept: both members' filters measure at the same t and then share it)."""
        t0, model, _ = self.segments[-1]
        memo = self._model_memo
        if memo is not None and memo[0] == t and memo[1] is model:
            return memo[2]
        out = model.at(t - t0)
        self._model_memo = (t, model, out)
        return out

    def roe(self, t: float) -> np.ndarray:
        t0, model, x0 = self.segments[-1]
        cached = self._last
        if cached is not None and cached[0] == t and cached[1] is model:
            return cached[2].copy()  # both members measure at the same slot
        x = model.propagate1(x0, t - t0)
        self._last = (t, model, x)
        return x.copy()

    def mean_roe(self, t: float) -> np.ndarray:
        """The ROE the GNC's mean-element model works with (here the plant's own state)."""
        return self.roe(t)

    def chief(self, t: float) -> np.ndarray:
        t0, model, _ = self.segments[-1]
        return np.array(model.chief_at1(t - t0))

    def a_u(self, t: float) -> tuple[float, float]:
        c = self.chief(t)
        return float(c[0]), float(c[U])

    def impulse(self, t: float, spacecraft: int, dv_rtn: np.ndarray) -> None:
        t0, model, x0 = self.segments[-1]
        chief = np.array(model.chief_at1(t - t0))
        x = model.propagate1(x0, t - t0)
        sign = 1.0 if spacecraft == 1 else -1.0
        x = x + sign * gve_matrix(chief[0], chief[U]) @ np.asarray(dv_rtn, float)
        new = RelativeOrbitModel(ChiefOrbit.from_array(chief), j2=self.j2, da_rate_per_s=self.da_rate)
        self.segments.append((t, new, x))

    def history(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Relative RTN (K, 6) [m, m/s] and ROE (K, 6) at the given times (vectorised)."""
        times = np.asarray(times, float)
        rtn = np.empty((times.size, 6))
        roe = np.empty((times.size, 6))
        starts = np.array([s[0] for s in self.segments])
        which = np.searchsorted(starts, times, side="right") - 1
        for k, (t0, model, x0) in enumerate(self.segments):
            sel = np.flatnonzero(which == k)
            if sel.size:
                dt = times[sel] - t0
                x = model.propagate(x0, dt)
                c = model.chief_at(dt)
                roe[sel] = x
                rtn[sel] = roe_to_rtn(x, c[:, 0], c[:, U])
        return rtn, roe


class TruthPlant:
    """ECI truth propagation of both spacecraft in chunks (module docstring)."""

    kind = "truth"

    def __init__(self, chief: ChiefOrbit, roe0: np.ndarray, ballistic: tuple[float, ...], j2: bool = True,
                 drag: bool = True, chunk_s: float = 3600.0, step_s: float = 10.0):
        from .elements import nonsingular_from_roe, nonsingular_to_state
        from .meanosc import mean_to_osc
        mean = np.array([chief.as_array(), nonsingular_from_roe(chief.as_array(), np.asarray(roe0, float))])
        c0, d0 = nonsingular_to_state(mean_to_osc(mean) if j2 else mean)
        self.force = ForceModel(j2=j2, drag=drag)
        self.ballistic = np.array(ballistic, float)
        self.chunk_s, self.step_s = chunk_s, step_s
        self.chief_mean = chief
        self.j2 = j2
        e = chief.eccentricity
        self.da_rate = differential_drag_rate(chief.a_m, chief.i_rad, ballistic[0], ballistic[1], e) if drag else 0.0
        self.chunks: list[_Chunk] = []
        self._starts: list[float] = []
        self._mean_cache: tuple[float, np.ndarray, np.ndarray] | None = None
        self._start(0.0, np.array([c0, d0]))

    def _start(self, t0: float, states: np.ndarray) -> None:
        """Integrate from t0 to the next absolute chunk boundary on the absolute step_s node grid
        (after an impulse off the grid: first one partial RK4 step to the grid)."""
        grid = self.step_s
        t_grid = math.ceil(t0 / grid - 1e-9) * grid
        if t_grid - t0 > 1e-9:
            nodes = propagate(states, self.ballistic, t_grid - t0, step_s=grid, force=self.force).states
            self._append(_Chunk(t0, t_grid - t0, nodes))
            states, t0 = nodes[-1], t_grid
        end = (math.floor(t0 / self.chunk_s + 1e-9) + 1) * self.chunk_s
        self._append(_Chunk(t0, grid, propagate(states, self.ballistic, end - t0, step_s=grid,
                                                force=self.force).states))

    def _append(self, chunk: _Chunk) -> None:
        self.chunks.append(chunk)
        self._starts.append(chunk.t0)

    def _chunk(self, t: float) -> _Chunk:
        while t > self.chunks[-1].t_end:  # exhausted: continue from the last node
            last = self.chunks[-1]
            self._start(last.t_end, last.nodes[-1])
        return self.chunks[bisect.bisect_right(self._starts, t + 1e-9) - 1]

    def states(self, t: float) -> np.ndarray:
        """Both spacecraft's ECI states (2, 6) at t: an integrator node, or the quintic Hermite
        interpolation between the two around t (truth.propagate's dense output)."""
        c = self._chunk(t)
        x = (t - c.t0) / c.h
        k = int(round(x))
        if abs(x - k) < 1e-9:
            return c.nodes[k]
        return c.dense(np.array([t]), self.ballistic, self.force)[0]

    def roe(self, t: float) -> np.ndarray:
        """Osculating ROE (truth)."""
        s = self.states(t)
        return roe_from_states(s[0], s[1])

    def _mean(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(mean chief elements, mean ROE) at t of the truth states (cached for the last t).

        At an integrator node (every query of the engine: navigation slots are on the node
        grid) the mean elements of all the chunk's nodes are computed at once, vectorised."""
        if self._mean_cache is None or self._mean_cache[0] != t:
            from .elements import roe_from_nonsingular
            c = self._chunk(t)
            x = (t - c.t0) / c.h
            k = int(round(x))
            if abs(x - k) < 1e-9:
                mean = c.mean(self.j2)[k]
            else:
                osc = state_to_nonsingular(self.states(t))
                mean = _osc_to_mean(osc) if self.j2 else osc
            self._mean_cache = (t, mean[0], roe_from_nonsingular(mean[0], mean[1]))
        return self._mean_cache[1], self._mean_cache[2]

    def mean_roe(self, t: float) -> np.ndarray:
        """Mean ROE of the truth states (osculating -> mean, meanosc.py): what GNC measures."""
        return self._mean(t)[1].copy()

    def chief(self, t: float) -> np.ndarray:
        return self._mean(t)[0].copy()

    def a_u(self, t: float) -> tuple[float, float]:
        c = self._mean(t)[0]
        return float(c[0]), float(c[U])

    def model_at(self, t: float) -> RelativeOrbitModel:
        """The GNC's mean-element model with its epoch at t (mean chief elements of the truth)."""
        return RelativeOrbitModel(ChiefOrbit.from_array(self._mean(t)[0]), j2=self.j2, da_rate_per_s=self.da_rate)

    def impulse(self, t: float, spacecraft: int, dv_rtn: np.ndarray) -> None:
        s = self.states(t).copy()
        s[spacecraft] = apply_impulse_rtn(s[spacecraft], np.asarray(dv_rtn, float))
        self.chunks[-1].t_end = t  # its nodes after t stay only for interpolating just before t
        self._mean_cache = None
        self._start(t, s)

    def history(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        times = np.asarray(times, float)
        if times.size:
            self._chunk(float(times.max()))
        starts = np.array(self._starts)
        which = np.searchsorted(starts, times + 1e-9, side="right") - 1
        pairs = np.empty((times.size, 2, 6))
        for k, c in enumerate(self.chunks):
            sel = np.flatnonzero(which == k)
            if sel.size:
                x = (times[sel] - c.t0) / c.h
                idx = np.round(x).astype(int)
                on = np.abs(x - idx) < 1e-9
                pairs[sel[on]] = c.nodes[idx[on]]
                if not on.all():
                    pairs[sel[~on]] = c.dense(times[sel[~on]], self.ballistic, self.force)
        if not self.j2:
            return eci_to_rtn(pairs[:, 0], pairs[:, 1]), roe_from_states(pairs[:, 0], pairs[:, 1])
        from .meanosc import mean_roe_of_states
        # exact (osculating) RTN for the separation; mean ROE, like everything the GNC sees
        return eci_to_rtn(pairs[:, 0], pairs[:, 1]), mean_roe_of_states(pairs[:, 0], pairs[:, 1])[1]


def _osc_to_mean(osc: np.ndarray) -> np.ndarray:
    from .meanosc import osc_to_mean
    return osc_to_mean(osc)


class _Chunk:
    """One integration piece of the truth plant: RK4 nodes (K, 2, 6) from t0 every h seconds,
    valid until t_end (an impulse cuts it); mean elements and accelerations computed lazily."""

    def __init__(self, t0: float, h: float, nodes: np.ndarray):
        self.t0, self.h, self.nodes = t0, h, nodes
        self.t_end = t0 + h * (len(nodes) - 1)
        self._mean: np.ndarray | None = None
        self._acc: np.ndarray | None = None

    def mean(self, j2: bool) -> np.ndarray:
        if self._mean is None:
            osc = state_to_nonsingular(self.nodes)
            self._mean = _osc_to_mean(osc) if j2 else osc
        return self._mean

    def dense(self, t: np.ndarray, ballistic: np.ndarray, force: ForceModel) -> np.ndarray:
        from .truth import _hermite_quintic, acceleration
        if self._acc is None:
            self._acc = acceleration(self.nodes, ballistic, force)
        idx = np.clip(np.floor((t - self.t0) / self.h + 1e-9).astype(int), 0, len(self.nodes) - 2)
        return _hermite_quintic(t, self.t0 + self.h * idx, self.h, self.nodes[idx], self.nodes[idx + 1],
                                self._acc[idx], self._acc[idx + 1])


def make_plant(kind: str, chief: ChiefOrbit, roe0: np.ndarray, ballistic: tuple[float, ...],
               j2: bool = True, drag: bool = True):
    if kind == "roe":
        return RoePlant(chief, roe0, ballistic, j2, drag)
    if kind == "truth":
        return TruthPlant(chief, roe0, ballistic, j2, drag)
    raise ValueError(f"unknown dynamics {kind!r}")
