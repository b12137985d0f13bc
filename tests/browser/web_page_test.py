"""gaitoptd's web page in a real browser: Debian's headless Chromium driven by python3-selenium,
against the real gaitoptd and solver started here on an ephemeral loopback port. Steps run in
order and share one browser, one server's database and the jobs they make:

  the page and its files without the token, with the security headers; a refused stride shown
  beside the stride field; the bundled example submitted through the form, its page when it
  succeeds; the animation playing with the stance foot on the
  ground, the scrubber at T/2 showing the sample nearest T/2; the actuator tables equal to the
  result's metrics; a robot and a joint named <script> shown as text; the table's pages; a
  running job's progress advancing in the table, its live progress on its page and its cancel; the token asked for once; no alert and no
  console error anywhere.

Screenshots go to ARTIFACTS (the build's test-artifacts/) on every run. Run by ctest
(tests/browser/CMakeLists.txt) with GAITOPTD, CHROMIUM, CHROMEDRIVER, MODELS, EXAMPLES, WORKDIR
and ARTIFACTS set. Nothing is skipped: a missing browser or driver fails the test.
"""
import html.parser
import json
import os
import re
import shutil
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "service"))
from gaitoptd_harness import Server, long_job, remove_db  # noqa: E402

from selenium import webdriver  # noqa: E402
from selenium.common.exceptions import NoAlertPresentException  # noqa: E402
from selenium.webdriver.chrome.service import Service  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.support.ui import Select, WebDriverWait  # noqa: E402

GAITOPTD = os.environ["GAITOPTD"]
CHROMIUM = os.environ["CHROMIUM"]
CHROMEDRIVER = os.environ["CHROMEDRIVER"]
MODELS = os.environ["MODELS"]
EXAMPLES = os.environ["EXAMPLES"]
WORKDIR = os.environ["WORKDIR"]
ARTIFACTS = os.environ["ARTIFACTS"]

SCRIPT_NAME = "<script>alert(1)</script>"
TOKEN = "browser-test-t0ken"

# Alerts are recorded, not shown, in every document the browser opens (injected by the
# DevTools protocol before the page's own script; the page's CSP does not apply to it).
RECORD_ALERTS = """
window.__alerts = [];
for (const name of ["alert", "confirm", "prompt"]) {
  window[name] = (message) => { window.__alerts.push(name + ": " + String(message)); };
}
"""

# What the side view draws, read back in one call: the time shown, the sample, the phase, the
# physical stance foot, the view's mapping from world to pixels and every drawn point.
READ_VIEW = """
const v = document.querySelector("svg.side-view");
if (!v || v.dataset.sample === undefined) return null;
const num = (e, a) => Number(e.getAttribute(a));
const ground = v.querySelector("[data-role=ground]");
const foot = (side) => { const c = v.querySelector(`circle[data-foot=${side}]`); return [num(c, "cx"), num(c, "cy")]; };
return {
  time: Number(v.dataset.time), step: Number(v.dataset.step), sample: Number(v.dataset.sample),
  phase: v.dataset.phase, stance: v.dataset.stance,
  scale: Number(v.dataset.scale), oh: Number(v.dataset.originH), ov: Number(v.dataset.originV),
  ground: num(ground, "y1"),
  feet: {left: foot("left"), right: foot("right")},
  joints: [...v.querySelectorAll("circle.joint")].map((c) => [Number(c.dataset.body), num(c, "cx"), num(c, "cy")]),
  segments: [...v.querySelectorAll("line.segment")].map((l) => [num(l, "x1"), num(l, "y1"), num(l, "x2"), num(l, "y2")]),
};
"""


def chromium():
    for path, what in ((CHROMIUM, "chromium"), (CHROMEDRIVER, "chromium-driver")):
        if not (path and os.access(path, os.X_OK)):
            raise RuntimeError(f"{what} not found at {path!r}: install it (scripts/install-deps.sh)")
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    profile = tempfile.mkdtemp(prefix="gaitopt-chromium-", dir=WORKDIR)
    # Headless on this machine's closed network: no background connections, a fresh profile.
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run", "--disable-extensions",
                 "--window-size=1400,1000", f"--user-data-dir={profile}"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": RECORD_ALERTS})
    return driver, profile


