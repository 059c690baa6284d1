"""Issue 12: time the default robustness study (every condition, 10 seeds, the default reading) on the paper's grid.

Run: ``python benchmarks/bench_robustness.py --out /tmp/robustness [--conditions …] [--readings …] [--seeds N]
[--workers N]``.
Prints the seconds of each (reading, condition) and the total, and the
verdict; the directory is resumable, so a rerun reuses finished sweeps (and
then times only what was left).
"""

from __future__ import annotations

import argparse
import json
import platform
import time

from slipadapt.experiments.robustness import run_robustness
from slipadapt.model.conditions import CONDITIONS, DEFAULT_READINGS, parse_conditions, parse_readings


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--conditions", default=",".join(CONDITIONS))
    ap.add_argument("--readings", default=DEFAULT_READINGS)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args()
    t0 = time.perf_counter()
    result = run_robustness(args.out, parse_conditions(args.conditions), parse_readings(args.readings),
                            progress=True, seeds=args.seeds, workers=args.workers)
    print(f"{platform.processor() or platform.machine()}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    for name, s in result["seconds"].items():
        print(f"  {name:<24} {s:8.1f} s")
    print(f"wall {time.perf_counter() - t0:.1f} s")
    print(json.dumps(result["verdict"], indent=1, ensure_ascii=False))


if __name__ == "__main__":
    main()
