"""Hit rate of `diagnose axis` on closed-loop logs drawn from a family of generators.

    python benchmarks/diagnose_hit_rate.py [--set tuning|heldout|both] [--cases N]
                                           [--workers N] [--scheduler ADDRESS|local]
                                           [--json OUT.json]
    python benchmarks/diagnose_hit_rate.py --floor [--cases N]   # item 1: residual vs noise floor

The cases come from validate/family.py: a discrete-time simulation of an axis
(a rotating arm, or a lead screw) under its controller, with the sample rate,
encoder resolution, effort noise, dead time, controller structure and gains,
effort limit, trajectory and the hidden effects' sizes (5-50 % of the dominant
effort term) drawn per case. Case i of a set hides, by i mod 20: nothing (0, 1),
one cause (2-10: the nine causes in turn) or two (11-19: the nine causes in turn,
each with another drawn from the case's seed).

The seeds are frozen and were written down before the method was tuned:

- TUNING: family "tuning" (arm, PID, multisine or trapezoid moves), seeds 1000-1399.
  The method may be developed and tuned on these.
- HELDOUT: family "heldout" (also lead screws, cascade and open-loop rigs, S-curve,
  sweep and chirp trajectories, process noise, effort quantisation, a current-loop
  lag, stiction, a wider noise range), seeds 5000000-5000399. Only ever run as a
  whole, for the figures of the docs; never looked at case by case.

A hidden effect is a hit when it is named and sized (validate/scoring.py: the
correction within 20 %, gravity phase within 0.02 rad, delay within 2 samples).
A case is a hit when all its hidden effects are. A false alarm is any finding on a
case that hides nothing. The target: 95 % of the held-out cases whose effects are
all at least 10 % are hits, and no false alarm.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from deployer.batch import BatchError, BatchOptions  # noqa: E402
from validate.axis import diagnose_axis  # noqa: E402
from validate.family import CAUSES, draw_case  # noqa: E402
from validate.scoring import extra_findings, score_effect  # noqa: E402

#: The frozen seeds: (family, first seed, number of cases).
SETS = {"tuning": ("tuning", 1000, 400), "heldout": ("heldout", 5_000_000, 400)}
TARGET_MAGNITUDE = 0.10


class Plan(NamedTuple):
    """One case to draw: its family, seed and hidden causes (and fixed rate/resolution)."""
    family: str
    seed: int
    causes: tuple[str, ...]
    rate: float | None = None
    resolution: float | None = None


def plan(set_name: str, index: int) -> Plan:
    """Case ``index`` of a frozen set."""
    family, first, _ = SETS[set_name]
    seed = first + index
    k = index % 20
    if k < 2:
        return Plan(family, seed, ())
    if k < 11:
        return Plan(family, seed, (CAUSES[k - 2],))
    first_cause = CAUSES[k - 11]
    others = [c for c in CAUSES if c != first_cause]
    second = others[int(np.random.default_rng([seed, 7]).integers(len(others)))]
    return Plan(family, seed, (first_cause, second))


def _floor(case, selection, states) -> float:
    """The effort noise in the band the tool compares in, on its fit samples."""
    try:
        from validate.conditioning import conditioned_like
    except ImportError:          # a tool that compares raw samples: the raw noise
        noise = case.sim.noise
    else:
        noise = conditioned_like(states, case.sim.noise)
    mask = selection.fit_mask
    return float(np.sqrt(np.mean(noise[mask] ** 2))) if mask.any() else math.nan


def run_case(p: Plan) -> dict[str, Any]:
    """Draw, diagnose and score one case."""
    case = draw_case(p.family, p.seed, p.causes, rate=p.rate, resolution=p.resolution)
    start = time.process_time()
    try:
        report, selection, states = diagnose_axis(case.data, case.nominal)
    except Exception as exc:   # noqa: BLE001 - a refusal or a crash is a miss, recorded
        return {"plan": list(p), "error": f"{type(exc).__name__}: {exc}", "meta": case.meta,
                "effects": [{"cause": e.cause, "kind": e.kind, "magnitude": e.magnitude}
                            for e in case.effects], "scores": [], "extra": [], "findings": []}
    cpu = time.process_time() - start
    scores = [score_effect(e, case, report) for e in case.effects]
    return {
        "plan": list(p), "meta": case.meta, "cpu": cpu,
        "effects": [{"cause": e.cause, "kind": e.kind, "magnitude": e.magnitude} for e in case.effects],
        "scores": [{"cause": s.cause, "named": s.named, "sized": s.sized, "hit": s.hit,
                    "errors": s.errors, "holdout_gain": s.holdout_gain} for s in scores],
        "extra": extra_findings(case, report),
        "findings": [{"cause": f["cause"], "gain": f["gain"],
                      "holdout_gain": f["evidence"].get("holdout_gain"),
                      "parameters": f["parameters"],
                      "uncertainty": f.get("uncertainty")} for f in report["findings"]],
        "nominal_rms": report["nominal"]["rms"],
        "floor": _floor(case, selection, states) if not case.effects else None,
        "truth": {e.cause: e.truth for e in case.effects},
    }


def _pct(n: int, d: int) -> str:
    return f"{n:>4d}/{d:<4d} {100.0 * n / d:5.1f} %" if d else f"{'-':>10s}       "


def summarise(name: str, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Print the set's tables; return the headline figures."""
    print(f"\n== {name}: {len(rows)} cases ==")
    big = [r for r in rows if r["effects"] and all(e["magnitude"] >= TARGET_MAGNITUDE
                                                    for e in r["effects"])]
    small = [r for r in rows if r["effects"] and r not in big]
    clean = [r for r in rows if not r["effects"]]

    def case_hit(r):
        return bool(r["scores"]) and all(s["hit"] for s in r["scores"])

    print(f"{'hidden cause (effects >= 10 %)':34s} {'alone: hit':>17s} {'with another: hit':>19s}"
          f" {'named':>8s} {'held-out gain > 0.2':>20s}")
    for cause in CAUSES:
        alone = [r for r in big if len(r["effects"]) == 1 and r["effects"][0]["cause"] == cause]
        paired = [r for r in big if len(r["effects"]) == 2 and cause in [e["cause"] for e in r["effects"]]]
        scores = [s for r in alone + paired for s in r["scores"] if s["cause"] == cause]
        hit_alone = sum(1 for r in alone for s in r["scores"] if s["cause"] == cause and s["hit"])
        hit_pair = sum(1 for r in paired for s in r["scores"] if s["cause"] == cause and s["hit"])
        named = sum(s["named"] for s in scores)
        hold = sum(1 for s in scores if s["hit"] and (s["holdout_gain"] or 0.0) > 0.2)
        hits = sum(s["hit"] for s in scores)
        print(f"{cause:34s} {_pct(hit_alone, len(alone))} {_pct(hit_pair, len(paired)):>19s} "
              f"{named:>3d}/{len(scores):<4d} {hold:>7d}/{hits:<4d} of hits")
    errors = [r for r in rows if "error" in r]
    hits_big = sum(case_hit(r) for r in big)
    hits_small = sum(case_hit(r) for r in small)
    alarms = [r for r in clean if r["findings"]]
    extra = sum(bool(r["extra"]) for r in big)
    max_gain = max((f["gain"] for r in clean for f in r["findings"]), default=0.0)
    print(f"{'cases, effects all >= 10 %':34s} {_pct(hits_big, len(big))}   (extra findings in "
          f"{extra}, refused or failed {sum(1 for r in big if 'error' in r)})")
    print(f"{'cases with an effect < 10 %':34s} {_pct(hits_small, len(small))}")
    print(f"{'clean cases: false alarms':34s} {_pct(len(alarms), len(clean))}   (largest gain "
          f"{max_gain:.3f}; {', '.join(sorted({f['cause'] for r in alarms for f in r['findings']})) or '-'})")
    ratios = [r["nominal_rms"] / r["floor"] for r in clean if r.get("floor")]
    if ratios:
        print(f"{'clean cases: residual / noise floor':34s} median {np.median(ratios):.2f}, "
              f"90 % {np.percentile(ratios, 90):.2f}, max {max(ratios):.2f}")
    print("parameter errors of the hits and misses that were named (error / tolerance; "
          "<= 1 passes): median, 90 %")
    for cause in CAUSES:
        vals = [v for r in big for s in r["scores"] if s["cause"] == cause and s["named"]
                for v in s["errors"].values()]
        if vals:
            print(f"  {cause:32s} {np.median(vals):6.2f} {np.percentile(vals, 90):6.2f}")
    if errors:
        print(f"refused or failed: {len(errors)} ({errors[0]['error'][:100]})")
    return {"cases_10": len(big), "hit_rate_10": hits_big / len(big) if big else None,
            "false_alarms": len(alarms), "clean": len(clean), "max_clean_gain": max_gain}