class InlineScript(html.parser.HTMLParser):
    """Counts what a CSP without 'unsafe-inline' would refuse: inline scripts, event-handler
    attributes, style attributes and elements."""

    def __init__(self):
        super().__init__()
        self.found = []
        self._in_script = False

    def handle_starttag(self, tag, attrs):
        names = [a for a, _ in attrs]
        if tag == "script":
            self._in_script = True
            if "src" not in names:
                self.found.append("a <script> without src")
        if tag == "style" or "style" in names:
            self.found.append(f"inline style on <{tag}>")
        self.found += [f"{a} on <{tag}>" for a in names if a.startswith("on")]

    def handle_endtag(self, tag):
        if tag == "script":
            self._in_script = False

    def handle_data(self, data):
        if self._in_script and data.strip():
            self.found.append("script text inside <script>")


class WebPage(unittest.TestCase):
    db = os.path.join(WORKDIR, "web_page_test.db")
    server = None
    driver = None
    profile = None
    shared = {}
    logs = []  # every browser log entry, with the step it came in

    @classmethod
    def setUpClass(cls):
        os.makedirs(WORKDIR, exist_ok=True)
        os.makedirs(ARTIFACTS, exist_ok=True)
        remove_db(cls.db)
        WebPage.server = Server(GAITOPTD, cls.db, "--workers", "1", "--no-dds").start()
        WebPage.driver, WebPage.profile = chromium()

    @classmethod
    def tearDownClass(cls):
        if cls.driver:
            cls.driver.quit()
        if cls.server:
            cls.server.stop()
        if cls.profile:
            shutil.rmtree(cls.profile, ignore_errors=True)
        remove_db(cls.db)

    def setUp(self):
        self.d = WebPage.driver
        self.allowed_network_errors = []

    def tearDown(self):
        # Every console entry of the step, and the refusals it provoked on purpose.
        for entry in self.d.get_log("browser"):
            WebPage.logs.append((self.id(), entry, list(self.allowed_network_errors)))
        self.assertEqual([], self.d.execute_script("return window.__alerts || []"), "an alert ran")

    # helpers

    def wait(self, condition, timeout=30, message=""):
        return WebDriverWait(self.d, timeout, poll_frequency=0.1).until(
            lambda d: condition(), message)

    def open(self, fragment=""):
        self.d.get(self.server.url + "/" + fragment)
        self.wait(lambda: self.d.execute_script("return document.readyState") == "complete")

    def screenshot(self, name, down_to=None):
        """The window, or with `down_to` (a CSS selector) the page down to that element's top."""
        if down_to:
            height = self.d.execute_script(
                "return document.querySelector(arguments[0]).getBoundingClientRect().top", down_to)
            self.d.set_window_size(1400, int(min(max(height, 600), 2400)) + 130)  # + browser frame
        path = os.path.join(ARTIFACTS, name)
        self.assertTrue(self.d.save_screenshot(path), path)
        if down_to:
            self.d.set_window_size(1400, 1000)
        return path

    def text(self, css):
        return self.d.find_element(By.CSS_SELECTOR, css).get_attribute("textContent")

    def api(self, path, token=None):
        headers = {"Authorization": f"Bearer {token}"} if token else None
        status, _, body = self.server.request("GET", path, headers=headers)
        self.assertEqual(status, 200, body)
        return json.loads(body)

    def row(self, job_id):
        """The job's row of the table, read in one call (the table is redrawn every second
        while a job runs): {status, cells (their text), iteration}, or None."""
        return self.d.execute_script("""
            const r = document.querySelector(`#jobs-table tr[data-job-id="${arguments[0]}"]`);
            if (!r) return null;
            const cells = [...r.querySelectorAll("td")];
            return {status: r.dataset.status, cells: cells.map((c) => c.textContent),
                    iteration: cells[6].dataset.iteration === undefined ? null : Number(cells[6].dataset.iteration)};
            """, job_id)

    def open_row(self, job_id):
        self.d.execute_script(
            "document.querySelector(`#jobs-table tr[data-job-id=\"${arguments[0]}\"] a`).click()", job_id)
        self.wait(lambda: self.d.current_url.endswith(f"#/jobs/{job_id}"))

    def wait_row_status(self, job_id, statuses, timeout):
        return self.wait(lambda: (r := self.row(job_id)) is not None and r["status"] in statuses
                         and r["status"], timeout, f"job {job_id} never showed {statuses} in the table")

    def view(self):
        return self.d.execute_script(READ_VIEW)

    def wait_animation(self):
        return self.wait(self.view, 60, "the animation never appeared")

    # steps

    def test_1_the_page_and_its_files_need_no_token_and_carry_the_security_headers(self):
        for path, media in (("/", "text/html"), ("/web/app.js", "text/javascript"),
                            ("/web/app.css", "text/css"), ("/web/favicon.svg", "image/svg+xml")):
            with self.subTest(path):
                status, headers, body = self.server.request("GET", path)
                self.assertEqual(status, 200)
                self.assertEqual(headers["Content-Type"].split(";")[0], media)
                self.assertEqual(headers["X-Content-Type-Options"], "nosniff")
                csp = [d.strip() for d in headers["Content-Security-Policy"].split(";")]
                self.assertIn("default-src 'self'", csp)
                self.assertNotIn("unsafe-inline", headers["Content-Security-Policy"])
                self.assertNotIn("unsafe-eval", headers["Content-Security-Policy"])
        page = self.server.request("GET", "/")[2].decode()
        parser = InlineScript()
        parser.feed(page)
        self.assertEqual([], parser.found, "the page has what its CSP refuses")
        self.assertIsNone(re.search(r"(src|href)=\"(https?:)?//", page), "the page loads from elsewhere")
        self.assertEqual(self.server.request("GET", "/web/no_such_file.js")[0], 404)

    def test_2_a_stride_the_api_refuses_shows_its_message_beside_the_stride_field(self):
        self.open()
        self.wait(lambda: Select(self.d.find_element(By.ID, "f-model")).first_selected_option
                  .get_attribute("value") == "five_link_runner", 30, "the models never loaded")
        stride = self.d.find_element(By.ID, "f-stride")
        stride.clear()
        stride.send_keys("-1")
        self.allowed_network_errors.append(("/v1/jobs", 400))
        self.d.find_element(By.ID, "submit-form").click()
        shown = self.wait(lambda: self.text('[data-error-for="gait.stride"]'), 30,
                          "no error beside the stride field")
        # The API's own words for the very job the form sent.
        job = {"model": {"bundled": "five_link_runner"},
               "gait": {"stride": -1, "period": 0.5, "stance": "left"}, "cost": {"type": "net_work"}}
        status, _, body = self.server.request("POST", "/v1/jobs", json.dumps(job))
        error = json.loads(body)["error"]
        self.assertEqual((status, error["field"]), (400, "gait.stride"))
        self.assertEqual(shown, error["message"])
        self.assertIn("invalid", stride.get_attribute("class"))
        for other in ("gait.period", "model", "cost", ""):
            self.assertEqual("", self.text(f'[data-error-for="{other}"]'), other)
        self.screenshot("form_with_error.png")

    def test_3_the_example_submitted_through_the_form_succeeds(self):
        stride = self.d.find_element(By.ID, "f-stride")
        stride.clear()
        stride.send_keys("0.5")
        self.d.find_element(By.ID, "submit-form").click()
        submitted = self.wait(lambda: self.d.find_element(By.ID, "submitted")
                              .get_attribute("data-job-id"), 30, "the submission never answered")
        self.assertEqual("", self.text('[data-error-for="gait.stride"]'), "the old error stayed")
        # The form's job is the bundled example, key for key.
        with open(os.path.join(EXAMPLES, "five_link_running.json")) as f:
            self.assertEqual(self.api(f"/v1/jobs/{submitted}")["spec"], json.load(f))
        iterations = []
        shot = False
        deadline = time.monotonic() + 600
        while time.monotonic() < deadline:
            r = self.row(submitted)
            status = r["status"] if r else None
            it = r["iteration"] if r else None
            if it is not None and (not iterations or it != iterations[-1]):
                iterations.append(it)
                if not shot and len(iterations) >= 2:
                    self.screenshot("jobs_table.png")
                    shot = True
            if status in ("succeeded", "failed", "cancelled"):
                break
            time.sleep(0.15)
        self.assertEqual(status, "succeeded", f"the example ended {status}")
        # It may end within a refresh of the table (about a second); a longer job's progress
        # advancing is test_6c's.
        self.assertEqual(iterations, sorted(iterations), "the iteration went backwards")
        # Its row shows the job's summary.
        texts = self.row(submitted)["cells"]
        self.assertEqual(texts[1:6], ["succeeded", "five_link_runner", "0.5", "0.5", "net_work"])
        self.assertEqual(texts[6], "converged")
        if not shot:
            self.screenshot("jobs_table.png")
        WebPage.shared["job"] = submitted
        WebPage.shared["result"] = self.api(f"/v1/jobs/{submitted}/result")
        WebPage.shared["poses"] = self.api(f"/v1/jobs/{submitted}/poses")
        self.open_row(submitted)
        self.wait_animation()

    def test_4_the_animation_plays_with_the_stance_foot_on_the_ground_and_scrubs_to_t_half(self):
        poses = self.shared["poses"]
        stride, period = poses["gait"]["stride"], poses["gait"]["period"]
        first = self.wait_animation()
        # It plays: the drawn positions move between frames.
        time.sleep(0.3)
        second = self.view()
        self.assertNotEqual((first["time"], first["segments"]), (second["time"], second["segments"]))
        # Over the steps shown (four periods, looping), the stance foot of each support frame
        # sits on the ground line, and at its landing point x = k S, within a pixel. Frames are
        # read until both feet were seen in support (a loaded machine reads fewer per second).
        support, steps, stances = 0, set(), set()
        deadline = time.monotonic() + 8 * period + 20.0
        while time.monotonic() < deadline and (support < 20 or len(stances) < 2 or len(steps) < 3):
            v = self.view()
            if v["phase"] == "support":
                x, y = v["feet"][v["stance"]]
                self.assertLessEqual(abs(y - v["ground"]), 1.0, f"the stance foot left the ground: {v}")
                self.assertLessEqual(abs(x - (v["oh"] + v["scale"] * v["step"] * stride)), 1.0,
                                     f"the stance foot slid: {v}")
                support += 1
                steps.add(v["step"])
                stances.add(v["stance"])
            time.sleep(0.02)
        self.assertGreaterEqual(support, 20, "too few support frames seen")
        self.assertGreaterEqual(len(steps), 3, f"support seen in steps {steps} only")
        self.assertEqual(stances, {"left", "right"}, "the legs were not swapped between steps")

        # Paused and scrubbed to t = T/2: the pose drawn is the sample nearest T/2.
        play = self.d.find_element(By.ID, "play")
        play.click()
        self.assertEqual(play.text, "Play")
        self.d.execute_script(
            "const s = document.getElementById('scrubber'); s.value = String(arguments[0]);"
            "s.dispatchEvent(new Event('input'));", period / 2)
        v = self.view()
        distance = [abs(t - period / 2) for t in poses["t"]]
        nearest = [i for i, dist in enumerate(distance) if dist == min(distance)]
        self.assertIn(v["sample"], nearest)
        self.assertEqual(v["step"], 0)
        i = v["sample"]

        def pixel(p):
            return [v["oh"] + v["scale"] * p[0], v["ov"] - v["scale"] * p[2]]

        for body, cx, cy in v["joints"]:
            for got, want in zip((cx, cy), pixel(poses["origins"][i][body])):
                self.assertAlmostEqual(got, want, delta=0.01)
        for side in ("left", "right"):
            for got, want in zip(v["feet"][side], pixel(poses["feet"][side]["positions"][i])):
                self.assertAlmostEqual(got, want, delta=0.01)
        time.sleep(0.3)
        self.assertEqual(self.view()["sample"], i, "the paused animation moved")
        self.d.execute_script("window.scrollTo(0, 0)")
        shot = self.screenshot("job_page.png", down_to="#figures-panel")
        self.assertTrue(os.path.getsize(shot) > 10000)

    def test_5_the_actuator_tables_equal_the_result_metrics_to_the_digits_shown(self):
        metrics = self.shared["result"]["metrics"]

        def same(shown, value, where):
            digits = len(shown.split(".")[1]) if "." in shown else 0
            self.assertLessEqual(abs(float(shown) - value), 0.5 * 10 ** -digits + 1e-12,
                                 f"{where}: shows {shown}, the result has {value}")

        for table, joints in (("#actuators", metrics["joints"]),
                              ("#actuators-mean", metrics["left_right_mean"])):
            rows = self.d.find_elements(By.CSS_SELECTOR, f"{table} tbody tr")
            self.assertEqual(len(rows), len(joints), table)
            for row, joint in zip(rows, joints):
                cells = {c.get_attribute("data-key"): c.get_attribute("textContent")
                         for c in row.find_elements(By.TAG_NAME, "td")}
                self.assertEqual(cells.pop("joint"), joint["joint"])
                self.assertEqual(set(cells), set(joint) - {"joint"}, table)
                for key, shown in cells.items():
                    same(shown, joint[key], f"{table} {joint['joint']} {key}")
        totals = self.d.find_elements(By.CSS_SELECTOR, "#totals td")
        self.assertEqual(len(totals), 5)
        for cell in totals:
            key = cell.get_attribute("data-key")
            same(cell.get_attribute("textContent"), metrics[key], key)

        # The validity report marks exactly the failing checks; the summary and figures are there.
        checks = self.shared["result"]["validity"]["checks"]
        rows = self.d.find_elements(By.CSS_SELECTOR, "#validity tbody tr")
        self.assertEqual([r.get_attribute("data-ok") for r in rows], [str(c["ok"]).lower() for c in checks])
        self.assertEqual([("failing" in r.get_attribute("class")) for r in rows], [not c["ok"] for c in checks])
        self.assertEqual([r.find_element(By.TAG_NAME, "td").get_attribute("textContent") for r in rows],
                         [c["name"] for c in checks])
        self.assertIn("converged", self.text("#convergence"))
        plots = self.api(f"/v1/jobs/{self.shared['job']}")["links"]["plots"]
        self.wait(lambda: len(self.d.find_elements(By.CSS_SELECTOR, "#figures figure svg")) == len(plots),
                  30, "the figures never appeared")
        links = [a.get_attribute("href") for a in self.d.find_elements(By.CSS_SELECTOR, "#downloads a")]
        base = f"{self.server.url}/v1/jobs/{self.shared['job']}"
        self.assertEqual(links, [base + "/result", base + "/result?format=csv", base + "/poses"])

    def test_6_a_robot_and_joint_named_script_show_as_text_and_run_nothing(self):
        with open(os.path.join(MODELS, "five_link_runner.urdf")) as f:
            urdf = f.read()
        escaped = "&lt;script&gt;alert(1)&lt;/script&gt;"
        urdf = urdf.replace('<robot name="five_link_runner">', f'<robot name="{escaped}">')
        urdf = urdf.replace('<joint name="left_hip"', f'<joint name="{escaped}"')
        job = {"model": {"urdf": urdf, "name": SCRIPT_NAME,
                         "contacts": {"left": {"link": "left_shin", "point": [0, 0, -0.3]},
                                      "right": {"link": "right_shin", "point": [0, 0, -0.3]}},
                         "mirror": [[SCRIPT_NAME, "right_hip"], ["left_knee", "right_knee"]]},
               "gait": {"stride": 0.5, "period": 0.5}, "samples": 200,
               # The same robot under other names: the first job's optimum is this one's too,
               # so one iteration from it converges (the tolerance is relative to its gradient).
               "solver": {"gradient_tolerance": 1.0},
               "initial_guess": self.shared["result"]["solution"]}
        self.open()
        self.d.find_element(By.CSS_SELECTOR, "#json-box summary").click()
        box = self.d.find_element(By.ID, "job-json")
        self.d.execute_script("arguments[0].value = arguments[1]", box, json.dumps(job, indent=1))
        self.d.find_element(By.ID, "submit-json").click()
        job_id = self.wait(lambda: self.d.find_element(By.ID, "submitted").get_attribute("data-job-id"),
                           30, "the JSON job was not accepted: " + self.text("#json-error"))
        self.assertEqual("succeeded", self.wait_row_status(job_id, ("succeeded", "failed"), 300))
        self.assertEqual(self.row(job_id)["cells"][2], SCRIPT_NAME)
        self.open_row(job_id)
        self.wait_animation()
        self.wait(lambda: self.text("[data-bind=summary]").startswith(SCRIPT_NAME + ", "), 30,
                  "the robot's name is not shown as text")
        self.wait(lambda: self.d.find_elements(By.CSS_SELECTOR, "#actuators tbody tr"))
        joints = [c.get_attribute("textContent") for c in
                  self.d.find_elements(By.CSS_SELECTOR, '#actuators td[data-key="joint"]')]
        self.assertEqual(joints[0], SCRIPT_NAME)
        self.assertIn(f"right_hip/{SCRIPT_NAME}",
                      [c.get_attribute("textContent") for c in
                       self.d.find_elements(By.CSS_SELECTOR, '#actuators-mean td[data-key="joint"]')])
        # In the figures' legends too, as text; and the page holds its own script only.
        self.wait(lambda: SCRIPT_NAME in self.text("#figures"), 30, "no figure names the joint")
        self.assertEqual(self.d.execute_script(
            "return [...document.querySelectorAll('script')].map((s) => s.getAttribute('src'))"),
            ["/web/app.js"])
        time.sleep(0.5)
        with self.assertRaises(NoAlertPresentException):
            self.d.switch_to.alert.text
        WebPage.shared["script_job"] = job_id

    def test_6b_the_table_pages_newest_first_with_the_apis_cursor(self):
        newest, oldest = self.shared["script_job"], self.shared["job"]
        self.open("#/?limit=1")

        def page():
            return self.d.execute_script("""
                return {ids: [...document.querySelectorAll("#jobs-table tbody tr")].map((r) => r.dataset.jobId),
                        newer: document.getElementById("page-newer").disabled,
                        older: document.getElementById("page-older").disabled,
                        number: document.getElementById("page-number").textContent};""")

        want = {"ids": [newest], "newer": True, "older": False, "number": "page 1"}
        self.wait(lambda: page() == want, 30, f"page 1 is {page()}")
        self.d.find_element(By.ID, "page-older").click()
        # The last page: the API gives no next cursor.
        want = {"ids": [oldest], "newer": False, "older": True, "number": "page 2"}
        self.wait(lambda: page() == want, 30, f"page 2 is {page()}")
        self.d.find_element(By.ID, "page-newer").click()
        want = {"ids": [newest], "newer": True, "older": False, "number": "page 1"}
        self.wait(lambda: page() == want, 30, f"back on page 1: {page()}")

    def test_6c_a_running_job_advances_in_the_table_shows_live_progress_on_its_page_and_cancels(self):
        status, _, body = self.server.request("POST", "/v1/jobs", long_job())
        self.assertEqual(status, 202, body)
        job_id = json.loads(body)["id"]
        self.open()
        iterations = []

        def advanced():
            r = self.row(job_id)
            it = r["iteration"] if r else None
            if it is not None and (not iterations or it != iterations[-1]):
                iterations.append(it)
            return len(iterations) >= 3

        self.wait(advanced, 120, f"the table's progress never advanced: {iterations}")
        self.assertEqual(iterations, sorted(iterations), "the iteration went backwards")
        self.open(f"#/jobs/{job_id}")

        def progress():
            return self.d.execute_script("""
                const p = document.getElementById("progress");
                const f = (n) => p.querySelector(`[data-progress=${n}]`).textContent;
                return {shown: !p.hidden, iteration: f("iteration"), elapsed: Number(f("elapsed")),
                        status: document.querySelector("[data-bind=status]").textContent};""")

        first = self.wait(lambda: (p := progress())["status"] == "running" and p["elapsed"] > 0 and p,
                          120, "the job's page never showed it running")
        self.assertTrue(first["shown"])
        self.wait(lambda: progress()["elapsed"] > first["elapsed"], 30, "the elapsed time stood still")
        self.d.find_element(By.ID, "cancel-job").click()
        self.wait(lambda: progress()["status"] == "cancelled", 30, "the cancel did not stop the job")
        self.assertFalse(progress()["shown"])
        self.assertIn("cancelled", self.text("[data-bind=error]"))

    def test_7_with_a_token_the_page_asks_for_it_once_and_then_everything_works(self):
        token_file = os.path.join(WORKDIR, "web_page_token")
        with open(token_file, "w") as f:
            f.write(TOKEN + "\n")
        self.server.stop()
        WebPage.server = Server(GAITOPTD, self.db, "--workers", "1", "--no-dds",
                                "--auth-token-file", token_file).start()
        job_id = self.shared["job"]
        # The page is served without the token, the data is not.
        self.assertEqual(self.server.request("GET", "/")[0], 200)
        self.assertEqual(self.server.request("GET", "/web/app.js")[0], 200)
        self.assertEqual(self.server.request("GET", "/v1/jobs")[0], 401)

        self.allowed_network_errors += [("/v1/jobs", 401), ("/v1/models", 401)]
        self.open()  # a new port, a new origin: no token in this tab's sessionStorage yet
        self.wait(lambda: self.d.find_element(By.ID, "token-panel").is_displayed(), 30,
                  "the page did not ask for the token")
        self.assertIn("401", self.text("#token-message"))
        self.assertIn("401", self.text("#page-error"))
        self.assertEqual([], self.d.find_elements(By.CSS_SELECTOR, "#jobs-table tbody tr"))
        # A wrong token is refused, and the page says so.
        self.d.find_element(By.ID, "token-input").send_keys("not-the-token")
        self.d.find_element(By.CSS_SELECTOR, "#token-form button").click()
        self.wait(lambda: "refused" in self.text("#token-message")
                  and self.d.find_element(By.ID, "token-panel").is_displayed(), 30,
                  "a wrong token was not reported")
        self.d.find_element(By.ID, "token-input").send_keys(TOKEN)
        self.d.find_element(By.CSS_SELECTOR, "#token-form button").click()
        self.wait(lambda: self.row(job_id) is not None, 30, "the jobs never loaded with the token")
        self.assertFalse(self.d.find_element(By.ID, "token-panel").is_displayed())
        self.assertEqual(self.d.execute_script("return sessionStorage.getItem('gaitopt.token')"), TOKEN)
        # Asked once: a reload keeps the token; the job's page loads everything with it.
        self.d.refresh()
        self.wait(lambda: self.row(job_id) is not None, 30, "the jobs did not load after a reload")
        self.assertFalse(self.d.find_element(By.ID, "token-panel").is_displayed())
        self.open_row(job_id)
        self.wait_animation()
        plots = self.api(f"/v1/jobs/{job_id}", token=TOKEN)["links"]["plots"]
        self.wait(lambda: len(self.d.find_elements(By.CSS_SELECTOR, "#figures figure svg")) == len(plots),
                  30, "the figures never appeared with the token")
        self.assertEqual(len(self.d.find_elements(By.CSS_SELECTOR, "#actuators tbody tr")),
                         len(self.shared["result"]["metrics"]["joints"]))
        # A download sends the bearer header too (a plain link could not).
        downloads = os.path.join(WORKDIR, "downloads")
        shutil.rmtree(downloads, ignore_errors=True)
        os.makedirs(downloads)
        self.d.execute_cdp_cmd("Browser.setDownloadBehavior",
                               {"behavior": "allow", "downloadPath": downloads})
        self.d.find_element(By.CSS_SELECTOR, "#downloads a").click()
        target = os.path.join(downloads, f"{job_id}.json")
        self.wait(lambda: os.path.exists(target), 30, "the result JSON was not downloaded")
        time.sleep(0.3)
        with open(target) as f:
            self.assertEqual(json.load(f), self.shared["result"])
        self.assertFalse(self.d.find_element(By.ID, "page-error").is_displayed())

    def test_9_no_console_error_occurred_but_the_refusals_the_steps_asked_for(self):
        self.assertTrue(WebPage.logs, "no browser log was read: run with the steps before this one")
        unexpected, refusals = [], set()
        for step, entry, allowed in WebPage.logs:
            if entry["level"] not in ("SEVERE", "ERROR"):
                continue
            refused = re.search(r"(/v1/[^ ?]*)\S* - Failed to load resource: the server responded "
                                r"with a status of (\d+)", entry["message"])
            if entry["source"] == "network" and refused:
                seen = (re.sub(r"/j[0-9a-f]{16}", "/{id}", refused.group(1)), int(refused.group(2)))
                if seen in allowed:
                    refusals.add(seen[1])
                    continue
            unexpected.append(f"{step.split('.')[-1]}: {entry['source']}: {entry['message']}")
        self.assertEqual([], unexpected)
        # The log did hold the console's errors: the refusals provoked on purpose are in it.
        self.assertEqual(refusals, {400, 401})


if __name__ == "__main__":
    unittest.main(verbosity=2, failfast=True)
