"""PNG plots of a simulation run (matplotlib, Agg backend)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .scenario import DELTA_V_TABLE4


def plot_all(result, out_dir: Path) -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    name = result.scenario.name
    t_h = result.times / 3600.0
    written = []

    fig, axes = plt.subplots(1, 3, figsize=(14, 4.5))
    r = result.rtn
    for ax, (i, j, li, lj) in zip(axes, ((1, 0, "T", "R"), (2, 0, "N", "R"), (1, 2, "T", "N"))):
        ax.plot(r[:, i], r[:, j], lw=0.6)
        ax.set_xlabel(f"{li} [m]"); ax.set_ylabel(f"{lj} [m]"); ax.set_aspect("equal", "datalim"); ax.grid(True)
    fig.suptitle(f"{name}: OSC relative to DSC (RTN)")
    written.append(_save(fig, out_dir / f"{name}_rtn.png"))

    fig, ax = plt.subplots(figsize=(10, 4))
    sig = 3.0 * np.max(result.sigma, axis=1)
    ax.plot(t_h, result.rn_sep, lw=0.7, label="RN separation")
    ax.fill_between(t_h, result.rn_sep - sig, result.rn_sep + sig, alpha=0.3, label="±3σ (navigation)")
    ax.axhline(5.0, color="r", ls="--", label="5 m (GNC-046)")
    ax.set_xlabel("time [h]"); ax.set_ylabel("RN separation [m]"); ax.grid(True); ax.legend()
    written.append(_save(fig, out_dir / f"{name}_rn_separation.png"))

    fig, axes = plt.subplots(4, 1, figsize=(10, 7), sharex=True)
    end_h = result.scenario.duration_s / 3600.0
    for k, key in enumerate(("bus", "mode", "role", "regime")):
        ax = axes[k]
        labels = sorted({row[2 + (0 if key == "bus" else {"mode": 2, "role": 3, "regime": 4}[key])]
                         for row in result.timeline})
        for m, off in (("dsc", -0.1), ("osc", 0.1)):
            rows = [row for row in result.timeline if row[1] == m]
            idx = 2 + (0 if key == "bus" else {"mode": 2, "role": 3, "regime": 4}[key])
            ts = [row[0] / 3600.0 for row in rows] + [end_h]
            ys = [labels.index(row[idx]) + off for row in rows]
            ax.step(ts, ys + ys[-1:], where="post", label=m)
        ax.set_yticks(range(len(labels))); ax.set_yticklabels(labels, fontsize=7); ax.set_ylabel(key)
        ax.grid(True)
    axes[0].legend(loc="upper right"); axes[-1].set_xlabel("time [h]")
    written.append(_save(fig, out_dir / f"{name}_timeline.png"))

    fig, ax = plt.subplots(figsize=(10, 4))
    for m, log in result.dv_log.items():
        ts = [0.0] + [t / 3600.0 for t, _, _ in log] + [end_h]
        cum = np.concatenate([[0.0], np.cumsum([v for _, v, _ in log]) * 1e3])
        ax.step(ts, np.concatenate([cum, cum[-1:]]), where="post", label=f"{m} cumulative")
    budget = result.scenario.expect.get("delta_v_budget")
    if budget:
        total = sum(DELTA_V_TABLE4[k][0] * (1 + DELTA_V_TABLE4[k][1]) * v for k, v in budget.items())
        ax.axhline(total, color="r", ls="--", label=f"ConOps Table 4 budget {total:.0f} mm/s")
    ax.axhline(DELTA_V_TABLE4["transfer"][0], color="gray", ls=":", label="one transfer (Table 4) 300 mm/s")
    ax.set_xlabel("time [h]"); ax.set_ylabel("delta-v [mm/s]"); ax.grid(True); ax.legend()
    written.append(_save(fig, out_dir / f"{name}_delta_v.png"))
    return written


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt
    plt.close(fig)
    return path
