"""Issue 16's explorer, without a browser: the payload holds exactly the stored results, the featured
lifetimes are the lifetimes ``slipadapt lifetime`` runs, the page loads nothing from outside, and
``slipadapt explore`` refuses what it cannot use with one line and writes nothing."""

import html.parser
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from slipadapt.model.interpretation import DEFAULT, Interpretation
from slipadapt.model.params import SLIPParams
from slipadapt.model.rules import RuleSet
from slipadapt.model.status import LifetimeEnd
from slipadapt.results.combine import load_combinations
from slipadapt.results.search import load_search, pair_rules
from slipadapt.results.study_dir import EXPLORER, SEARCH_DIR, SWEEP_DIRS
from slipadapt.results.sweep import load_sweep
from slipadapt.simulation.lifetime import run_lifetime
from slipadapt.study import explorer_data as data
from slipadapt.study.explore import Disagreement, build_payload

SCRIPT = [sys.executable, "-m", "slipadapt"]


def run(*args):
    return subprocess.run([*SCRIPT, *map(str, args)], capture_output=True, text=True)


def page_payload(path):
    """The payload and the pool as the page carries them."""
    text = path.read_text(encoding="utf-8")
    core = re.search(r'<script type="application/json" id="payload">(.*?)</script>', text, re.S).group(1)
    pool = re.search(r'<script type="application/json" id="pool">(.*?)</script>', text, re.S).group(1)
    return json.loads(core), json.loads(pool)


@settings(max_examples=60, deadline=None)
@given(hnp.arrays(np.uint8, hnp.array_shapes(max_dims=2, max_side=37), elements=st.integers(0, 3)))
def test_outcome_codes_round_trip(codes):
    block = data.packed_codes(codes)
    assert np.array_equal(data.unpacked(block), codes)
    assert len(block["data"]) <= 4 * ((codes.size + 3) // 4 + 2) // 3 + 4


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(sorted(data.DTYPES)), st.data())
def test_packed_blocks_round_trip(dtype, draw):
    kind = np.dtype(data.DTYPES[dtype])
    elements = (st.floats(width=8 * kind.itemsize, allow_nan=False) if kind.kind == "f"
                else st.integers(np.iinfo(kind).min, np.iinfo(kind).max))
    a = draw.draw(hnp.arrays(kind, hnp.array_shapes(max_dims=2, max_side=20), elements=elements))
    assert np.array_equal(data.unpacked(data.packed(a, dtype)), a)


def test_codes_above_three_are_refused():
    with pytest.raises(ValueError):
        data.packed_codes(np.array([0, 4]))


def test_the_page_holds_every_stored_map_and_count(explorer_study):
    payload, pool = page_payload(explorer_study / EXPLORER)
    for parameter, directory in SWEEP_DIRS.items():
        sweep = load_sweep(explorer_study / directory)
        block = payload["sweeps"][parameter]
        assert block["rules"] == [str(r) for r in sweep.rules]
        assert block["successes"] == sweep.successes.tolist()
        assert block["rank"] == sweep.positions().tolist()
        assert np.array_equal(data.unpacked(block["end"]), sweep.end)
        assert np.array_equal(data.unpacked(pool[block["episodes"]]), sweep.episodes)
        final = sweep.alpha if parameter == "angle" else sweep.stiffness
        assert np.array_equal(data.unpacked(pool[block["final"]]), final.astype(np.float32))
    comb = load_combinations(explorer_study / "combine")
    assert len(payload["combine"]) == len(comb.combinations) == 50
    for row, c, end in zip(payload["combine"], comb.combinations, comb.end):
        assert (row["angle_rule"], row["stiffness_rule"], row["successes"]) == (str(c.angle_rule),
                                                                              str(c.stiffness_rule), c.successes)
        assert np.array_equal(data.unpacked(row["end"]), end)
    search = load_search(explorer_study / SEARCH_DIR)
    table = data.unpacked(pool[payload["search"]["table"]]).ravel()
    searched = table != data.NOT_SEARCHED
    assert searched.sum() == search.pair.size == 400
    assert np.array_equal(np.flatnonzero(searched), search.pair)
    assert np.array_equal(table[search.pair], search.successes)
    best = payload["search"]["best"]
    assert len(best) == 100
    for n, row in enumerate(best[:search.top_end.shape[0]]):
        assert np.array_equal(data.unpacked(row["end"]), search.top_end[n])
    for row in best:
        assert row["successes"] == int(table[row["pair"]])
        assert (row["angle_rule"], row["stiffness_rule"]) == tuple(map(str, pair_rules(row["pair"])))


def _lifetime_of(payload, pool, key, start):
    block = payload["lifetimes"][key]
    episodes = data.unpacked(pool[block["episodes"]]).astype(int)
    lo, n = int(episodes[:start].sum()), int(episodes[start])
    return {name: data.unpacked(pool[block[name]])[lo:lo + n] for name in ("alpha", "stiffness", "distance",
                                                                           "stable")}


