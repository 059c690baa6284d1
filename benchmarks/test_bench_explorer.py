"""Issue 16: the explorer of a paper-size study is under 25 MB, interactive within 3 s in a headless
Chromium on this machine, and draws a new map within 200 ms of a click.

The study is ``slipadapt reproduce --skip-calibrate`` on the paper's 40 × 40 grid (about 3 minutes, run
once into a temporary directory, or read from ``$SLIPADAPT_BENCH_STUDY`` if that names a finished one).

* **Interactive:** ``window.slipadapt.timings.ready_ms``, the page's own clock from navigation start to
  the moment the first rule set's map is drawn and every control of the first tab answers (Plotly
  parsed, the payload read, Fig. 4A, the table of 800 rule sets and the map drawn). The page is opened
  afresh, with a new profile, ``LOADS`` times; the median and the worst are reported.
* **A new map:** a real click on a row of the rule-set table, timed by the page from the click event's
  time stamp to two animation frames after Plotly has drawn the new map; ``CLICKS`` rows, median and worst.
* **A lifetime:** the same for a real click on a start of the map (not a target of the issue; reported).

The benchmark fails if the size, the median time to interactive or the median time to a new map misses
its target.

Run: ``pytest benchmarks/test_bench_explorer.py --benchmark-only -p no:cacheprovider -o addopts="" -s``.
"""

import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from test_explorer_browser import CHROMIUM, DRIVER, _click_start, open_page, start_chromium, wait_for  # noqa: E402

from slipadapt.results.study_dir import EXPLORER  # noqa: E402

TARGET_MB = 25.0
TARGET_READY_S = 3.0
TARGET_MAP_MS = 200.0
LOADS = 5
CLICKS = 20


@pytest.fixture(scope="module")
def study():
    given = os.environ.get("SLIPADAPT_BENCH_STUDY")
    if given:
        yield Path(given)
        return
    from slipadapt.study.reproduce import reproduce

    where = Path(tempfile.mkdtemp(prefix="slipadapt-bench-explorer-"))
    reproduce(where / "study", calibrate=False)
    yield where / "study"
    shutil.rmtree(where, ignore_errors=True)


def _driver():
    if not (Path(CHROMIUM).exists() and Path(DRIVER).exists()):
        pytest.skip("no Chromium here: apt-get install chromium chromium-driver")
    return start_chromium()


def test_explorer_size_load_and_clicks(benchmark, study):
    from selenium.webdriver.common.by import By

    size_mb = (study / EXPLORER).stat().st_size / 1e6
    ready, maps, lifetimes = [], [], []

    def measure():
        for _ in range(LOADS):
            driver, profile = _driver()
            try:
                ready.append(open_page(driver, study)["ready_ms"] / 1000.0)
            finally:
                driver.quit()
                shutil.rmtree(profile, ignore_errors=True)
        driver, profile = _driver()
        try:
            open_page(driver, study)
            rows = driver.find_elements(By.CSS_SELECTOR, "#table-angle tbody tr")
            for i in range(CLICKS):
                row = rows[(37 * i + 5) % len(rows)]
                driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", row)
                n = len(driver.execute_script("return window.slipadapt.timings.maps"))
                row.click()
                wait_for(driver, f"return window.slipadapt.timings.maps.length > {n}")
                time.sleep(0.05)
            maps.extend(driver.execute_script("return window.slipadapt.timings.maps")[1:])
            driver.find_elements(By.CSS_SELECTOR, "#table-angle thead th")[0].click()
            driver.find_elements(By.CSS_SELECTOR, "#table-angle thead th")[0].click()
            for i in range(CLICKS // 2):
                n = len(driver.execute_script("return window.slipadapt.timings.lifetimes"))
                _click_start(driver, (97 * i + 11) % 1600)
                wait_for(driver, f"return window.slipadapt.timings.lifetimes.length > {n}")
            lifetimes.extend(driver.execute_script("return window.slipadapt.timings.lifetimes"))
        finally:
            driver.quit()
            shutil.rmtree(profile, ignore_errors=True)

    benchmark.pedantic(measure, rounds=1, iterations=1)
    benchmark.extra_info.update(size_mb=size_mb, ready_s=ready, map_ms=maps, lifetime_ms=lifetimes)
    print(f"\nexplorer.html: {size_mb:.1f} MB (target {TARGET_MB:.0f} MB)"
          f"\ninteractive: median {statistics.median(ready):.2f} s, worst {max(ready):.2f} s of {LOADS} loads "
          f"(target {TARGET_READY_S:.0f} s)"
          f"\nnew map after a click: median {statistics.median(maps):.0f} ms, worst {max(maps):.0f} ms of "
          f"{len(maps)} (target {TARGET_MAP_MS:.0f} ms)"
          f"\nlifetime after a click: median {statistics.median(lifetimes):.0f} ms, worst {max(lifetimes):.0f} ms "
          f"of {len(lifetimes)}")
    assert size_mb < TARGET_MB
    assert statistics.median(ready) < TARGET_READY_S
    assert statistics.median(maps) < TARGET_MAP_MS
