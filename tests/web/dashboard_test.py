"""Issue 15: the dashboard in a real browser (Debian's headless Chromium through ChromeDriver and
python3-selenium), against a real daemon and the real engine.

The fixture is a daemon with a finished Table 2-shaped campaign (tests/web/edge_grid.json, its
pictures drawn) and a running one (tests/web/long_run.json). Then:
- every page loads without console errors, and the DOM shows the campaign, its jobs, their
  classes and figures, checked against what the API says;
- a campaign submitted through the form appears, and its progress reaches 100% with no reload;
- a bad campaign shows its JSON-pointer error, the same pointer the API gives; a dry run lists the
  expanded jobs and queues nothing;
- the results filter narrows the rows;
- the pages fit a phone-sized window (no sideways scrolling of the page itself), every control has
  a label, and the keyboard reaches and follows the navigation;
- a daemon bound off loopback with a token serves the page, which shows no data until the token
  is given;
- the watch endpoint holds a request until the store changes.
A screenshot of each page goes to ARTIFACTS (argv[3]).

Usage: dashboard_test.py PDSFEM SOURCE_DIR ARTIFACTS
"""
import json
import os
import shutil
import socket
import sys
import tempfile
import threading
import time
import unittest

import requests
from selenium import webdriver
from selenium.common.exceptions import WebDriverException
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys

BINARY, SOURCE, ARTIFACTS = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path.insert(0, os.path.join(SOURCE, "tests", "service"))
from daemon_harness import Daemon  # noqa: E402

CLASSES = {"none", "surface", "ring", "cone", "chip"}


def load(name):
    with open(os.path.join(SOURCE, "tests", "web", name)) as f:
        return json.load(f)


def browser(width=1280, height=800):
    options = Options()
    for arg in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                f"--window-size={width},{height}", "--lang=en-US"]:
        options.add_argument(arg)
    options.binary_location = "/usr/bin/chromium"
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


def own_address():
    # The address this machine would reach the world from (no packet is sent for a UDP connect).
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.connect(("10.255.255.255", 9))
        return s.getsockname()[0]


def wait_for(predicate, timeout=30, what="condition", interval=0.1):
    deadline = time.time() + timeout
    last = None
    while time.time() < deadline:
        try:
            last = predicate()
            if last:
                return last
        except WebDriverException as e:  # an element replaced by a live redraw: ask again
            last = e
        time.sleep(interval)
    raise AssertionError(f"timed out waiting for {what} (last: {last})")


