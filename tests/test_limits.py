"""Valid ranges and work limits (slipadapt.model.limits, docs/limits.md): each bound is where it says."""

import math
import re
from pathlib import Path

import click
import numpy as np
import pytest

from slipadapt.cli import main
from slipadapt.cli.commands import cli
from slipadapt.cli.options import Number
from slipadapt.errors import InputError
from slipadapt.experiments.distributed import check_scheduler_address
from slipadapt.model import limits, paper
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import DEFAULT, PAPER_LITERAL, Interpretation
from slipadapt.model.params import SLIPParams
from slipadapt.model.rules import AMOUNTS, RuleSet, all_rule_sets

DOC = (Path(__file__).resolve().parents[1] / "docs" / "limits.md").read_text()
RANGES = {name: r for name, r in vars(limits).items() if isinstance(r, limits.Range)}


def outside_and_inside(r: limits.Range):
    """Pairs (just outside, just inside) at each bound of ``r``."""
    if r.integer:
        return [(int(r.lo) - 1, int(r.lo)), (int(r.hi) + 1, int(r.hi))]
    lo_in = np.nextafter(r.lo, math.inf) if r.lo_open else r.lo
    lo_out = r.lo if r.lo_open else np.nextafter(r.lo, -math.inf)
    hi_in = np.nextafter(r.hi, -math.inf) if r.hi_open else r.hi
    hi_out = r.hi if r.hi_open else np.nextafter(r.hi, math.inf)
    return [(float(lo_out), float(lo_in)), (float(hi_out), float(hi_in))]


@pytest.mark.parametrize("name", sorted(RANGES))
def test_each_range_rejects_just_outside_and_accepts_just_inside(name):
    r = RANGES[name]
    for outside, inside in outside_and_inside(r):
        assert r.check(inside) == inside
        with pytest.raises(InputError, match=re.escape(str(r))):
            r.check(outside)
    for bad in (math.nan, math.inf, -math.inf, "abc", None):
        with pytest.raises(InputError):
            r.check(bad)


@pytest.mark.parametrize("name", sorted(RANGES))
def test_the_cli_type_of_each_range_takes_ascii_numbers_only(name):
    r = RANGES[name]
    t = Number(r)
    for outside, inside in outside_and_inside(r):
        assert t.convert(repr(inside), None, None) == inside
        with pytest.raises(click.BadParameter):
            t.convert(repr(outside), None, None)
    for bad in ("nan", "inf", "١", "１", "1_0", "0x1", "", "1e5000" if not r.integer else "9" * 5000, True):
        with pytest.raises(click.BadParameter):
            t.convert(bad, None, None)


def test_integer_ranges_refuse_bools_and_floats():
    with pytest.raises(InputError):
        limits.GRID_SIDE.check(True)
    with pytest.raises(InputError):
        limits.GRID_SIDE.check(2.0)
    assert limits.GRID_SIDE.check(np.int64(40)) == 40


def test_parse_number_is_ascii_only():
    assert limits.parse_number(" 0.67 ") == 0.67 and limits.parse_number("+.5e1") == 5.0
    assert limits.parse_number("12", integer=True) == 12 and limits.parse_number("1.0", integer=True) is None
    for text in ("٠٫٦٧", "١٢", "１２", "1_0", "nan", "inf", "0x10", "1e", "", "e5", "1,5"):
        assert limits.parse_number(text) is None, text
    assert limits.parse_number("9" * 5000, integer=True) == math.inf


# ---------------------------------------------------------------- the paper's values


def test_the_papers_values_are_valid_everywhere():
    p, g = SLIPParams(), Grid()
    assert (p.mass, p.rest_length, p.gravity, p.dt, p.duration, p.y0, p.vx0) == (80.0, 1.0, 9.81, 0.001, 10.0, 1.0, 5.0)
    assert p.n_steps == 10_000 and g.size == 1600 and DEFAULT.max_episodes == 100
    for rng, v in ((limits.MASS, 80.0), (limits.REST_LENGTH, 1.0), (limits.GRAVITY, 9.81), (limits.DT, 1e-3),
                   (limits.DURATION, 10.0), (limits.HEIGHT, 1.0), (limits.SPEED, 5.0), (limits.ALPHA, 20.0),
                   (limits.ALPHA, 90.0), (limits.STIFFNESS, 2000.0), (limits.STIFFNESS, 60000.0),
                   (limits.GRID_SIDE, 40), (limits.MAX_EPISODES, 100), (limits.STIFFNESS_FACTOR, 1e4),
                   (limits.N_STEPS, 10_000), (limits.SAMPLE, 640_000)):
        assert rng.check(v) == v
    for amount in AMOUNTS:
        assert limits.RULE_AMOUNT.check(amount) == amount
    for rule, _ in paper.TABLE1 + paper.TABLE2:
        assert RuleSet.parse(str(rule)) == rule
    for interp in (DEFAULT, PAPER_LITERAL):
        assert Interpretation.from_dict(interp.to_dict()) == interp
    assert len(all_rule_sets()) == 800


