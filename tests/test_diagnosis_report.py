"""report.html: one self-contained page with the plots, loaded in a real headless browser."""

import shutil

import pytest
from test_diagnosis_where import STAGES, synthetic_trials

from executive.diagnosis.html_report import write_html
from executive.diagnosis.where import compare


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    real, sim = synthetic_trials(10, 21, grasp_rate=0.5), synthetic_trials(10, 22)
    report = compare(real, sim, STAGES, permutations=199)
    report.update(real_trials=len(real), sim_trials=len(sim))
    return write_html(report, real, sim, tmp_path_factory.mktemp("report") / "report.html")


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


def test_the_page_loads_in_a_headless_browser_without_errors_and_shows_its_plots(page):
    browser = _browser()
    try:
        browser.get(page.as_uri())
        assert browser.title == "Sim-to-real diagnosis"
        assert browser.find_element("id", "gaps").text.startswith("grasp")
        widths = browser.execute_script(
            "return Array.from(document.images).map(i => i.complete ? i.naturalWidth : 0);")
        assert len(widths) >= 2 and all(w > 100 for w in widths)
        severe = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
        assert severe == []
    finally:
        browser.quit()
