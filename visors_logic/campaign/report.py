"""A campaign's pictures (PNG) and one self-contained HTML page (the PNGs inlined as base64).

Figures: the minimum RN separation and the total delta-v of the runs (histograms, the 5 m
floor and the ConOps Table 4 science-keeping scale marked), the outcome by fault class
(stacked bars) and the CAM count distribution. The page adds the outcome rates with their
Wilson 95 % intervals and the worst runs with the command that replays each one alone. A fleet
campaign (fleet.py) has its own figures (detection latency, RMS formation error, delta-v, outcome
by fault class) and page (the detection and false-alarm statistics beside the outcome rates).
"""
from __future__ import annotations

import base64
import html
from pathlib import Path
from typing import Any

from .outcome import CLASSES, SEPARATION_FLOOR_M

COLORS = {"both_active": "#c0392b", "both_maneuvering": "#e67e22", "separation_below_5m": "#8e44ad",
          "failed_expectation": "#f1c40f", "passed": "#27ae60", "crashed": "#34495e"}


def figures(records: list[dict], summary: dict, out: Path) -> list[Path]:
    from ..errors import pyplot

    plt = pyplot()

    out.mkdir(parents=True, exist_ok=True)
    ok = [r for r in records if r["outcome"] != "crashed"]
    paths = []

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.hist([r["min_rn_separation_m"] for r in ok], bins=30, color="#2980b9")
    ax.axvline(SEPARATION_FLOOR_M, color="#c0392b", ls="--", label=f"{SEPARATION_FLOOR_M:g} m")
    ax.set_xlabel("minimum RN separation [m]")
    ax.set_ylabel("runs")
    ax.legend()
    ax.set_title("Minimum radial/normal separation per run")
    fig.tight_layout()
    paths.append(out / "min_rn_separation.png")
    fig.savefig(paths[-1], dpi=90)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.hist([r["delta_v_mm_s"] for r in ok], bins=30, color="#16a085")
    ax.set_xlabel("total delta-v of both members [mm/s]")
    ax.set_ylabel("runs")
    ax.set_title("Delta-v per run")
    fig.tight_layout()
    paths.append(out / "delta_v.png")
    fig.savefig(paths[-1], dpi=90)
    plt.close(fig)

    paths.append(_outcome_by_fault_class(plt, summary, CLASSES, COLORS, out))

    dist = summary["cam_count_distribution"]
    fig, ax = plt.subplots(figsize=(5, 3))
    ax.bar(list(dist), list(dist.values()), color="#7f8c8d")
    ax.set_xlabel("CAMs in the run (both members)")
    ax.set_ylabel("runs")
    ax.set_title("CAM count distribution")
    fig.tight_layout()
    paths.append(out / "cam_count.png")
    fig.savefig(paths[-1], dpi=90)
    plt.close(fig)
    return paths


def html_page(summary: dict, pngs: list[Path]) -> str:
    def esc(x: Any) -> str:
        return html.escape(str(x))

    rows = "".join(
        f"<tr><td>{esc(c)}</td><td>{v['count']}</td><td>{100 * v['rate']:.2f} %</td>"
        f"<td>[{100 * v['wilson95'][0]:.2f} %, {100 * v['wilson95'][1]:.2f} %]</td></tr>"
        for c, v in summary["rates"].items())
    worst = "".join(
        f"<tr><td>{w['index']}</td><td>{esc(w['outcome'])}</td><td>{esc(w['fault_class'])}</td>"
        f"<td>{w['min_rn_separation_m']:.2f}</td><td>{w['cams']}</td><td>{w['delta_v_mm_s']:.1f}</td>"
        f"<td><code>visors-logic sim {esc(w['replay'])}</code></td></tr>" for w in summary["worst_runs"])
    images = "".join(
        f'<figure><img alt="{esc(p.stem)}" src="data:image/png;base64,'
        f'{base64.b64encode(p.read_bytes()).decode()}"/></figure>' for p in pngs)
    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>Campaign {esc(summary['campaign'])}</title>
