"""PNG plots of a simulation run (matplotlib, Agg backend)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .scenario import DELTA_V_TABLE4

#: Event markers on every time plot: (prefix of the event text, label, colour, marker).
MARKERS = (("fault starts", "fault", "tab:red", "v"), ("FR ", "FR decision", "tab:purple", "D"),
           ("mode:", "mode change", "tab:green", "s"), ("role", "role switch", "tab:orange", "^"),
           ("burn ", "burn", "k", "|"))


def _events_by_kind(result) -> dict:
    out: dict[tuple[str, str, str], list[float]] = {}
    for t, _m, text in result.events:
        for prefix, label, colour, marker in MARKERS:
            if text.startswith(prefix):
                out.setdefault((label, colour, marker), []).append(t / 3600.0)
                break
    return out


def _mark(ax, result, y: float) -> None:
    """Markers for faults, FR decisions, mode changes, role switches and burns at height y."""
    for (label, colour, marker), ts in _events_by_kind(result).items():
        ax.plot(ts, [y] * len(ts), ls="none", marker=marker, color=colour, ms=5, label=label, alpha=0.8)


def _title(result, what: str) -> str:
    sc = result.scenario
    return f"{sc.name}: {what} ({sc.dynamics} plant)"


def plot_all(result, out_dir: Path) -> list[Path]:
    from ..errors import pyplot

    plt = pyplot()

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
    fig.suptitle(_title(result, "OSC relative to DSC (RTN)"))
    written.append(_save(fig, out_dir / f"{name}_rtn.png"))

    fig, ax = plt.subplots(figsize=(10, 4))
    sig = 3.0 * np.max(result.sigma, axis=1)
    ax.fill_between(t_h, np.maximum(result.rn_sep - sig, 0.0), result.rn_sep + sig, color="tab:blue",
                    alpha=0.35, lw=0, label="±3σ navigation (filter covariance, worst member)")
    ax.plot(t_h, result.rn_sep, lw=0.7, color="tab:blue", label="RN separation (truth)")
    ax.axhline(5.0, color="r", ls="--", label="5 m (GNC-046)")
    ax.set_ylim(bottom=0.0)
    _mark(ax, result, 0.5)
    ax.set_title(_title(result, "RN-plane separation"))
    ax.set_xlabel("time [h]"); ax.set_ylabel("RN separation [m]"); ax.grid(True)
    ax.legend(fontsize=7, ncol=2, loc="upper right")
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
    for ax in axes:
        _mark(ax, result, -0.45)
    handles, labels_ = axes[0].get_legend_handles_labels()
    axes[0].legend(handles, labels_, loc="upper right", fontsize=6, ncol=4)
    axes[-1].set_xlabel("time [h]")
    fig.suptitle(_title(result, "bus / mode / role / regime"))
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
    _mark(ax, result, 0.0)
    ax.set_title(_title(result, "cumulative delta-v"))
    ax.set_xlabel("time [h]"); ax.set_ylabel("delta-v [mm/s]"); ax.grid(True); ax.legend(fontsize=7, ncol=2)
    written.append(_save(fig, out_dir / f"{name}_delta_v.png"))
    return written


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt
    plt.close(fig)
    return path
