"""Issue 16's explorer in a real browser: Debian's Chromium, headless, driven by Selenium.

The page is opened from disk as a user would open it. The tests check that it loads with no console
error and no network request, that a picked rule set shows the success count stored for it, that a
clicked start shows the lifetime that the command the page prints gives, and that it draws something.
CI installs ``chromium`` and ``chromium-driver`` (``.ci/run``); elsewhere the tests are skipped when they
are missing.
"""

import io
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from slipadapt.results.search import load_search
from slipadapt.results.study_dir import EXPLORER, SEARCH_DIR, SWEEP_DIRS
from slipadapt.results.sweep import load_sweep

webdriver = pytest.importorskip("selenium.webdriver")
from selenium.webdriver.chrome.service import Service  # noqa: E402
from selenium.webdriver.common.action_chains import ActionChains  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
DRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"
FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run",
         "--disable-default-apps", "--window-size=1600,1200")
READY_S = 60.0
"""How long a test waits for the page (the speed target itself is a benchmark, benchmarks/test_bench_explorer.py)."""


def start_chromium(logs: bool = False):
    """Headless Chromium with a fresh profile: (driver, profile directory to remove after ``quit``).
    ``logs`` records the console and the network events."""
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    profile = tempfile.mkdtemp(prefix="slipadapt-chromium-")
    for flag in (*FLAGS, f"--user-data-dir={profile}"):
        options.add_argument(flag)
    if logs:
        options.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    return webdriver.Chrome(service=Service(DRIVER), options=options), profile


@pytest.fixture(scope="module")
def browser():
    if not (Path(CHROMIUM).exists() and Path(DRIVER).exists()):
        if os.environ.get("CI"):
            pytest.fail("CI must install Debian's chromium and chromium-driver (see .ci/run)")
        pytest.skip("no Chromium here: apt-get install chromium chromium-driver")
    driver, profile = start_chromium(logs=True)
    yield driver
    driver.quit()
    shutil.rmtree(profile, ignore_errors=True)


def open_page(driver, study):
    driver.get((study / EXPLORER).as_uri())
    deadline = time.monotonic() + READY_S
    while time.monotonic() < deadline:
        t = driver.execute_script("return window.slipadapt ? window.slipadapt.timings : null")
        if t and (t["ready_ms"] or t["errors"]):
            assert not t["errors"], t["errors"]
            return t
        time.sleep(0.05)
    raise AssertionError("the explorer did not get ready")