def test_the_papers_work_is_within_the_caps():
    p = SLIPParams()
    limits.check_first_episodes(1600, p.n_steps)
    limits.check_lifetimes(800 * 1600, 100, p.n_steps, 100 * 1600, 800 * 1600)  # a sweep
    limits.check_lifetimes(640_000 * 1600, 100, p.n_steps, 800 * 1600, 100 * 1600)  # the combined search
    limits.check_trajectory(p.n_steps)


def test_constants_agree_with_the_layers_above():
    from slipadapt.kernels.layout import N_TRAJ
    from slipadapt.results.search import N_PAIRS

    assert limits.TRAJECTORY_COLUMNS == N_TRAJ and limits.N_PAIRS == N_PAIRS


# ---------------------------------------------------------------- value types


@pytest.mark.parametrize("field, outside, inside", [
    ("mass", 0.0009, 0.001), ("mass", 100_000.1, 100_000.0),
    ("rest_length", 0.0009, 0.001), ("rest_length", 100.1, 100.0),
    ("gravity", -1000.1, -1000.0), ("gravity", 1000.1, 1000.0),
    ("vx0", -100.1, -100.0), ("vx0", 100.1, 100.0), ("y0", -100.1, -100.0), ("y0", 100.1, 100.0),
    ("vy0", 100.1, 100.0), ("x0", -1.1e6, -1e6),
    ("dt", 0.9e-6, 1e-6), ("dt", 0.0501, 0.05), ("duration", 10_000.1, 10_000.0),
    ("gravity", 1e308, 9.81), ("vx0", math.nan, 5.0),
])
def test_slip_params_ranges(field, outside, inside):
    assert getattr(SLIPParams(**{field: inside}), field) == inside
    with pytest.raises(InputError, match=field):
        SLIPParams(**{field: outside})


def test_steps_per_episode_are_capped_before_rounding():
    assert SLIPParams(dt=1e-6, duration=10.0).n_steps == 10_000_000
    with pytest.raises(InputError, match="steps per episode"):
        SLIPParams(dt=1e-6, duration=10.001)
    with pytest.raises(InputError, match="steps per episode"):
        SLIPParams(dt=1e-6, duration=1e4)
    with pytest.raises(InputError, match="must not exceed"):
        SLIPParams(dt=0.01, duration=0.001)


def test_grid_ranges():
    assert Grid(n_alpha=1000, n_stiffness=1).size == 1000
    assert Grid(stiffness_max=1e7).stiffness_max == 1e7
    for bad in (dict(n_alpha=1001), dict(n_stiffness=0), dict(stiffness_max=np.nextafter(1e7, 2e7)),
                dict(stiffness_min=0.0), dict(alpha_max=180.0), dict(alpha_min=0.0), dict(n_alpha=True),
                dict(alpha_min=50.0, alpha_max=40.0)):
        with pytest.raises(InputError):
            Grid(**bad)


def test_interpretation_ranges():
    assert DEFAULT.replace(max_episodes=10_000).max_episodes == 10_000
    assert DEFAULT.replace(stiffness_factor=1e6, alpha_min=1e-9, alpha_max=179.9).stiffness_factor == 1e6
    for bad in (dict(max_episodes=10_001), dict(max_episodes=0), dict(max_episodes=True), dict(max_episodes=2.0),
                dict(stiffness_factor=1.1e6), dict(stiffness_factor=0.5), dict(stiffness_factor=math.inf),
                dict(alpha_min=0.0), dict(alpha_max=180.0), dict(alpha_min=90.0, alpha_max=20.0)):
        with pytest.raises(InputError):
            DEFAULT.replace(**bad)


# ---------------------------------------------------------------- rule text


