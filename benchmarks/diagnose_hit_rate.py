"""Hit rate of `diagnose axis` over generated cases, per hidden cause.

A hit: the hidden cause is named and its parameters are within 15 % (phases
within 0.15 rad). Also counted: the cause was the first finding, something
else was found too (an extra finding), and, for cases without a hidden
effect, any finding at all (a false alarm).

    python benchmarks/diagnose_hit_rate.py [--cases N] [--seed S] [--noise-factor K]
                                           [--scheduler ADDRESS|local] [--workers N]

--noise-factor scales the effort noise (default 1: every effect at least
about three times the noise); larger values show where identification fails.
The cases are drawn first, in one random sequence, then diagnosed as a batch
(deployer/batch.py: a local process pool by default, Dask with --scheduler), so
the table does not depend on where they ran.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import NamedTuple

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from deployer.batch import BatchError, BatchOptions  # noqa: E402
from validate.axis import diagnose_axis  # noqa: E402
from validate.synthetic import EFFECTS, NOISE, generate, make_case, within_tolerance  # noqa: E402


class Draw(NamedTuple):
    """One case: the hidden cause, its effect sizes, the seed of its data, the noise."""
    cause: str | None
    effects: dict[str, list[float]]
    seed: int
    noise: float


def draw(cause: str | None, rng: np.random.Generator, noise: float) -> Draw:
    """The next case of ``cause`` from ``rng``: the data seed first, then the effects."""
    seed = int(rng.integers(1 << 30))
    effects = {} if cause is None else {cause: list(rng.uniform(0.0, 1.0, EFFECTS[cause][0]))}
    return Draw(cause, effects, seed, noise)


def run_case(d: Draw) -> dict[str, bool]:
    """Generate one case, diagnose it, and score the outcome."""
    cause, seed, noise = d.cause, d.seed, d.noise
    case = make_case(d.effects)
    report, _, _ = diagnose_axis(generate(case.truth, seed=seed, noise=noise), case.nominal)
    findings = report["findings"]
    names = [f["cause"] for f in findings]
    if cause is None:
        return {"hit": not findings, "first": not findings, "extra": bool(findings),
                "holdout_gain": True}
    match = next((f for f in findings if f["cause"] == cause), None)
    hit = match is not None and within_tolerance(match["parameters"], case.expected(cause))
    return {
        "hit": hit,
        "first": bool(names) and names[0] == cause,
        "extra": any(n != cause for n in names),
        "holdout_gain": report["validation"]["gain"] > 0.0,
    }


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print a table; return 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=20, help="cases per cause (default 20)")
    parser.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
    parser.add_argument("--noise-factor", type=float, default=1.0,
                        help="multiply the effort noise by this (default 1)")
    BatchOptions.add_arguments(parser)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    rows = []
    start = time.perf_counter()
    total_hits = total = 0
    causes = [*EFFECTS, None]
    draws = [draw(cause, rng, NOISE * args.noise_factor) for cause in causes for _ in range(args.cases)]
    try:
        every = BatchOptions.from_args(args).run(run_case, draws)
    except BatchError as exc:
        print(f"diagnose_hit_rate: {exc}", file=sys.stderr)
        return 2
    for k, cause in enumerate(causes):
        scores = every[k * args.cases:(k + 1) * args.cases]
        count = {key: sum(s[key] for s in scores) for key in scores[0]}
        rows.append((cause or "(none: no finding expected)", count))
        total_hits += count["hit"]
        total += len(scores)
    n = args.cases
    print(f"effort noise {NOISE * args.noise_factor:g} (x{args.noise_factor:g}), {n} cases per cause")
    print(f"{'hidden cause':30s} {'hit':>7s} {'first':>7s} {'extra':>7s} {'val>0':>7s}")
    for name, count in rows:
        print(f"{name:30s} {count['hit']:>3d}/{n:<3d} {count['first']:>3d}/{n:<3d} "
              f"{count['extra']:>3d}/{n:<3d} {count['holdout_gain']:>3d}/{n:<3d}")
    print(f"{'overall hit rate':30s} {100.0 * total_hits / total:6.1f} %   "
          f"({total} cases, {time.perf_counter() - start:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
