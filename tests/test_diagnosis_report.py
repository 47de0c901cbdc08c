"""report.html: one self-contained page with the plots, loaded in a real headless browser; with
which and how far, it adds the ranking, sim plus the best candidate, and before against after."""

import shutil

import pytest
from test_diagnosis_where import STAGES, synthetic_trials

from executive.diagnosis import synthetic as sy
from executive.diagnosis.candidates import resolve_candidates
from executive.diagnosis.html_report import write_html
from executive.diagnosis.pipeline import diagnose
from executive.diagnosis.where import compare


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    real, sim = synthetic_trials(10, 21, grasp_rate=0.5), synthetic_trials(10, 22)
    report = compare(real, sim, STAGES, permutations=199)
    report.update(real_trials=len(real), sim_trials=len(sim))
    return write_html(report, real, sim, tmp_path_factory.mktemp("report") / "report.html")


@pytest.fixture(scope="module")
def which_page(tmp_path_factory):
    """A whole diagnosis of the synthetic robot with a tilted floor."""
    simulator = sy.SyntheticSimulator()
    seeds = [1_000_000 + i for i in range(10)]
    base = simulator.simulate([((), s) for s in seeds])
    tilt = sy.type_name(sy.SyntheticTilt)
    real = simulator.simulate([(((tilt, (("bias_deg", 0.8),)),), 300 + i) for i in range(10)])
    candidates = resolve_candidates([sy.type_name(c) for c in sy.LIBRARY])
    result = diagnose(real, base, sy.STAGES, simulator=simulator, base=base, base_seeds=seeds,
                      candidates=candidates)
    return write_html(result.report, real, base,
                      tmp_path_factory.mktemp("which") / "report.html", best=result.best_trials)


def test_the_page_shows_the_ranking_the_best_fit_and_before_against_after(which_page):
    text = which_page.read_text()
    assert '<p id="which">Best: <strong>executive.diagnosis.synthetic:SyntheticTilt' in text
    assert '<table id="ranking">' in text and text.count("<tr><td>executive.diagnosis") == 8
    assert '<div id="before-after"><img' in text
    assert text.count('src="data:image/png;base64,') >= 8  # rates, 6 signals, before-after


def test_the_page_embeds_its_plots_and_names_the_gap_stages(page):
    text = page.read_text()
    assert text.count('src="data:image/png;base64,') >= 2
    assert '<strong id="gaps">grasp' in text
    assert "http" not in text.split("</title>")[1]  # nothing fetched from anywhere


def _browser():
    """Return a headless Chromium driven by selenium, or skip saying what is missing."""
    webdriver = pytest.importorskip("selenium.webdriver")
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_path = shutil.which("chromedriver")
    if not (chromium and driver_path):
        pytest.skip("needs Debian's chromium and chromium-driver (apt-get install chromium "
                    "chromium-driver)")
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for flag in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(driver_path), options=options)


def test_the_page_loads_in_a_headless_browser_without_errors_and_shows_its_plots(page,
                                                                                which_page):
    browser = _browser()
    try:
        for path, gap, plots in ((page, "grasp", 2), (which_page, "perceive", 3)):
            browser.get(path.as_uri())
            assert browser.title == "Sim-to-real diagnosis"
            assert browser.find_element("id", "gaps").text.startswith(gap)
            widths = browser.execute_script(
                "return Array.from(document.images).map(i => i.complete ? i.naturalWidth : 0);")
            assert len(widths) >= plots and all(w > 100 for w in widths)
            severe = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
            assert severe == []
        assert browser.find_element("id", "ranking").is_displayed()
        assert "Best:" in browser.find_element("id", "which").text
    finally:
        browser.quit()
