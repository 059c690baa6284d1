"""Issue 6: what the store's checks (checksums, settings fingerprints, verification, fsync, lock) cost the search.

Runs, in one invocation and alternating, the code of two source trees (by
default the commit before the checks, checked out at ``--old``, and this
tree) on the same machine:

1. *store only*: a search store of 3200 chunks of 200 pairs (the full
   search's layout) written chunk by chunk and then read back for assembly,
   with synthetic success counts: the whole bookkeeping cost of the full
   search, with no simulation;
2. *end to end*: ``run_search`` on a uniform sample of ``--sample`` pairs over
   the paper's grid, chunks of 200.

The full search's cost is the simulation (about an hour on 2 cores,
``benchmarks/test_bench_search.py``), so the checks' share of it is the
store-only difference divided by that time.

Run: ``python benchmarks/ab_store_checks.py --old /work/ref/src --new src``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import textwrap

STORE_ONLY = textwrap.dedent("""
    import json, sys, tempfile, time
    from pathlib import Path
    import numpy as np
    from slipadapt.results.chunkstore import ChunkStore
    from slipadapt.experiments import search as s
    n_chunks, per = int(sys.argv[1]), 200
    pairs = np.arange(n_chunks * per, dtype=np.int64)
    manifest = s._manifest(pairs, None, 0, per, s.Interpretation(), s.SLIPParams(), s.Grid(), "euler")
    root = Path(tempfile.mkdtemp(dir=sys.argv[2])) / "chunks"
    kw = {}
    if hasattr(s, "CHUNK_DTYPES"):
        kw = dict(columns=s.CHUNK_DTYPES, expected=lambda c: {"pair": pairs[c * per:(c + 1) * per]})
    t0 = time.perf_counter()
    store = ChunkStore(root, manifest, **kw)
    rng = np.random.default_rng(0)
    for c in range(n_chunks):
        store.write(c, {"pair": pairs[c * per:(c + 1) * per], "successes": rng.integers(0, 1600, per).astype(np.int32)})
    t1 = time.perf_counter()
    if hasattr(store, "verify"):
        store.verify(n_chunks)
    t2 = time.perf_counter()
    got = [store.read(c) for c in range(n_chunks)]
    t3 = time.perf_counter()
    print(json.dumps({"write": t1 - t0, "verify": t2 - t1, "read": t3 - t2}))
""")

END_TO_END = textwrap.dedent("""
    import json, sys, tempfile, time
    from pathlib import Path
    from slipadapt.experiments.search import run_search, compute_chunk
    from slipadapt.model.grid import Grid
    import numpy as np
    from slipadapt.model.interpretation import DEFAULT
    from slipadapt.model.params import SLIPParams
    compute_chunk(np.arange(2), DEFAULT.to_dict(), SLIPParams().to_dict(), Grid().to_dict())  # compile
    out = Path(tempfile.mkdtemp(dir=sys.argv[2]))
    t0 = time.perf_counter()
    run_search(out, sample=int(sys.argv[1]), seed=3, chunk_pairs=200)
    print(json.dumps({"seconds": time.perf_counter() - t0}))
""")


def run(code: str, src: str, arg: int, scratch: str) -> dict:
    env = dict(os.environ, PYTHONPATH=os.path.abspath(src))
    r = subprocess.run([sys.executable, "-c", code, str(arg), scratch], capture_output=True, text=True, env=env,
                       check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", required=True, help="src/ of the tree before the checks")
    ap.add_argument("--new", default="src", help="src/ of the tree with the checks")
    ap.add_argument("--chunks", type=int, default=3200)
    ap.add_argument("--sample", type=int, default=3000)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--search-hours", type=float, default=1.0,
                    help="the full search's time on this machine, h (benchmarks/test_bench_search.py)")
    args = ap.parse_args()
    results = {"store": {"old": [], "new": []}, "search": {"old": [], "new": []}}
    with tempfile.TemporaryDirectory() as scratch:
        for r in range(args.rounds):
            order = ("old", "new") if r % 2 == 0 else ("new", "old")  # neither side always goes first
            for tag in order:
                src = args.old if tag == "old" else args.new
                results["store"][tag].append(run(STORE_ONLY, src, args.chunks, scratch))
            for tag in order:
                src = args.old if tag == "old" else args.new
                results["search"][tag].append(run(END_TO_END, src, args.sample, scratch)["seconds"])
    store = {t: min(sum(r.values()) for r in results["store"][t]) for t in ("old", "new")}
    search = {t: min(results["search"][t]) for t in ("old", "new")}
    extra = store["new"] - store["old"]
    print(json.dumps(results, indent=1))
    print(f"store only, {args.chunks} chunks (write + verify + read, best of {args.rounds}): "
          f"old {store['old']:.2f} s, new {store['new']:.2f} s, +{extra:.2f} s "
          f"= {100 * extra / (args.search_hours * 3600):.2f}% of a {args.search_hours:g} h full search")
    ratios = [n / o for o, n in zip(results["search"]["old"], results["search"]["new"])]
    print(f"run_search, {args.sample} sampled pairs (best of {args.rounds}): old {search['old']:.1f} s, "
          f"new {search['new']:.1f} s ({100 * (search['new'] / search['old'] - 1):+.1f}%); new/old per round: "
          f"{', '.join(f'{x:.3f}' for x in ratios)}")


if __name__ == "__main__":
    main()