def floor_sweep(args: argparse.Namespace) -> int:
    """Item 1's acceptance: on data of the nominal model, the residual over the noise floor."""
    rates = (500.0, 1000.0, 2000.0, 4000.0)
    resolutions = (1e-5, 1e-4, 1e-3)
    plans = [Plan("tuning", 90_000 + 100 * i + k, (), rate=fs, resolution=res)
             for i, (fs, res) in enumerate((fs, res) for fs in rates for res in resolutions)
             for k in range(args.cases)]
    rows = BatchOptions.from_args(args).run(run_case, plans)
    print(f"residual / effort-noise floor on nominal data ({args.cases} cases each): median (max)")
    print(f"{'rate':>8s} " + " ".join(f"{res:>14.0e}" for res in resolutions))
    worst = 0.0
    for fs in rates:
        cells = []
        for res in resolutions:
            vals = [r["nominal_rms"] / r["floor"] for r, p in zip(rows, plans)
                    if p.rate == fs and p.resolution == res and r.get("floor")]
            worst = max(worst, max(vals, default=math.nan))
            cells.append(f"{np.median(vals):6.2f} ({max(vals):5.2f})" if vals else f"{'-':>14s}")
        print(f"{fs:>6.0f}Hz " + " ".join(f"{c:>14s}" for c in cells))
    print(f"worst {worst:.2f} (acceptance: 2)")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print the tables; return 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", choices=("tuning", "heldout", "both"), default="tuning")
    parser.add_argument("--cases", type=int, default=None,
                        help="the first N cases of each set (default: all 400; --floor: 3 per cell)")
    parser.add_argument("--floor", action="store_true",
                        help="residual vs effort-noise floor on nominal data over rates and encoders")
    parser.add_argument("--json", metavar="OUT.json", help="write every case's outcome")
    BatchOptions.add_arguments(parser)
    args = parser.parse_args(argv)
    if args.floor:
        args.cases = args.cases or 3
        return floor_sweep(args)
    names = ("tuning", "heldout") if args.set == "both" else (args.set,)
    start = time.perf_counter()
    out: dict[str, Any] = {}
    for name in names:
        count = SETS[name][2] if args.cases is None else min(args.cases, SETS[name][2])
        try:
            rows = BatchOptions.from_args(args).run(run_case, [plan(name, i) for i in range(count)])
        except BatchError as exc:
            print(f"diagnose_hit_rate: {exc}", file=sys.stderr)
            return 2
        out[name] = {"summary": summarise(name, rows), "cases": rows}
    print(f"\n({time.perf_counter() - start:.0f} s)")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1, default=float) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