@pytest.mark.parametrize("text", [
    "Increase, Unfixed, Fixed, 1e308, 0.23", "Increase, Unfixed, Fixed, 0.67, 1e308",
    "Increase, Unfixed, Fixed, 100.01, 0.23", "Increase, Unfixed, Fixed, 0.67, -0.01",
    "Increase, Unfixed, Fixed, ٠٫٦٧, 0.23", "Increase, Unfixed, Fixed, ٠.٦٧, 0.23",
    "Increase, Unfixed, Fixed, 0.67, ２",
    "Increase, Unfixed, Fixed, 1_0, 0.23", "Increase, Unfixed, Fixed, 0x1, 0.23", "Increase, Unfixed, Fixed, inf, 1",
])
def test_rule_text_is_held_to_the_range_in_ascii_digits(text):
    with pytest.raises(InputError, match="rule [45]"):
        RuleSet.parse(text)


def test_rule_amounts_at_the_bounds():
    assert RuleSet.parse("Increase, Fixed, Fixed, 100, 0").r4 == 100.0
    # built in code, any finite amount >= 0 is taken (the kernels are tested with overflowing amounts)
    assert RuleSet(True, True, True, 1e306, 1e306).r4 == 1e306


@pytest.mark.parametrize("text", [
    "x" * 100_000, "Increase, Unfixed, Fixed, 0.67, " + "y" * 100_000, "Up" * 50_000 + ", Fixed, Fixed, 1, 1",
    "Increase, " + "Maybe" * 20_000 + ", Fixed, 1, 1", "Increase, Fixed, Fixed, 0.5, " + "1" * 100_000,
    "Increase, Fixed\n, Fixed, 1, " + "\n" * 1000,
])
def test_long_bad_rule_text_is_quoted_short(text):
    with pytest.raises(InputError) as info:
        RuleSet.parse(text)
    message = str(info.value)
    assert len(message) < 300 and "\n" not in message, message[:400]


def test_long_bad_numbers_are_quoted_short():
    with pytest.raises(InputError) as info:
        SLIPParams(mass="8" * 100_000 + "x")
    assert len(str(info.value)) < 300
    with pytest.raises(InputError) as info:
        limits.MASS.check("z" * 100_000)
    assert len(str(info.value)) < 300


# ---------------------------------------------------------------- work


@pytest.fixture
def one_gib(monkeypatch):
    """A machine with 1 GiB of physical memory: a cap of 512 MiB."""
    monkeypatch.setattr(limits, "physical_memory", lambda: 2**30)
    return 2**29


def test_memory_cap_is_half_the_machine_and_has_a_fallback(monkeypatch):
    assert limits.memory_cap() == int(0.5 * limits.physical_memory()) > 0

    def no_sysconf(name):
        raise ValueError(name)

    monkeypatch.setattr("os.sysconf", no_sysconf)
    assert limits.physical_memory() == limits.FALLBACK_MEMORY


def test_check_memory_at_the_cap(one_gib):
    limits.check_memory("x", one_gib)
    with pytest.raises(InputError, match="memory.*half of this machine"):
        limits.check_memory("x", one_gib + 1)


def test_trajectory_memory(one_gib):
    rows = one_gib // (limits.TRAJECTORY_COLUMNS * 8 * limits.TRAJECTORY_COPIES)
    limits.check_trajectory(rows - 1)
    with pytest.raises(InputError, match="trajectory"):
        limits.check_trajectory(rows)


def test_first_episode_steps():
    limits.check_first_episodes(1000, 10**7)
    with pytest.raises(InputError, match="first episodes.*over the limit of 1e\\+10"):
        limits.check_first_episodes(1001, 10**7)


def test_lifetime_steps(monkeypatch):
    monkeypatch.setattr(limits, "physical_memory", lambda: 2**40)
    limits.check_lifetimes(1, 100, 10**7, 1)
    with pytest.raises(InputError, match="a lifetime of 101 episodes"):
        limits.check_lifetimes(1, 101, 10**7, 1)
    limits.check_lifetimes(10**7, 100, 10**7, 1)  # 10^16 steps in all
    with pytest.raises(InputError, match="lifetimes of up to"):
        limits.check_lifetimes(10**7 + 1, 100, 10**7, 1)


def test_lifetime_memory(one_gib):
    per = limits.BYTES_PER_LIFETIME_RUN
    n = (one_gib - 10_000 * limits.BYTES_PER_DESCENT_STEP) // per
    limits.check_lifetimes(n, 1, 10_000, n)
    with pytest.raises(InputError, match="memory"):
        limits.check_lifetimes(n + 1, 1, 10_000, n + 1)


def test_workers_memory(one_gib):
    limits.check_workers(1, 0)
    with pytest.raises(InputError, match="worker processes"):
        limits.check_workers(2, 0)