def wait_for(driver, script, timeout=20.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = driver.execute_script(script)
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for: {script}")


def severe(driver):
    return [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]


def test_the_page_opens_with_no_console_error_and_no_request(browser, explorer_study):
    browser.get_log("browser"), browser.get_log("performance")
    open_page(browser, explorer_study)
    for tab in ("stiffness", "pairs", "search", "robustness", "environment", "learners", "gaits", "angle"):
        button = browser.find_element(By.CSS_SELECTOR, f'nav button[data-tab="{tab}"]')
        assert not button.get_attribute("disabled"), tab
        button.click()
        wait_for(browser, f"return window.slipadapt.state.tab === {json.dumps(tab)}")
    time.sleep(0.5)
    assert not severe(browser)
    assert not browser.execute_script("return window.slipadapt.timings.errors")
    drawn = browser.execute_script("""return ['robustness-plot', 'learners-plot', 'gaits-plot', 'search-table',
        'sweep-stiffness'].map((id) => (document.getElementById(id).data || []).length)""")
    assert all(n > 0 for n in drawn), drawn
    assert browser.find_elements(By.CSS_SELECTOR, "#panel-environment .plot")
    events = [json.loads(e["message"])["message"] for e in browser.get_log("performance")]
    urls = [m["params"]["request"]["url"] for m in events if m["method"] == "Network.requestWillBeSent"]
    assert (explorer_study / EXPLORER).as_uri() in urls
    outside = [u for u in urls if u.split(":", 1)[0] not in ("file", "data", "blob", "chrome", "about")]
    assert not outside, outside
    assert not [u for u in urls if u.startswith("file:") and u != (explorer_study / EXPLORER).as_uri()]


def _rows(driver, table):
    return driver.find_elements(By.CSS_SELECTOR, f"#{table} tbody tr")


def test_a_picked_rule_set_shows_its_stored_count(browser, explorer_study):
    open_page(browser, explorer_study)
    for parameter in ("stiffness", "angle"):
        sweep = load_sweep(explorer_study / SWEEP_DIRS[parameter])
        browser.find_element(By.CSS_SELECTOR, f'nav button[data-tab="{parameter}"]').click()
        wait_for(browser, f"return window.slipadapt.state.tab === '{parameter}'")
        header = browser.find_elements(By.CSS_SELECTOR, f"#table-{parameter} thead th")
        header[6].click()  # sort by successes: a first click on a count sorts it descending
        header[6].click()  # and a second one ascending, the worst first
        rows = _rows(browser, f"table-{parameter}")
        for place in (0, 17):
            row = rows[place]
            browser.execute_script("arguments[0].scrollIntoView({block: 'center'})", row)
            index = int(row.get_attribute("data-index"))
            n = len(browser.execute_script("return window.slipadapt.timings.maps"))
            row.click()
            wait_for(browser, f"return window.slipadapt.timings.maps.length > {n}")
            rule = str(sweep.rules[index])
            assert rule in browser.find_element(By.ID, "sel-title").text
            assert browser.find_element(By.ID, "sel-successes").text == str(int(sweep.successes[index]))
            assert browser.find_element(By.ID, "sel-map-successes").text == str(int(sweep.successes[index]))
            assert browser.find_element(By.ID, "sel-rank").text.startswith(f"{int(sweep.positions()[index])} of 800")
        counts = [int(r.find_elements(By.TAG_NAME, "td")[6].text) for r in rows[:40]]
        assert counts == sorted(counts)
    search = load_search(explorer_study / SEARCH_DIR)
    browser.find_element(By.CSS_SELECTOR, 'nav button[data-tab="search"]').click()
    wait_for(browser, "return document.querySelectorAll('#table-search tbody tr').length > 0")
    n = len(browser.execute_script("return window.slipadapt.timings.maps"))
    _rows(browser, "table-search")[0].click()
    wait_for(browser, f"return window.slipadapt.timings.maps.length > {n}")
    best = search.ranking()[0]
    assert browser.find_element(By.ID, "sel-successes").text == str(int(search.successes[best]))
    assert browser.find_element(By.ID, "sel-map-successes").text == str(int(search.successes[best]))
    assert not severe(browser)


def test_the_filter_matches_whole_fields(browser, explorer_study):
    open_page(browser, explorer_study)
    box = browser.find_element(By.ID, "filter-angle")
    box.send_keys("Increase, Fixed, Fixed")
    shown = [r for r in _rows(browser, "table-angle") if r.is_displayed()]
    assert len(shown) == 100
    assert all([td.text for td in r.find_elements(By.TAG_NAME, "td")[1:4]] == ["Increase", "Fixed", "Fixed"]
               for r in shown[:10])


def test_a_clicked_cell_of_the_search_table_shows_that_pair(browser, explorer_study):
    search = load_search(explorer_study / SEARCH_DIR)
    open_page(browser, explorer_study)
    browser.find_element(By.CSS_SELECTOR, 'nav button[data-tab="search"]').click()
    wait_for(browser, "return (document.getElementById('search-table').data || []).length > 0")
    rules = [str(r) for r in load_sweep(explorer_study / SWEEP_DIRS["angle"]).rules]
    for position in (int(search.ranking()[0]), int(search.ranking()[-1])):
        pair = int(search.pair[position])
        n = len(browser.execute_script("return window.slipadapt.timings.maps"))
        # a cell of the 800 × 800 table is under a pixel wide, too small to hit with the mouse unzoomed:
        # the test hands Plotly's click event the cell, as Plotly does after a click on it
        browser.execute_script("document.getElementById('search-table').emit('plotly_click', "
                               "{points: [{x: arguments[0] % 800, y: Math.floor(arguments[0] / 800)}]})", pair)
        wait_for(browser, f"return window.slipadapt.timings.maps.length > {n}")
        title = browser.find_element(By.ID, "sel-title").text
        assert f"[{rules[pair // 800]}] + [{rules[pair % 800]}]" in title
        assert browser.find_element(By.ID, "sel-successes").text == str(int(search.successes[position]))
        assert browser.find_element(By.ID, "sel-rank").text.startswith(f"{search.rank(position)} of 400")
    assert not severe(browser)


def _click_start(driver, start):
    """A real mouse click on start ``start`` of the map."""
    where = driver.execute_script("""
        const gd = document.getElementById('map'), s = arguments[0], P = window.slipadapt.payload;
        gd.scrollIntoView({block: 'center'});
        const nk = P.grid.stiffness.length, xa = gd._fullLayout.xaxis, ya = gd._fullLayout.yaxis;
        const box = gd.getBoundingClientRect();
        return [xa._offset + xa.l2p(P.grid.alpha[Math.floor(s / nk)]) - box.width / 2,
                ya._offset + ya.l2p(P.grid.stiffness[s % nk]) - box.height / 2];""", start)
    ActionChains(driver).move_to_element_with_offset(driver.find_element(By.ID, "map"), *map(round, where)) \
        .click().perform()


def test_a_clicked_start_shows_the_lifetime_its_command_gives(browser, explorer_study):
    open_page(browser, explorer_study)
    best = browser.execute_script("return window.slipadapt.state.learner.index")
    sweep = load_sweep(explorer_study / SWEEP_DIRS["angle"])
    for start in (7, 29):
        n = len(browser.execute_script("return window.slipadapt.timings.lifetimes"))
        _click_start(browser, start)
        wait_for(browser, f"return window.slipadapt.timings.lifetimes.length > {n}")
        assert browser.execute_script("return window.slipadapt.state.start") == start
        command = browser.find_element(By.ID, "life-command").text
        argv = shlex.split(command)
        assert argv[:2] == ["slipadapt", "lifetime"] and str(sweep.rules[best]) in argv
        r = subprocess.run([sys.executable, "-m", "slipadapt", *argv[1:], "--json"], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        expected = json.loads(r.stdout)
        shown = browser.execute_script("return window.slipadapt.current")
        log = expected["episode_log"]
        assert shown["episodes"] == expected["episodes"] == len(log) == int(sweep.episodes[best].ravel()[start])
        assert shown["alpha"] == [e["alpha_deg"] for e in log]
        assert shown["stiffness"] == [e["stiffness"] for e in log]
        assert shown["distance"] == [e["distance"] for e in log]
        assert [bool(v) for v in shown["stable"]] == [e["stable"] for e in log]
        assert shown["end"] == expected["outcome"]
        cells = [[td.text for td in tr.find_elements(By.TAG_NAME, "td")]
                 for tr in browser.find_elements(By.CSS_SELECTOR, "#life-table tbody tr")]
        assert cells == [[str(e["episode"]), f"{e['alpha_deg']:.3f}", f"{e['stiffness']:.1f}", f"{e['distance']:.3f}",
                          "stable" if e["stable"] else "fell"] for e in log]
        assert f"after {expected['episodes']} episode" in browser.find_element(By.ID, "life-summary").text
    assert not severe(browser)


def test_the_page_draws_something(browser, explorer_study):
    from PIL import Image

    open_page(browser, explorer_study)
    _click_start(browser, 20)
    wait_for(browser, "return window.slipadapt.timings.lifetimes.length > 0")
    browser.execute_script("window.scrollTo(0, 0)")
    shot = np.asarray(Image.open(io.BytesIO(browser.get_screenshot_as_png())).convert("RGB"))
    assert shot.shape[0] > 500 and shot.shape[1] > 800
    colours = np.unique(shot.reshape(-1, 3), axis=0).shape[0]
    not_white = (shot.min(axis=2) < 240).mean()
    assert colours > 200 and not_white > 0.15, (colours, not_white)
    viridis = ((shot[..., 2] > 60) & (shot[..., 0] < 80) & (shot[..., 1] < 60)).mean()  # the map's dark purple
    assert viridis > 0.01