class Dashboard(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        os.makedirs(ARTIFACTS, exist_ok=True)
        cls.tmp = tempfile.mkdtemp(prefix="pdsfem-dashboard-")
        cls.daemon = Daemon(BINARY, os.path.join(cls.tmp, "data"), jobs=2).start()
        d = cls.daemon
        cls.grid_id = d.submit(load("edge_grid.json"))["campaign"]["id"]
        d.wait_campaign(cls.grid_id, timeout=240)
        d.wait_until(lambda: d.get(f"/api/v1/campaigns/{cls.grid_id}").json()["pictures_pending"] == 0,
                     timeout=240, what="the grid's pictures")
        cls.long_id = d.submit(load("long_run.json"))["campaign"]["id"]
        d.wait_until(lambda: d.jobs(cls.long_id)[0]["progress"]["fraction"] > 0, timeout=120, what="the long run")
        cls.results = d.get(f"/api/v1/results?campaign={cls.grid_id}").json()["results"]
        cls.driver = browser()
        cls.base = d.url + "/"

    @classmethod
    def tearDownClass(cls):
        cls.driver.quit()
        cls.daemon.post(f"/api/v1/campaigns/{cls.long_id}/cancel")
        cls.daemon.stop()
        cls.daemon.close()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    # --- helpers -------------------------------------------------------------------------------

    def open(self, hash_, ready_css, timeout=30):
        self.driver.get(self.base + hash_)
        return wait_for(lambda: self.driver.find_elements(By.CSS_SELECTOR, ready_css), timeout, ready_css)

    def console_errors(self):
        return [e for e in self.driver.get_log("browser") if e["level"] == "SEVERE"]

    def assert_no_console_errors(self, expected_statuses=()):
        # Chromium logs every 4xx answer as an error of source "network"; those the test provoked on
        # purpose (a bad campaign's 422) are expected, and nothing else may appear.
        errors = [e for e in self.console_errors()
                  if not (e.get("source") == "network"
                          and any(f"status of {s} " in e["message"] for s in expected_statuses))]
        self.assertEqual(errors, [])

    def shot(self, name):
        # The 1280 x 800 view, then the whole page (a taller window, as far as 2400 px).
        time.sleep(0.3)  # let Chart.js finish its first draw
        self.driver.save_screenshot(os.path.join(ARTIFACTS, name + ".png"))
        height = self.driver.execute_script("return document.documentElement.scrollHeight;")
        self.driver.set_window_size(1280, min(height + 120, 2400))
        time.sleep(0.5)
        self.driver.save_screenshot(os.path.join(ARTIFACTS, name + "-full.png"))
        self.driver.set_window_size(1280, 800)

    def images_loaded(self, css):
        return self.driver.execute_script(
            "const imgs = [...document.querySelectorAll(arguments[0])];"
            "return imgs.length > 0 && imgs.every((i) => i.complete && i.naturalWidth > 0);", css)

    def canvas_drawn(self, css):
        # A canvas Chart.js drew on has pixels that are not transparent.
        return self.driver.execute_script(
            "const c = document.querySelector(arguments[0] + ' canvas'); if (!c || !c.width) return false;"
            "const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;"
            "for (let i = 3; i < d.length; i += 4) if (d[i]) return true; return false;", css)

    # --- pages ---------------------------------------------------------------------------------

    def test_campaigns_page_lists_both_with_live_progress(self):
        self.open("#/campaigns", f"tr[data-campaign='{self.long_id}']")
        # Read in one script: the live table is redrawn as the long run writes progress.
        rows = self.driver.execute_script(
            "const o = {}; document.querySelectorAll('tr[data-campaign]').forEach((r) => o[r.dataset.campaign] ="
            " [r.textContent, Number(r.querySelector('progress').value)]); return o;")
        self.assertIn("edge-grid", rows[str(self.grid_id)][0])
        self.assertIn("100%", rows[str(self.grid_id)][0])
        self.assertIn("long-run", rows[str(self.long_id)][0])
        # The running campaign's bar moves with no reload: the watch endpoint pushes each change.
        marker = self.driver.execute_script("window.__noReload = Math.random(); return window.__noReload;")
        value = lambda: self.driver.execute_script(
            f"return Number(document.querySelector(\"tr[data-campaign='{self.long_id}'] progress\").value);")
        first = rows[str(self.long_id)][1]
        wait_for(lambda: value() > first, 60, "the running campaign's progress to move")
        self.assertEqual(self.driver.execute_script("return window.__noReload;"), marker)
        self.shot("campaigns")
        self.assert_no_console_errors()

    def test_campaign_page_shows_jobs_and_the_table2_grid(self):
        self.open(f"#/campaigns/{self.grid_id}", "figure.grid-figure img.thumb")
        jobs = self.daemon.jobs(self.grid_id)
        shown = self.driver.find_elements(By.CSS_SELECTOR, "#jobs tr[data-job]")
        self.assertEqual(sorted(int(r.get_attribute("data-job")) for r in shown), sorted(j["id"] for j in jobs))
        for r in shown:
            self.assertIn("COMPLETE", r.text)
            self.assertIn("1 of 3", r.text)
        # One grid per impactor diameter, each cell coloured by the class the API recorded.
        grids = self.driver.find_elements(By.CSS_SELECTOR, "figure.grid-figure")
        self.assertEqual(sorted(float(g.get_attribute("data-diameter")) for g in grids), [1e-05, 2.5e-05])
        classes = {r["job_id"]: r["result"]["morphology"]["class"] for r in self.results}
        cells = self.driver.find_elements(By.CSS_SELECTOR, "td.cell[data-job]")
        self.assertEqual(len(cells), 6)
        for c in cells:
            job = int(c.get_attribute("data-job"))
            self.assertEqual(c.get_attribute("data-class"), classes[job])
            self.assertIn("class-" + classes[job], c.get_attribute("class"))
            self.assertIn(classes[job], CLASSES)
        wait_for(lambda: self.images_loaded("td.cell img.thumb"), 30, "the thumbnails")
        self.assertEqual(len(self.driver.find_elements(By.CSS_SELECTOR, "td.cell img.thumb")), 6)
        # The study describes phi 25 um at d = 1 um: those two cells carry its words, no other does.
        study = self.driver.find_elements(By.CSS_SELECTOR, "td.cell p.study")
        self.assertEqual(len(study), 2)
        by_velocity = {}
        for r in self.results:
            if abs(r["impactor.diameter"] - 2.5e-5) < 1e-9 and abs(r["impactor.edge_distance"] - 1e-6) < 1e-12:
                by_velocity[round(r["impactor.velocity"])] = r["job_id"]
        words = {int(p.find_element(By.XPATH, "..").get_attribute("data-job")): p.text for p in study}
        self.assertIn("cracks only on the impact surface", words[by_velocity[100]])
        self.assertIn("conchoidal platelet", words[by_velocity[300]])
        self.shot("campaign")
        self.assert_no_console_errors()

    def test_run_page_shows_pictures_charts_mesh_and_every_artifact(self):
        job = max(self.results, key=lambda r: r["result"]["broken_facets"])
        jid = job["job_id"]
        self.open(f"#/jobs/{jid}", "#force-chart canvas")
        wait_for(lambda: self.images_loaded(".gallery img"), 30, "the pictures")
        pictures = [f.get_attribute("data-picture") for f in self.driver.find_elements(By.CSS_SELECTOR, ".gallery figure")]
        self.assertEqual(sorted(pictures), sorted(job["result"]["pictures"]["files"]))
        for chart in ["#force-chart", "#energy-chart", "#stage-chart"]:
            wait_for(lambda: self.canvas_drawn(chart), 10, chart)
        text = self.driver.find_element(By.TAG_NAME, "main").text
        r = job["result"]
        self.assertIn(r["morphology"]["class"], self.driver.find_element(By.CSS_SELECTOR, ".class-name").text)
        self.assertIn(f"{r['nodes']}, {r['tets']}", text)
        self.assertIn(r["state_hash"], text)
        self.assertIn("Hertz", text)
        api = self.daemon.get(f"/api/v1/jobs/{jid}/artifacts").json()["artifacts"]
        listed = [b.get_attribute("data-artifact") for b in self.driver.find_elements(By.CSS_SELECTOR, "button[data-artifact]")]
        self.assertEqual(listed, [a["name"] for a in api])
        for name in ["result.json", "cracks.xdmf", "force.csv", "energy.csv"]:
            self.assertIn(name, listed)
        self.shot("run")
        self.assert_no_console_errors()

    def test_results_filter_narrows_rows_and_charts_draw(self):
        self.open(f"#/results?campaign={self.grid_id}", "#results-table tr[data-job]")
        rows = lambda: self.driver.find_elements(By.CSS_SELECTOR, "#results-table tr[data-job]")
        self.assertEqual(len(rows()), len(self.results))
        wait_for(lambda: self.canvas_drawn("#field-chart") and self.canvas_drawn("#pareto-chart"), 10, "the charts")
        self.shot("results")
        # Any numeric field of result.json against any parameter, each with its unit.
        options = self.driver.execute_script(
            "return [...document.querySelectorAll('#chart-y option')].map((o) => [o.value, o.textContent]);")
        self.assertGreater(len(options), 40)
        self.assertTrue(all(text.endswith(")") and " (" in text for _, text in options), options)
        self.assertIn(["result.energy.relative_error", "energy.relative_error (1)"], options)
        self.assertIn(["result.morphology.cone.angle_deg", "morphology.cone.angle_deg (deg)"], options)
        self.driver.execute_script(
            "const s = document.getElementById('chart-y'); s.value = 'result.energy.relative_error';"
            "s.dispatchEvent(new Event('change'));")
        canvases = self.driver.find_elements(By.CSS_SELECTOR, "#field-chart canvas")
        self.assertEqual(len(canvases), 1)  # the old chart's canvas is gone
        label = self.driver.execute_script(
            "return Chart.getChart(document.querySelector('#field-chart canvas')).options.scales.y.title.text;")
        self.assertEqual(label, "energy.relative_error (1)")
        box = self.driver.find_element(By.ID, "filter")
        box.clear()
        box.send_keys("impactor.velocity>=300")
        box.send_keys(Keys.ENTER)
        expected = sorted(r["job_id"] for r in self.results if r["impactor.velocity"] >= 300)
        wait_for(lambda: sorted(int(r.get_attribute("data-job")) for r in rows()) == expected, 15, "the narrowed rows")
        self.assertLess(len(expected), len(self.results))
        # Sorting by a column orders the rows (a header button, so the keyboard can sort too).
        self.driver.find_element(By.XPATH, "//th/button[contains(., 'V0')]").click()
        vs = [float(r.find_elements(By.TAG_NAME, "td")[3].text) for r in rows()]
        self.assertEqual(vs, sorted(vs))
        self.assert_no_console_errors()

    def test_submit_dry_run_bad_campaign_and_live_progress_to_100(self):
        self.open("#/submit", "#campaign-json")
        before = len(self.daemon.get("/api/v1/campaigns").json()["campaigns"])
        bad = load("edge_grid.json")
        bad["name"] = "bad"
        bad["groups"][0]["grid"]["impactor.velocity"] = [100, -5]
        api = self.daemon.post("/api/v1/campaigns", bad).json()["error"]
        self.set_text(json.dumps(bad, indent=1))
        self.driver.find_element(By.ID, "submit").click()
        error = wait_for(lambda: self.driver.find_elements(By.CSS_SELECTOR, "#submit-outcome .error"), 15, "the error")[0]
        self.assertEqual(error.find_element(By.CSS_SELECTOR, ".pointer").text, api["field"])
        self.assertEqual(api["field"], "/groups/0/grid/impactor.velocity/1")
        self.shot("submit-error")
        # A dry run lists the jobs and stores nothing.
        good = load("edge_grid.json")
        good["name"] = "from-the-form"
        good["groups"] = [{"name": "two", "overrides": {"impactor.diameter": 1e-05},
                           "grid": {"impactor.edge_distance": [3e-06], "impactor.velocity": [150, 250]}}]
        self.set_text(json.dumps(good, indent=1))
        self.driver.find_element(By.ID, "dry-run").click()
        wait_for(lambda: self.driver.find_elements(By.ID, "dry-run-summary"), 15, "the dry run")
        self.assertEqual(len(self.driver.find_elements(By.CSS_SELECTOR, "#submit-outcome tbody tr")), 2)
        self.assertEqual(len(self.daemon.get("/api/v1/campaigns").json()["campaigns"]), before)
        self.shot("submit-dry-run")
        # Submitted: the page moves to the campaign, whose progress reaches 100% with no reload.
        marker = self.driver.execute_script("window.__noReload = Math.random(); return window.__noReload;")
        self.driver.find_element(By.ID, "submit").click()
        wait_for(lambda: "#/campaigns/" in self.driver.current_url, 15, "the campaign page")
        cid = int(self.driver.current_url.rsplit("/", 1)[1])
        self.assertEqual(self.daemon.get(f"/api/v1/campaigns/{cid}").json()["name"], "from-the-form")
        text = lambda: self.driver.find_element(By.ID, "campaign-progress").text
        wait_for(lambda: "100%" in text() and "2 complete" in text(), 180, "the submitted campaign's 100%")
        self.assertEqual(self.driver.execute_script("return window.__noReload;"), marker)
        self.assertEqual(len(self.driver.find_elements(By.CSS_SELECTOR, "#jobs tr[data-job]")), 2)
        self.assert_no_console_errors(expected_statuses=[422])

    def set_text(self, text):
        # Typing 2 kB through WebDriver is slow; set the value as a paste would, then tell the page.
        self.driver.execute_script(
            "const t = document.getElementById('campaign-json'); t.value = arguments[0];"
            "t.dispatchEvent(new Event('input'));", text)

    def test_usable_labels_keyboard_and_phone_width(self):
        pages = {"#/campaigns": "tr[data-campaign]", f"#/campaigns/{self.grid_id}": "td.cell",
                 f"#/jobs/{self.results[0]['job_id']}": "#force-chart canvas",
                 "#/results": "#results-table tr[data-job]", "#/submit": "#campaign-json"}
        for hash_, ready in pages.items():
            self.open(hash_, ready)
            unlabelled = self.driver.execute_script(
                "return [...document.querySelectorAll('input, select, textarea')]"
                ".filter((c) => !c.labels.length && !c.getAttribute('aria-label')).map((c) => c.outerHTML);")
            self.assertEqual(unlabelled, [], hash_)
            headers = self.driver.execute_script(
                "return [...document.querySelectorAll('canvas')].map((c) => c.getAttribute('aria-label'));")
            self.assertTrue(all(headers), hash_)
        # The keyboard: from a fresh load, Tab reaches the navigation and Enter follows it.
        self.open("#/campaigns", "tr[data-campaign]")
        self.driver.refresh()
        wait_for(lambda: self.driver.find_elements(By.CSS_SELECTOR, "tr[data-campaign]"), 30, "the reload")
        focused = lambda: self.driver.execute_script("return document.activeElement.textContent.trim();")
        for _ in range(10):
            ActionChains(self.driver).send_keys(Keys.TAB).perform()
            if focused() == "Results":
                break
        self.assertEqual(focused(), "Results")
        ActionChains(self.driver).send_keys(Keys.ENTER).perform()
        wait_for(lambda: self.driver.current_url.endswith("#/results"), 10, "the results page by keyboard")
        # A phone-sized window: the page itself never scrolls sideways (wide tables scroll in place).
        phone = browser(390, 844)
        try:
            for hash_, ready in pages.items():
                phone.get(self.base + hash_)
                wait_for(lambda: phone.find_elements(By.CSS_SELECTOR, ready), 30, ready)
                time.sleep(0.3)
                overflow = phone.execute_script(
                    "return document.documentElement.scrollWidth - document.documentElement.clientWidth;")
                self.assertLessEqual(overflow, 0, hash_)
                if hash_.startswith("#/campaigns/"):
                    phone.save_screenshot(os.path.join(ARTIFACTS, "campaign-phone.png"))
            self.assertEqual([e for e in phone.get_log("browser") if e["level"] == "SEVERE"], [])
        finally:
            phone.quit()

    # --- the token and the watch -----------------------------------------------------------------

    def test_off_loopback_the_page_needs_the_token(self):
        data = os.path.join(self.tmp, "guarded")
        token = os.path.join(self.tmp, "token")
        with open(token, "w") as f:
            f.write("s3cret-for-the-page\n")
        d = Daemon(BINARY, data, jobs=1, extra=["--bind", "0.0.0.0", "--token-file", token]).start()
        address = own_address()
        self.assertFalse(address.startswith("127."), f"this machine has no address off loopback ({address})")
        page = f"http://{address}:{d.port}/"
        driver = browser()
        try:
            auth = {"Authorization": "Bearer s3cret-for-the-page"}
            d.post("/api/v1/campaigns", {**load("edge_grid.json"), "name": "guarded-campaign"},
                   headers=auth)
            self.assertEqual(requests.get(d.url + "/api/v1/campaigns", timeout=10).status_code, 401)
            self.assertEqual(requests.get(page, timeout=10).status_code, 200)
            self.assertEqual(requests.get(page + "api/v1/campaigns", timeout=10).status_code, 401)
            driver.get(page + "#/campaigns")
            wait_for(lambda: driver.find_elements(By.ID, "token"), 15, "the token form")
            self.assertNotIn("guarded-campaign", driver.page_source)
            driver.save_screenshot(os.path.join(ARTIFACTS, "token.png"))
            driver.find_element(By.ID, "token").send_keys("wrong")
            driver.find_element(By.CSS_SELECTOR, ".token-form button").click()
            wait_for(lambda: driver.find_elements(By.CSS_SELECTOR, ".token-form .error"), 15, "the refusal")
            self.assertNotIn("guarded-campaign", driver.page_source)
            field = driver.find_element(By.ID, "token")
            field.clear()
            field.send_keys("s3cret-for-the-page")
            driver.find_element(By.CSS_SELECTOR, ".token-form button").click()
            wait_for(lambda: "guarded-campaign" in driver.find_element(By.TAG_NAME, "main").text, 15, "the campaigns")
            # Submitting works off loopback too (plain http is no secure context: the page must not
            # need crypto.randomUUID), with the token, and the new campaign appears.
            driver.get(page + "#/submit")
            wait_for(lambda: driver.find_elements(By.ID, "campaign-json"), 15, "the submit page")
            small = {**load("edge_grid.json"), "name": "submitted-off-loopback"}
            small["groups"] = small["groups"][1:]
            driver.execute_script(
                "const t = document.getElementById('campaign-json'); t.value = arguments[0];"
                "t.dispatchEvent(new Event('input'));", json.dumps(small))
            driver.find_element(By.ID, "submit").click()
            wait_for(lambda: "#/campaigns/" in driver.current_url, 15, "the campaign page off loopback")
            names = [c["name"] for c in requests.get(d.url + "/api/v1/campaigns", headers=auth, timeout=10).json()["campaigns"]]
            self.assertIn("submitted-off-loopback", names)
            # The only console errors are the refused requests before the token was right.
            errors = [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"]
            self.assertTrue(errors)
            self.assertEqual([m for m in errors if "401" not in m], [])
        finally:
            driver.quit()
            for c in (1, 2):
                d.post(f"/api/v1/campaigns/{c}/cancel", headers={"Authorization": "Bearer s3cret-for-the-page"})
            d.stop()
            d.close()

    def test_watch_endpoint_waits_for_a_change(self):
        # A quiet daemon of its own: nothing commits unless the test does.
        d = Daemon(BINARY, os.path.join(self.tmp, "quiet"), jobs=1).start()
        try:
            g = d.get("/api/v1/events?since=0").json()["generation"]
            started = time.time()
            idle = d.get(f"/api/v1/events?since={g}&wait=2").json()
            self.assertGreaterEqual(time.time() - started, 1.9)
            self.assertEqual((idle["changed"], idle["generation"]), (False, g))
            out = {}

            def watch():
                out["reply"] = d.get(f"/api/v1/events?since={g}&wait=30").json()
                out["at"] = time.time()

            t = threading.Thread(target=watch)
            t.start()
            time.sleep(1)
            submitted = time.time()
            cid = d.submit({**load("edge_grid.json"), "name": "wakes-the-watch"})["campaign"]["id"]
            t.join(40)
            self.assertTrue(out["reply"]["changed"])
            self.assertGreater(out["reply"]["generation"], g)
            self.assertLess(out["at"] - submitted, 5)  # woken by the commit, not by the wait running out
            self.assertIn("wakes-the-watch", [c["name"] for c in out["reply"]["campaigns"]])
            # A dry run says what a submission would do: after a cancel, every point runs again.
            d.post(f"/api/v1/campaigns/{cid}/cancel")
            d.wait_campaign(cid, timeout=60)
            plan = d.post("/api/v1/campaigns?dry_run=true", {**load("edge_grid.json"), "name": "again"}).json()
            self.assertEqual((plan["jobs_new"], plan["jobs_reused"]), (6, 0), plan)
            self.assertTrue(all(j["runs_again"] and j["existing_job"] for j in plan["jobs"]), plan)
            self.assertEqual({j["existing_state"] for j in plan["jobs"]}, {"CANCELED"})
        finally:
            d.stop()
            d.close()
        d = self.daemon
        for bad in ["since=-1", "wait=51", "wait=x", "since=1&since=2", "other=1"]:
            self.assertEqual(d.get("/api/v1/events?" + bad).status_code, 400, bad)
        plan = d.post("/api/v1/campaigns?dry_run=true", load("edge_grid.json")).json()
        self.assertEqual((plan["jobs_new"], plan["jobs_reused"]), (0, 6), plan)
        self.assertFalse(any(j["runs_again"] for j in plan["jobs"]))
        # Pages of other sites: a foreign Origin is refused, and so is a rebound name (no token here).
        r = d.post("/api/v1/campaigns?dry_run=true", load("edge_grid.json"), headers={"Origin": "http://evil.example"})
        self.assertEqual((r.status_code, r.json()["error"]["code"]), (403, "cross_origin"))
        r = d.post(f"/api/v1/campaigns/{self.long_id}/cancel", headers={"Origin": "null"})
        self.assertEqual(r.status_code, 403)
        self.assertEqual(d.get(f"/api/v1/jobs/{d.jobs(self.long_id)[0]['id']}").json()["state"], "RUNNING")
        same = d.post("/api/v1/campaigns?dry_run=true", load("edge_grid.json"),
                      headers={"Origin": f"http://127.0.0.1:{d.port}"})
        self.assertEqual(same.status_code, 200)
        r = d.get("/api/v1/campaigns", headers={"Host": f"evil.example:{d.port}"})
        self.assertEqual((r.status_code, r.json()["error"]["code"]), (403, "not_loopback"))
        for host in [f"localhost:{d.port}", f"127.0.0.1:{d.port}", f"127.1.2.3:{d.port}", "localhost"]:
            self.assertEqual(d.get("/api/v1/campaigns", headers={"Host": host}).status_code, 200, host)
        self.assertEqual(d.get("/health", headers={"Host": "evil.example"}).status_code, 200)
        self.assertEqual(d.post("/assets/js/main.js", "x").status_code, 405)
        r = d.get("/")
        self.assertEqual(r.status_code, 200)
        self.assertIn("script-src 'self'", r.headers["Content-Security-Policy"])
        self.assertEqual(d.get("/", headers={"If-None-Match": r.headers["ETag"]}).status_code, 304)
        self.assertEqual(d.get("/assets/vendor/chart.min.js").headers["Content-Type"], "text/javascript; charset=utf-8")
        self.assertEqual(d.get("/assets/nothing.js").status_code, 404)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