# ---------------------------------------------------------------- scheduler addresses


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:8786", "tcp://scheduler.example.org:1", "localhost:65535",
                                     "tls://[::1]:8786", "ucx://node-1:8786"])
def test_scheduler_addresses(address):
    assert check_scheduler_address(address) == address


@pytest.mark.parametrize("address", ["", "nonsense", "tcp://", "tcp://h", "tcp://h:0", "tcp://h:65536",
                                     "http://h:80", "tcp://a b:1", "tcp://١:1", "x" * 100_000, "tcp://h:1\n"])
def test_bad_scheduler_addresses(address):
    with pytest.raises(InputError) as info:
        check_scheduler_address(address)
    assert len(str(info.value)) < 250 and "\n" not in str(info.value)


# ---------------------------------------------------------------- the command line and the page


def all_commands(group=cli, prefix=()):
    for name, command in group.commands.items():
        if isinstance(command, click.Group):
            yield from all_commands(command, prefix + (name,))
        else:
            yield prefix + (name,), command


def test_every_numeric_option_of_every_command_has_a_range():
    numeric = 0
    for name, command in all_commands():
        for param in command.params:
            assert not isinstance(param.type, (click.types.FloatParamType, click.types.IntParamType)), \
                (name, param.name)
            if isinstance(param.type, Number):
                numeric += 1
                assert str(param.type.rng) in (param.help or ""), (name, param.name)
    assert numeric > 60


def test_the_page_lists_every_range_and_cap():
    for name, r in RANGES.items():
        text = str(r).removesuffix(" " + r.unit) if r.unit else str(r)
        assert text in DOC, (name, text)
    for cap in (limits.FIRST_EPISODE_STEPS, limits.LIFETIME_STEPS, limits.TOTAL_STEPS):
        assert f"{cap:g}" in DOC


@pytest.mark.parametrize("argv", [
    ["episode", "--alpha", "68", "--stiffness", "20000", "--dt", "1e-308"],
    ["episode", "--alpha", "68", "--stiffness", "20000", "--duration", "1e308"],
    ["episode", "--alpha", "68", "--stiffness", "20000", "--dt", "1e-9"],
    ["episode", "--alpha", "68", "--stiffness", "1e308"],
    ["episode", "--alpha", "68", "--stiffness", "20000", "--speed", "0"],
    ["episode", "--alpha", "68", "--stiffness", "20000", "--height", "-1"],
    ["episode", "--alpha", "68", "--stiffness", "20000", "--duration", "10000", "--dt", "1e-6"],
    ["baseline", "--gravity", "-9.81"],
    ["baseline", "--n-alpha", "100000000"],
    ["baseline", "--duration", "10000", "--n-alpha", "1000"],
    ["lifetime", "--alpha", "30", "--stiffness", "20000", "--angle-rule", "Increase, Unfixed, Fixed, 1e308, 0.23"],
    ["success", "--angle-rule", "Increase, Unfixed, Fixed, ٠٫٦٧, 0.23"],
    ["sweep", "angle", "--out", "o", "--max-episodes", "100000000"],
    ["sweep", "angle", "--out", "o", "--max-episodes", "10000", "--duration", "1000"],
    ["search", "combined", "--out", "o", "--seed", "-1"],
    ["search", "combined", "--out", "o", "--seed", str(2**32)],
    ["search", "combined", "--out", "o", "--scheduler", "nonsense"],
    ["search", "combined", "--out", "o", "--workers", "1024", "--n-alpha", "1000", "--n-stiffness", "1000"],
    ["calibrate", "--full", "101"],
    ["reproduce", "--out", "o", "--n-alpha", "2", "--n-stiffness", "2", "--alpha-max", "179"],
    ["sweep", "angle", "--out", "o", "--n-alpha", "2", "--n-stiffness", "2", "--alpha-min", "10"],
    ["sweep", "x" * 100_000, "--out", "o"],
    ["x" * 100_000],
    ["success", "--angle-rule", "Increase, Fixed, Fixed, 1, 1", "--angle-unit", "x" * 100_000],
])
def test_the_reported_failures_are_one_short_line_and_exit_2(argv, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as info:
        main(argv)
    err = capsys.readouterr().err
    assert info.value.code == 2, err
    assert len(err.splitlines()) == 1 and err.startswith("slipadapt: error: ") and len(err) < 400, err[:500]
    assert list(tmp_path.iterdir()) == []
