"""Benchmark: falsification against uniform random sampling of the same budget, over several seeds.

For each campaign seed, the 2022 ConOps blackout campaign (scenarios/campaigns/
conops2022_blackout_cola.yaml, only the seed changed) is searched twice with the same budget of
simulations: uniform random sampling (the campaign's first BUDGET runs) and ``falsify`` with the
``both_active_margin_s`` objective. Reported per seed: which random runs had two deputies, the
first falsify evaluation that had them, and the best margin falsify reached. The test
(tests/campaign/test_falsify.py) checks the shipped seed; this shows how it goes on others.

Run: .venv/bin/python benchmarks/bench_falsify.py [--budget 40] [--seeds 7 8 9] [--workers 2]
"""
from __future__ import annotations

import argparse
import json
import re
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGN = ROOT / "scenarios" / "campaigns" / "conops2022_blackout_cola.yaml"


def main() -> None:
    from visors_logic.campaign import falsify
    from visors_logic.campaign.executor import make
    from visors_logic.campaign.model import load_campaign
    from visors_logic.campaign.sampling import latent, scenario

    ap = argparse.ArgumentParser()
    ap.add_argument("--budget", type=int, default=40)
    ap.add_argument("--seeds", type=int, nargs="+", default=[7, 8, 9, 10, 11])
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args()
    text = CAMPAIGN.read_text(encoding="utf-8")
    text = text.replace("base: ../", f"base: {ROOT}/scenarios/").replace("spec: ../../spec", f"spec: {ROOT}/spec")
    ex = make(args.workers, None)
    rows = []
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for seed in args.seeds:
                path = Path(tmp) / f"seed{seed}.yaml"
                path.write_text(re.sub(r"\nseed: \d+", f"\nseed: {seed}", text), encoding="utf-8")
                c = load_campaign(path)
                rand: list[dict] = []
                ex.run(((str(c.spec_dir), scenario(c, latent(c, i), i), i, {}) for i in range(args.budget)),
                       rand.append)
                hits = sorted(r["index"] for r in rand if r["outcome"] == "both_active")
                found = falsify.search(c, "both_active_margin_s", args.budget, ex=ex)
                first = next((e.n for e in found.history if e.record["outcome"] == "both_active"), None)
                row = {"seed": seed, "budget": args.budget, "random_runs_with_two_deputies": hits,
                       "falsify_first_two_deputies_at": first, "falsify_best_margin_s": found.best.objective}
                rows.append(row)
                print(json.dumps(row), flush=True)
    finally:
        ex.close()
    r = sum(bool(x["random_runs_with_two_deputies"]) for x in rows)
    f = sum(x["falsify_first_two_deputies_at"] is not None for x in rows)
    print(f"budget {args.budget}: random sampling found two deputies for {r}/{len(rows)} seeds, "
          f"falsify for {f}/{len(rows)}")


if __name__ == "__main__":
    main()