<style>body{{font-family:sans-serif;max-width:1000px;margin:auto}}td,th{{padding:2px 8px;text-align:left}}
table{{border-collapse:collapse}}tr:nth-child(even){{background:#f4f4f4}}img{{max-width:100%}}</style></head>
<body><h1>Campaign {esc(summary['campaign'])}</h1>
<p>{summary['runs_done']} of {summary['runs_total']} runs (campaign seed {summary['seed']}, spec
<code>{esc(summary['spec'])}</code>), {summary['simulated_pair_days']:.2f} pair-days simulated.</p>
<h2>Outcome rates (Wilson 95 % intervals)</h2>
<table><tr><th>outcome</th><th>runs</th><th>rate</th><th>95 % interval</th></tr>{rows}</table>
<h2>Worst runs (by outcome class, then lowest minimum RN separation)</h2>
<table><tr><th>index</th><th>outcome</th><th>fault class</th><th>min RN [m]</th><th>CAMs</th>
<th>delta-v [mm/s]</th><th>replay (from the campaign's output directory)</th></tr>{worst}</table>
<h2>Figures</h2>{images}
</body></html>
"""


def _outcome_by_fault_class(plt, summary: dict, classes_order, colors: dict, out: Path) -> Path:
    """The stacked bars of outcome counts per fault class (the 25 commonest classes)."""
    by = summary["outcome_by_fault_class"]
    classes = sorted(by, key=lambda fc: -sum(by[fc].values()))[:25]
    fig, ax = plt.subplots(figsize=(8, max(3.0, 0.3 * len(classes) + 1.5)))
    left = [0.0] * len(classes)
    for c in classes_order:
        counts = [by[fc].get(c, 0) for fc in classes]
        if any(counts):
            ax.barh(classes, counts, left=left, color=colors[c], label=c)
            left = [a + b for a, b in zip(left, counts)]
    ax.set_xlabel("runs")
    ax.set_title("Outcome by fault class")
    ax.tick_params(axis="y", labelsize=7)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    path = out / "outcome_by_fault_class.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _hist(plt, values: list, bins: int, color: str, xlabel: str, title: str, path: Path,
          mark: tuple[float, str] | None = None) -> Path:
    fig, ax = plt.subplots(figsize=(6, 3.5))
    vals = [v for v in values if v is not None]
    if vals:
        ax.hist(vals, bins=bins, color=color)
    else:
        ax.text(0.5, 0.5, "no values in this campaign", ha="center", va="center", transform=ax.transAxes)
    if mark is not None:
        ax.axvline(mark[0], color="#c0392b", ls="--", label=mark[1])
        ax.legend()
    ax.set_xlabel(xlabel)
    ax.set_ylabel("runs" if "latency" not in xlabel else "faults")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def fleet_figures(records: list[dict], summary: dict, out: Path) -> list[Path]:
    """A fleet campaign's figures: detection latency, RMS formation error and delta-v per run
    (histograms), and the outcome by fault class (stacked bars)."""
    from ..errors import pyplot
    from .fleet import CLASSES as FLEET_CLASSES
    from .fleet import COLORS as FLEET_COLORS

    plt = pyplot()
    out.mkdir(parents=True, exist_ok=True)
    ok = [r for r in records if r["outcome"] != "crashed"]
    lat_h = [x / 3600.0 for r in ok for x in r["detection_latency_s"]]
    paths = [
        _hist(plt, lat_h, 20, "#8e44ad", "detection latency [h] (first alarm by a healthy observer - fault time)",
              "Detection latency of injected faults", out / "detection_latency.png"),
        _hist(plt, [r["rms_formation_error_m"] for r in ok], 30, "#2980b9", "RMS formation error [m]",
              "RMS formation error per run", out / "rms_formation_error.png"),
        _hist(plt, [r["delta_v_mm_s"] for r in ok], 30, "#16a085", "total delta-v of the fleet [mm/s]",
              "Delta-v per run", out / "delta_v.png"),
    ]
    paths.append(_outcome_by_fault_class(plt, summary, FLEET_CLASSES, FLEET_COLORS, out))
    return paths


def fleet_html_page(summary: dict, pngs: list[Path]) -> str:
    def esc(x: Any) -> str:
        return html.escape(str(x))

    def num(x: Any, fmt: str = ".3g") -> str:
        return "-" if x is None else format(x, fmt)

    f = summary["fleet"]
    rows = "".join(
        f"<tr><td>{esc(c)}</td><td>{v['count']}</td><td>{100 * v['rate']:.2f} %</td>"
        f"<td>[{100 * v['wilson95'][0]:.2f} %, {100 * v['wilson95'][1]:.2f} %]</td></tr>"
        for c, v in summary["rates"].items())
    lat = f["detection_latency_s"]
    det = f["faults_detected"]
    fa = f["false_alarms_per_healthy_member_hour"]
    lo, hi = f["false_alarms_per_healthy_member_hour_poisson95"]
    brk = f["formation_breaks"]
    stats = (
        f"<tr><td>faults detected</td><td>{det['count']} of {det['of']} "
        f"(Wilson 95 % [{100 * det['wilson95'][0]:.1f} %, {100 * det['wilson95'][1]:.1f} %])</td></tr>"
        f"<tr><td>detection latency</td><td>median {num(lat['median'] and lat['median'] / 3600, '.2f')} h, "
        f"{num(lat['min'] and lat['min'] / 3600, '.2f')} to {num(lat['max'] and lat['max'] / 3600, '.2f')} h "
        f"({lat['count']} detections)</td></tr>"
        f"<tr><td>false alarms</td><td>{f['false_alarms']} in {f['healthy_member_hours']:.1f} healthy member-hours: "
        f"{num(fa)} per member-hour (Poisson 95 % [{lo:.3g}, {hi:.3g}])</td></tr>"
        f"<tr><td>formation breaks</td><td>{brk['count']} of {brk['of']} runs "
        f"(Wilson 95 % [{100 * brk['wilson95'][0]:.1f} %, {100 * brk['wilson95'][1]:.1f} %])</td></tr>"
        f"<tr><td>false exclusions</td><td>{f['false_exclusions']}</td></tr>"
        f"<tr><td>delta-v per run</td><td>median {num(f['delta_v_mm_s']['median'], '.1f')} mm/s</td></tr>"
        f"<tr><td>RMS formation error</td><td>median {num(f['rms_formation_error_m']['median'], '.3f')} m, "
        f"max {num(f['rms_formation_error_m']['max'], '.3f')} m</td></tr>")
    worst = "".join(
        f"<tr><td>{w['index']}</td><td>{esc(w['outcome'])}</td><td>{esc(w['fault_class'])}</td>"
        f"<td>{w['rms_formation_error_m']:.3f}</td><td>{num(w['formation_break_s'], '.0f')}</td>"
        f"<td>{w['false_alarms']}</td><td>{w['delta_v_mm_s']:.1f}</td>"
        f"<td><code>visors-logic sim {esc(w['replay'])}</code></td></tr>" for w in summary["worst_runs"])
    images = "".join(
        f'<figure><img alt="{esc(p.stem)}" src="data:image/png;base64,'
        f'{base64.b64encode(p.read_bytes()).decode()}"/></figure>' for p in pngs)
    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>Campaign {esc(summary['campaign'])}</title>
<style>body{{font-family:sans-serif;max-width:1000px;margin:auto}}td,th{{padding:2px 8px;text-align:left}}
table{{border-collapse:collapse}}tr:nth-child(even){{background:#f4f4f4}}img{{max-width:100%}}</style></head>
<body><h1>Fleet campaign {esc(summary['campaign'])}</h1>
<p>{summary['runs_done']} of {summary['runs_total']} runs (campaign seed {summary['seed']}; fleets of
{esc(', '.join(map(str, f['members'])))} spacecraft), {summary['simulated_fleet_hours']:.1f} fleet-hours simulated.</p>
<h2>Outcome rates (Wilson 95 % intervals)</h2>
<table><tr><th>outcome</th><th>runs</th><th>rate</th><th>95 % interval</th></tr>{rows}</table>
<h2>Fault detection and false alarms</h2>
<table>{stats}</table>
<h2>Worst runs (by outcome class, then highest RMS formation error)</h2>
<table><tr><th>index</th><th>outcome</th><th>fault class</th><th>RMS error [m]</th><th>break [s]</th>
<th>false alarms</th><th>delta-v [mm/s]</th><th>replay (from the campaign's output directory)</th></tr>{worst}</table>
<h2>Figures</h2>{images}
</body></html>
"""


def write(records: list[dict], summary: dict, directory: Path) -> Path:
    fleet = summary.get("kind") == "fleet"
    pngs = (fleet_figures if fleet else figures)(records, summary, directory / "report")
    page = directory / "report.html"
    page.write_text((fleet_html_page if fleet else html_page)(summary, pngs), encoding="utf-8")
    return page