def test_featured_lifetimes_are_the_lifetimes_run_one_by_one(explorer_study):
    payload, pool = page_payload(explorer_study / EXPLORER)
    rules = [str(r) for r in load_sweep(explorer_study / SWEEP_DIRS["angle"]).rules]
    alpha, k = payload["grid"]["alpha"], payload["grid"]["stiffness"]
    rng = np.random.default_rng(16)
    keys = sorted(payload["lifetimes"])
    assert any(key.startswith("angle/") for key in keys) and any(key.startswith("pair/") for key in keys)
    for key in keys:
        parts = key.split("/")
        angle = rules[int(parts[1])] if parts[0] in ("angle", "pair") else None
        stiffness = rules[int(parts[-1])] if parts[0] in ("stiffness", "pair") else None
        for start in rng.choice(len(alpha) * len(k), 3, replace=False):
            a0, k0 = alpha[start // len(k)], k[start % len(k)]
            life = run_lifetime(a0, k0, angle, stiffness)
            shown = _lifetime_of(payload, pool, key, int(start))
            assert np.array_equal(shown["alpha"], life.column("alpha_deg"))
            assert np.array_equal(shown["stiffness"], life.column("stiffness"))
            assert np.array_equal(shown["distance"], life.column("distance"))
            assert np.array_equal(shown["stable"], life.column("stable") == 1.0)


def test_the_featured_learners_include_the_best_and_the_papers(explorer_study):
    payload, _ = page_payload(explorer_study / EXPLORER)
    for parameter in ("angle", "stiffness"):
        ranks = payload["sweeps"][parameter]["rank"]
        best = {i for i, r in enumerate(ranks) if r <= 10}
        held = {int(key.split("/")[1]) for key in payload["lifetimes"] if key.startswith(parameter + "/")}
        assert best <= held
        assert {int(i) for i in payload["sweeps"][parameter]["paper"]} <= held
        assert len(payload["sweeps"][parameter]["paper"]) == 5


def test_the_page_loads_nothing_from_outside(explorer_study):
    text = (explorer_study / EXPLORER).read_text(encoding="utf-8")

    class Tags(html.parser.HTMLParser):
        links, csp, scripts = [], None, 0

        def handle_starttag(self, tag, attrs):
            attrs = dict(attrs)
            Tags.scripts += tag == "script"
            for name in ("src", "href", "action", "data"):
                if attrs.get(name):
                    self.links.append((tag, attrs[name]))
            if tag == "meta" and attrs.get("http-equiv") == "Content-Security-Policy":
                Tags.csp = attrs["content"]

    parser = Tags()
    parser.feed(text)
    assert Tags.csp is not None and "default-src 'none'" in Tags.csp and "connect-src data: blob:" in Tags.csp
    assert not [link for link in parser.links if re.match(r"(?i)(https?:)?//", link[1])], parser.links
    assert {tag for tag, _ in parser.links} <= {"a"}
    assert Tags.scripts == 4  # Plotly, the payload, the explorer, the pool


def test_the_report_links_to_the_explorer_and_the_animations(explorer_study):
    page = (explorer_study / "report.html").read_text(encoding="utf-8")
    assert 'href="explorer.html"' in page
    assert 'href="fig5/fig5A.gif"' in page
    assert "[the explorer" in (explorer_study / "report.md").read_text(encoding="utf-8")


def test_lifetime_options_give_the_stored_reading_back(tmp_path):
    interp = DEFAULT.replace(zero_delta=DEFAULT.zero_delta.__class__["HOLD"], alpha_min=15.0, max_episodes=40,
                             eq1_denominator=DEFAULT.eq1_denominator.__class__["ABS"])
    params = SLIPParams(mass=70.0, vx0=4.5)
    opts = data.lifetime_options(interp, params, "exact")
    rule = "Increase, Unfixed, Fixed, 0.67, 0.23"
    r = run("lifetime", "--alpha", "60", "--stiffness", "20000", "--angle-rule", rule, *opts, "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert Interpretation.from_dict(out["interpretation"]) == interp
    life = run_lifetime(60.0, 20000.0, RuleSet.parse(rule), None, interp, params, integrator="exact")
    assert out["episodes"] == life.episodes and out["outcome"] == life.end.label
    assert data.lifetime_options(DEFAULT, SLIPParams(), "euler") == []


def test_a_disagreeing_search_is_refused(explorer_study, monkeypatch):
    import slipadapt.simulation.engine as engine

    original = engine.run_lifetimes

    def altered(learner, first, interp, **kw):
        out = original(learner, first, interp, **kw)
        if not kw.get("logs"):  # the search's maps, not the featured lifetimes
            out.end[0, :] = int(LifetimeEnd.EXHAUSTED)
        return out

    monkeypatch.setattr(engine, "run_lifetimes", altered)
    with pytest.raises(Disagreement, match="run the search again"):
        build_payload(explorer_study)


def test_a_disagreeing_store_is_refused(explorer_study, monkeypatch, tmp_path):
    from slipadapt.study import explore as module

    real = module._logs

    def altered(pairs, first, interp):
        results = real(pairs, first, interp)
        end, episodes, log = results[0]
        end = end.copy()
        end[0] = int(LifetimeEnd.UNSUITABLE) if end[0] != int(LifetimeEnd.UNSUITABLE) else 0
        return [(end, episodes, log), *results[1:]]

    monkeypatch.setattr(module, "_logs", altered)
    with pytest.raises(Disagreement, match="differ from the stored ones at 1 start"):
        build_payload(explorer_study)


def test_explore_writes_the_page_and_says_how_big(explorer_study, tmp_path):
    import shutil

    study = tmp_path / "study"
    shutil.copytree(explorer_study, study)
    r = run("explore", "--out", study, "--lifetimes", "2", "--search-maps", "5", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    page = study / EXPLORER
    assert out["bytes"] == page.stat().st_size
    payload, _ = page_payload(page)
    assert len(payload["search"]["best"]) == 5
    assert len([k for k in payload["lifetimes"] if k.startswith("angle/")]) <= 2 + 5


def test_every_optional_study_has_its_section(explorer_study):
    payload, _ = page_payload(explorer_study / EXPLORER)
    sections = payload["sections"]
    assert [c["name"] for c in sections["robustness"]["conditions"]] == ["paper", "exact"]
    assert {c["family"] for c in sections["environment"]["conditions"]} >= {"roughness", "step", "wear"}
    assert [(r["family"], r["method"]) for r in sections["learners"]["rows"]] == [("paper", "random")]
    assert all(0 <= r["held_out"] <= 100 for r in sections["learners"]["rows"])
    gaits = sections["gaits"]
    assert len(gaits["alpha"]) == len(gaits["stiffness"]) == 12
    assert gaits["summary"]["with_stable_gait"] == int((data.unpacked(gaits["n_stable"]) > 0).sum())


@pytest.mark.parametrize("make, args, message", [
    (lambda p: None, ["--out", "DIR"], "is not a directory written by `slipadapt reproduce`"),
    (lambda p: p.mkdir(), ["--out", "DIR"], "holds no stored results of a `slipadapt reproduce` run"),
    (lambda p: (p.mkdir(), (p / "baseline").mkdir()), ["--out", "DIR"], "is not a finished `slipadapt reproduce`"),
    (lambda p: p.mkdir(), ["--out", "DIR", "--lifetimes", "-1"], "--lifetimes"),
    (lambda p: p.mkdir(), ["--out", "DIR", "--lifetimes", "101"], "--lifetimes"),
    (lambda p: p.mkdir(), ["--out", "DIR", "--search-maps", "1.5"], "--search-maps"),
    (lambda p: p.write_text("x"), ["--out", "DIR"], "--out"),
])
def test_bad_options_give_one_line_and_write_nothing(tmp_path, make, args, message):
    where = tmp_path / "d"
    make(where)
    before = sorted(str(p) for p in tmp_path.rglob("*"))
    r = run("explore", *[str(where) if a == "DIR" else a for a in args])
    assert r.returncode == 2 and message in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert "Traceback" not in r.stderr
    assert sorted(str(p) for p in tmp_path.rglob("*")) == before


def test_a_directory_that_cannot_be_written_is_refused_before_any_work(explorer_study, tmp_path, monkeypatch):
    import shutil

    from slipadapt.results.store import StorageError
    from slipadapt.study import explore as module

    copy = tmp_path / "study"
    shutil.copytree(explorer_study, copy)
    (copy / EXPLORER).unlink()
    calls = []
    monkeypatch.setattr(module, "build_payload", lambda *a, **k: calls.append(a))

    def refuse(self, *a, **k):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(Path, "touch", refuse)
    with pytest.raises(StorageError, match="cannot write into .*: Permission denied"):
        module.explore(copy)
    assert calls == [] and not (copy / EXPLORER).exists()


def test_an_unwritable_directory_is_refused_before_any_work(explorer_study, tmp_path):
    import shutil

    copy = tmp_path / "ro"
    shutil.copytree(explorer_study, copy)
    (copy / EXPLORER).unlink()
    copy.chmod(0o500)
    try:
        r = run("explore", "--out", copy)
        if r.returncode == 0:
            pytest.skip("running as a user who may write anywhere")
        assert r.returncode == 2 and r.stderr.count("\n") == 1 and "cannot write into" in r.stderr
        assert not (copy / EXPLORER).exists()
    finally:
        copy.chmod(0o700)


def test_the_commands_defaults_are_the_jobs():
    from slipadapt.cli.commands import explore as command
    from slipadapt.study import explore as module

    defaults = {p.name: p.default for p in command.params}
    assert defaults["lifetimes"] == module.LIFETIMES and defaults["search_maps"] == module.SEARCH_MAPS
    assert f"search's {module.SEARCH_LIFETIMES} best" in next(p.help for p in command.params if p.name == "lifetimes")
