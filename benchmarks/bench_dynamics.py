"""Timing of the orbital-dynamics layer (visors_logic.sim).

Run:  python benchmarks/bench_dynamics.py [--repeats 5] [--quick]

Prints one JSON object per line: the median (and min/max) wall time over the repeats of

* baseline_naive_rk4_j2   -- a plain, straightforward numpy RK4 of the same pair, J2 only,
                             written here without any optimisation (the reference of "ratio")
* truth_rk4_1s            -- visors_logic.sim.truth.propagate, J2 + drag, 1 s step (the spec)
* truth_rk4_10s_dense_1s  -- same, 10 s RK4 step with quintic-Hermite output every 1 s
* fast_roe_1s             -- fast ROE model: ROE and RTN relative state every 1 s over the day
* next_time_below         -- GNC-046 look-ahead over 24 h (one crossing found)
* kernel crossover        -- scalar vs numpy RK4 per spacecraft-step for N = 16 and 64

ratio = baseline median / case median (higher is faster). All cases propagate one day
(86 400 s) of the two-spacecraft VISORS standby formation at 600 km (--quick: one tenth).
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from visors_logic.sim.constants import J2_EARTH, MU_EARTH_M3_S2, R_EARTH_M  # noqa: E402
from visors_logic.sim.elements import deputy_state_from_roe, kepler_to_state, sun_synchronous_inclination  # noqa: E402
from visors_logic.sim.roe import ChiefOrbit, RelativeOrbitModel  # noqa: E402
from visors_logic.sim.safety import next_time_below  # noqa: E402
from visors_logic.sim.truth import propagate  # noqa: E402

A_M = R_EARTH_M + 600e3
INC = sun_synchronous_inclination(A_M)
BALLISTIC = (0.0088, 0.0099)


def naive_rk4_j2(states: np.ndarray, duration_s: float, step_s: float) -> np.ndarray:
    """The obvious implementation: numpy derivative of the (N, 6) state, loop over steps."""

    def deriv(y: np.ndarray) -> np.ndarray:
        r_vec = y[:, :3]
        r = np.linalg.norm(r_vec, axis=1, keepdims=True)
        z2 = (r_vec[:, 2:3] / r) ** 2
        factor = 1.5 * J2_EARTH * MU_EARTH_M3_S2 * R_EARTH_M ** 2 / r ** 5
        a_j2 = -factor * r_vec * np.hstack([1 - 5 * z2, 1 - 5 * z2, 3 - 5 * z2])
        acc = -MU_EARTH_M3_S2 * r_vec / r ** 3 + a_j2
        return np.hstack([y[:, 3:], acc])

    y = states.copy()
    out = [y]
    for _ in range(int(round(duration_s / step_s))):
        k1 = deriv(y)
        k2 = deriv(y + 0.5 * step_s * k1)
        k3 = deriv(y + 0.5 * step_s * k2)
        k4 = deriv(y + step_s * k3)
        y = y + step_s / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(y)
    return np.array(out)


def timed(fn, repeats: int) -> list[float]:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return times


def report(name: str, times: list[float], baseline: float | None, **extra) -> float:
    median = statistics.median(times)
    row = {"case": name, "median_s": round(median, 4), "min_s": round(min(times), 4),
           "max_s": round(max(times), 4), "repeats": len(times)}
    if baseline is not None:
        row["ratio_vs_baseline"] = round(baseline / median, 1)
    row.update(extra)
    print(json.dumps(row), flush=True)
    return median


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="propagate 8640 s instead of a day")
    args = parser.parse_args()
    duration = 8640.0 if args.quick else 86400.0

    chief = kepler_to_state(A_M, 1e-3, INC, 0.3, math.pi / 2, 0.2)
    d = 200.0 / A_M
    roe = np.array([0.0, 0.0, d * math.cos(0.5), d * math.sin(0.5), d * math.cos(0.5), d * math.sin(0.5)])
    states = np.array([chief, deputy_state_from_roe(chief, roe)])
    common = {"duration_s": duration, "spacecraft": 2}

    base_repeats = max(1, min(args.repeats, 3))
    baseline = report("baseline_naive_rk4_j2", timed(lambda: naive_rk4_j2(states, duration, 1.0),
                                                     base_repeats), None, step_s=1.0, **common)
    report("truth_rk4_1s", timed(lambda: propagate(states, BALLISTIC, duration, step_s=1.0),
                                 args.repeats), baseline, step_s=1.0, forces="J2+drag", **common)
    report("truth_rk4_10s_dense_1s",
           timed(lambda: propagate(states, BALLISTIC, duration, step_s=10.0, output_step_s=1.0),
                 args.repeats), baseline, step_s=10.0, output_step_s=1.0, forces="J2+drag", **common)

    model = RelativeOrbitModel(ChiefOrbit(A_M, 0.0, 1e-3, INC, 0.3, 0.0), da_rate_per_s=-1e-12)
    t = np.arange(0.0, duration + 0.5, 1.0)
    report("fast_roe_1s", timed(lambda: model.relative_rtn(roe, t), args.repeats), baseline,
           samples=int(t.size), **common)

    cov = np.diag([1.0, 5.0, 1.0, 1.0, 1.0, 1.0]) ** 2 / A_M ** 2
    risky = np.array([0.0, 0.0, d * math.cos(math.radians(96.0)), d * math.sin(math.radians(96.0)), d, 0.0])
    found = next_time_below(model, risky, cov)
    report("next_time_below", timed(lambda: next_time_below(model, risky, cov), args.repeats), None,
           horizon_s=86400.0, found_s=None if found is None else round(found, 3))

    for n_sc in (16, 64):
        many = np.array([kepler_to_state(A_M, 1e-3, INC, 0.3, 0.0, 0.01 * k) for k in range(n_sc)])
        for kernel in ("scalar", "numpy"):
            steps = 600
            times = timed(functools.partial(propagate, many, 0.0088, float(steps), step_s=1.0, kernel=kernel), 3)
            report(f"kernel_{kernel}_N{n_sc}", times, None,
                   us_per_spacecraft_step=round(statistics.median(times) / (steps * n_sc) * 1e6, 2))


if __name__ == "__main__":
    main()
