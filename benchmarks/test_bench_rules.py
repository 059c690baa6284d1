"""Issue 5: a user's rule (a rule file, compiled by numba, called through a function pointer) against a
built-in rule set: the 1600-start success map of the same rule, once compiled (target: at most 2×).

The user's rule is the paper's best angle rule set written through the contract (tests/paper_rule.py),
so both compute the same lifetimes bit for bit and the times compare like with like. Each is timed
over several rounds, alternating, and the best round of each is compared.
Run: ``pytest benchmarks/test_bench_rules.py --benchmark-only -p no:cacheprovider -o addopts="" -s``.
"""

import sys
import time
from pathlib import Path

import numpy as np
import pytest

from slipadapt.experiments.success import success_map
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import DEFAULT, PAPER_LITERAL
from slipadapt.model.params import SLIPParams
from slipadapt.model.rules import RuleSet
from slipadapt.simulation.engine import FirstEpisodes
from slipadapt.simulation.userrule import load_rule_file

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from paper_rule import paper_rule_file  # noqa: E402

TOP_ANGLE = RuleSet.parse("Increase, Unfixed, Fixed, 0.67, 0.23")
ROUNDS = 7


@pytest.mark.parametrize("engine", ["lanes", "scalar"])
@pytest.mark.parametrize("reading", ["default", "literal"])
def test_user_rule_against_built_in(benchmark, tmp_path, reading, engine):
    interp = DEFAULT if reading == "default" else PAPER_LITERAL
    first = FirstEpisodes.run(Grid(), SLIPParams())
    rule = load_rule_file(str(paper_rule_file(tmp_path / "rule.py", TOP_ANGLE, None, interp)))

    def built_in():
        return success_map(TOP_ANGLE, interpretation=interp, first=first, engine=engine)

    def user():
        return success_map(rule=rule, interpretation=interp, first=first, engine=engine)

    a, b = built_in(), user()  # compile outside the timing
    np.testing.assert_array_equal(a.end, b.end)
    times = {"built_in": [], "user": []}

    def rounds():
        for _ in range(ROUNDS):
            for name, fn in (("built_in", built_in), ("user", user)):
                t0 = time.perf_counter()
                fn()
                times[name].append(time.perf_counter() - t0)

    benchmark.pedantic(rounds, rounds=1, iterations=1)
    best = {k: min(v) for k, v in times.items()}
    ratio = best["user"] / best["built_in"]
    benchmark.extra_info.update(best_seconds=best, ratio=ratio)
    print(f"\nsuccess map of {TOP_ANGLE} ({reading} reading, {engine} engine): "
          f"built-in {best['built_in'] * 1e3:.1f} ms, as a rule file {best['user'] * 1e3:.1f} ms: "
          f"{ratio:.2f}× (target <= 2×)")
