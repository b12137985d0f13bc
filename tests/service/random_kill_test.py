"""gaitoptd under kill -9 at random instants: a stream of real jobs (submissions, some with an
Idempotency-Key re-sent after restarts as a retrying client would; cancellations of queued and
running jobs; reads of results and figures) against the real server with DDS on, killed
GAITOPT_KILLS times and restarted on the same database. After every kill, with the server
down, the database is opened read-only and checked (PRAGMA integrity_check, the jobs table
against results, figures and history), and after every restart over HTTP: no accepted job
lost, no finished job changed (status, result bytes, figure bytes), every stored result obeys
the laws of result_laws.py. After the last restart every job is let finish and everything is
read once more. docs/reliability.md "Random kills" describes it.

Environment: GAITOPTD, WORKDIR (required), GAITOPT (the client; used for the last reads),
GAITOPT_KILLS (default 10), GAITOPT_KILL_JOBS (default 50), GAITOPT_KILL_WORKERS (default 2),
GAITOPT_SEED (default: drawn and printed; the same seed replays the same plan: jobs, kill
modes and delays; the interleaving with the server's own timing is not replayable).
Run by ctest as gaitoptd_random_kill (tests/CMakeLists.txt), `make soak` with 100 kills.
"""
import collections
import hashlib
import http.client
import json
import os
import random
import sqlite3
import statistics
import subprocess
import threading
import time
import unittest

from gaitoptd_harness import Server, quick_job, remove_db
from result_laws import check_result, measures

GAITOPTD = os.environ["GAITOPTD"]
GAITOPT = os.environ.get("GAITOPT")
WORKDIR = os.environ["WORKDIR"]
KILLS = int(os.environ.get("GAITOPT_KILLS", "10"))
JOBS = int(os.environ.get("GAITOPT_KILL_JOBS", "50"))
WORKERS = int(os.environ.get("GAITOPT_KILL_WORKERS", "2"))
SEED = (int(os.environ["GAITOPT_SEED"]) if os.environ.get("GAITOPT_SEED")
        else random.SystemRandom().randrange(1, 2**31))
# After the last restart, every job must be final within this.
FINAL_TIMEOUT = float(os.environ.get("GAITOPT_KILL_FINAL_TIMEOUT", "1200"))

FINAL = ("succeeded", "failed", "cancelled")
STATUSES = ("queued", "running") + FINAL
# What a client sees when the server dies under it: refused, reset, a truncated answer.
CONNECTION_ERRORS = (OSError, http.client.HTTPException)
# Kill modes: what the kill instant is aimed at, and their weights.
MODES = {"submit": 0.25, "solve": 0.25, "finish": 0.25, "read": 0.15, "restart": 0.10}


def log(*args):
    print(*args, flush=True)


def sha(data):
    return hashlib.sha256(data).hexdigest()[:16]


class KilledServer(Server):
    """The harness's Server, with its stderr read line by line and timed (when jobs start and
    finish: the kill instants aim at them) and its stdout drained. GAITOPT_NO_DDS is dropped
    from its environment: DDS stays on (loopback only, gaitoptd's default)."""

    def start(self):
        env = {k: v for k, v in os.environ.items() if k != "GAITOPT_NO_DDS"}
        self.lines = []  # (monotonic time, line)
        self.running = {}  # job id -> monotonic time its run started
        self.finished = []  # (monotonic time, job id, status, seconds)
        self.changed = threading.Condition()
        self.proc = subprocess.Popen(
            [self.binary, "--port", "0", "--db", self.db, *self.extra],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
        self.started = time.monotonic()
        self.err_thread = threading.Thread(target=self._read_stderr, daemon=True)
        self.err_thread.start()
        line = self.proc.stdout.readline()
        if not line.startswith("gaitoptd listening on http://"):
            self.proc.kill()
            self.proc.wait()
            self.err_thread.join()
            raise RuntimeError(f"gaitoptd did not start: {line!r}; its stderr: "
                               f"{[l for _, l in self.lines]}")
        self.url = line.split()[-1]
        self.out_thread = threading.Thread(target=self.proc.stdout.read, daemon=True)
        self.out_thread.start()
        return self

    def _read_stderr(self):
        for line in self.proc.stderr:
            now = time.monotonic()
            line = line.rstrip("\n")
            words = line.split()
            with self.changed:
                self.lines.append((now, line))
                # "gaitoptd: job ID running (attempt N)", "gaitoptd: job ID succeeded after X s"
                if len(words) >= 4 and words[1] == "job":
                    job_id, what = words[2], words[3]
                    if what == "running":
                        self.running[job_id] = now
                    elif what in FINAL and len(words) >= 6 and words[4] == "after":
                        self.running.pop(job_id, None)
                        self.finished.append((now, job_id, what, float(words[5])))
                    elif what == "interrupted":
                        self.running.pop(job_id, None)
                self.changed.notify_all()

    def _join(self):
        self.err_thread.join(timeout=10)
        self.out_thread.join(timeout=10)
        self.proc.stdout.close()
        self.proc.stderr.close()

    def kill9(self):
        self.proc.kill()  # SIGKILL
        self.proc.wait()
        self._join()

    def terminate(self, timeout=60.0):
        t0 = time.monotonic()
        self.proc.terminate()
        code = self.proc.wait(timeout=timeout)
        self._join()
        return code, time.monotonic() - t0

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
            self._join()

    def stderr_text(self):
        with self.changed:
            return "\n".join(l for _, l in self.lines)


class Job:
    def __init__(self, index, body, key, cancel_plan, epoch):
        self.index = index
        self.body = body
        self.key = key  # Idempotency-Key or None
        self.cancel_plan = cancel_plan  # None, "queued" or "running"
        self.epoch = epoch  # the epoch (between two kills) it is first submitted in
        self.id = None
        self.accepted = False  # got a 202 (first or replayed)
        self.pending = False  # keyed, its answer lost: re-sent after the restart
        self.unknown = False  # no key, its answer lost: it may or may not exist
        self.adopted = False  # an unknown one found in the store
        self.final = None  # the first final status seen
        self.result = None  # the first result bytes read
        self.figures = {}  # name -> digest of the first bytes read
        self.cancel_answer = None
        self.last_status = None

    def tracked(self):
        return self.id is not None and (self.accepted or self.adopted)


class Ledger:
    """What the client saw and what every later read must agree with."""

    def __init__(self):
        self.lock = threading.RLock()
        self.jobs = []
        self.by_id = {}
        self.violations = []  # (kind, message)
        self.counts = collections.Counter()
        self.measures = []  # measures() of every result checked

    def violation(self, kind, message):
        with self.lock:
            self.violations.append((kind, message))
        log(f"VIOLATION [{kind}] {message}")

    def count(self, what, n=1):
        with self.lock:
            self.counts[what] += n

    def tracked(self):
        with self.lock:
            return [j for j in self.jobs if j.tracked()]

    def set_id(self, job, job_id):
        with self.lock:
            other = self.by_id.get(job_id)
            if other is not None and other is not job:
                self.violation("duplicated", f"job {job_id} answered for job #{job.index} and "
                               f"job #{other.index}")
                return
            job.id = job_id
            self.by_id[job_id] = job

    def observe_status(self, job, status, where):
        with self.lock:
            self.count("status reads")
            if status not in STATUSES:
                self.violation("consistency", f"job {job.id}: status {status!r} ({where})")
                return
            job.last_status = status
            if job.final is None:
                if status in FINAL:
                    job.final = status
            elif status != job.final:
                self.violation("differing", f"job {job.id} was {job.final}, now {status} "
                               f"({where}): a final status changed")

    def observe_result(self, job, data, where):
        with self.lock:
            self.count("result reads")
            if job.result is None:
                job.result = data
                self.count("results checked by the laws")
                errors = check_result(data)
                for e in errors:
                    self.violation("laws", f"job {job.id} ({where}): {e}")
                if not errors:
                    self.measures.append(measures(data))
                return
            if data != job.result:
                base = os.path.join(WORKDIR, f"random_kill_{job.id}")
                with open(base + "_first.json", "wb") as f:
                    f.write(job.result)
                with open(base + "_later.json", "wb") as f:
                    f.write(data)
                self.violation("differing", f"job {job.id}: result bytes changed ({where}): "
                               f"{sha(job.result)} ({len(job.result)} B) -> {sha(data)} "
                               f"({len(data)} B); both in {base}_*.json")

    def observe_figure(self, job, name, data, where):
        with self.lock:
            self.count("figure reads")
            digest = sha(data)
            first = job.figures.setdefault(name, digest)
            if first != digest:
                self.violation("differing", f"job {job.id}: figure {name} changed ({where})")


class Epoch:
    """One server's life, from its start to its kill (or, for the last one, to the end)."""

    def __init__(self, number, server, plan, last):
        self.number = number
        self.server = server
        self.plan = plan
        self.last = last
        self.stop = threading.Event()  # the server was killed, or the last epoch ends
        self.burst = threading.Event()  # the client begins its submissions
        self.burst_posts = 0
        self.submitted = threading.Event()  # every submission and cancel done (last epoch)
        self.in_post = 0
        self.post_starts = 0
        self.in_read = 0
        self.flight = threading.Lock()


class RandomKill(unittest.TestCase):
    def setUp(self):
        os.makedirs(WORKDIR, exist_ok=True)
        self.db = os.path.join(WORKDIR, "random_kill.db")
        remove_db(self.db)
        self.ledger = Ledger()
        self.rng = random.Random(SEED)
        self.server = None
        self.solve_seconds = []
        self.kill_log = []
        self.integrity_checks = 0
        self.integrity_ok = 0
        self.restarts = 0
        self.shm_before = self._shm_entries()
        self.aimed_job = None

    def tearDown(self):
        if self.server:
            self.server.stop()

    # -- planning -------------------------------------------------------------------------

    def make_jobs(self):
        seen = set()
        for i in range(JOBS):
            while True:
                job = json.loads(quick_job())
                # quick_job with 4 control nodes and integration tolerance 1e-9: a real solve
                # of 1-3 s here (the default 10 nodes and 1e-12 take 5-15 s).
                job["solver"].update(nodes=4, integration_tolerance=1e-9, adjoint_tolerance=1e-8)
                job["gait"]["stride"] = round(0.5 + self.rng.uniform(-0.04, 0.04), 4)
                job["gait"]["period"] = round(0.5 + self.rng.uniform(-0.025, 0.025), 4)
                gait = (job["gait"]["stride"], job["gait"]["period"])
                if gait not in seen:
                    seen.add(gait)
                    break
            key = f"rk-{SEED}-{i}" if self.rng.random() < 0.5 else None
            cancel = self.rng.choices([None, "queued", "running"], [0.8, 0.1, 0.1])[0]
            epoch = i * KILLS // JOBS if KILLS else 0
            self.ledger.jobs.append(Job(i, json.dumps(job), key, cancel, epoch))

    def epoch_plan(self, number, calm_mean):
        mode = self.rng.choices(list(MODES), list(MODES.values()))[0]
        return {"mode": mode, "calm": self.rng.uniform(0.0, 2.0 * calm_mean),
                "u": self.rng.random(), "client_seed": self.rng.randrange(2**31),
                "reader_seed": self.rng.randrange(2**31)}

    def est_solve(self):
        return statistics.median(self.solve_seconds[-20:]) if self.solve_seconds else 2.0

    # -- the server -----------------------------------------------------------------------

    def start_server(self):
        self.server = KilledServer(GAITOPTD, self.db, "--workers", str(WORKERS)).start()
        return self.server

    @staticmethod
    def _shm_entries():
        try:
            return len(os.listdir("/dev/shm"))
        except OSError:
            return -1

    # -- the client -----------------------------------------------------------------------

    def post(self, epoch, job):
        """Submits (or re-submits) a job; False when the server died under it."""
        L = self.ledger
        headers = {"Idempotency-Key": job.key} if job.key else None
        with epoch.flight:
            epoch.in_post += 1
            epoch.post_starts += 1
        try:
            status, h, data = epoch.server.request("POST", "/v1/jobs", job.body, headers)
        except CONNECTION_ERRORS:
            with L.lock:
                if job.key:
                    job.pending = True
                    L.count("submissions whose answer was lost (keyed: re-sent)")
                elif not job.accepted:
                    job.unknown = True
                    L.count("submissions whose answer was lost (no key: not re-sent)")
            return False
        finally:
            with epoch.flight:
                epoch.in_post -= 1
        if status == 503:
            L.count("submissions refused 503")
            return True
        if status != 202:
            L.violation("consistency", f"POST job #{job.index}: {status} {data[:300]!r}")
            return True
        answer = json.loads(data)
        with L.lock:
            replayed = h.get("Idempotent-Replayed") == "true"
            if job.id is not None and answer["id"] != job.id:
                L.violation("duplicated", f"job #{job.index} (key {job.key}) was {job.id}, "
                            f"its re-sent submission answered {answer['id']}")
                return True
            if job.id is not None and not replayed:
                L.violation("duplicated", f"job #{job.index}: re-sent with key {job.key}, "
                            "answered without Idempotent-Replayed")
            if job.id is None:
                L.set_id(job, answer["id"])
            if replayed:
                L.count("replayed Idempotency-Key answers")
                if job.pending:
                    L.count("lost answers found by the retry (replayed)")
            else:
                L.count("jobs accepted (202)")
                if job.pending:
                    L.count("lost answers re-sent and accepted anew")
            job.accepted = True
            job.pending = False
            L.observe_status(job, answer["status"], "POST answer")
        return True

    def cancel(self, epoch, job):
        try:
            status, _, data = epoch.server.request("DELETE", f"/v1/jobs/{job.id}")
        except CONNECTION_ERRORS:
            return False
        L = self.ledger
        with L.lock:
            if status in (200, 202, 409):
                job.cancel_answer = job.cancel_answer or status
                L.count(f"cancels answered {status}")
                if status != 409:
                    L.observe_status(job, json.loads(data)["status"], "DELETE answer")
            else:
                L.violation("consistency", f"DELETE {job.id}: {status} {data[:300]!r}")
        return True

    def client(self, epoch):
        """Submissions, re-sent keys, cancels; then polls until the epoch ends."""
        rng = random.Random(epoch.plan["client_seed"])
        L = self.ledger
        try:
            if not epoch.last and epoch.plan["mode"] != "restart":
                if epoch.stop.wait(epoch.plan["calm"]):
                    return
            with L.lock:
                retries = [j for j in L.jobs if j.pending]
                new = [j for j in L.jobs if j.epoch <= epoch.number and j.id is None
                       and not j.unknown and not j.pending]
                # The jobs to cancel while queued go last in the burst: the others fill the
                # workers ahead of them.
                new.sort(key=lambda j: j.cancel_plan == "queued")
                keyed = [j for j in L.jobs if j.key and j.accepted]
                replays = rng.sample(keyed, min(len(keyed), 5)) if not epoch.last else keyed
            epoch.burst_posts = len(retries) + len(new) + len(replays)
            epoch.burst.set()
            for job in retries + new:
                if not self.post(epoch, job):
                    return
                if job in new and job.cancel_plan == "queued" and job.id:
                    if not self.cancel(epoch, job):
                        return
            for job in replays:
                if not self.post(epoch, job):
                    return
            # Cancels of running jobs: polled until they run, cancelled some time into the run.
            while not epoch.stop.is_set():
                with L.lock:
                    todo = [j for j in L.jobs if j.tracked() and j.cancel_answer is None
                            and j.final is None and (j.cancel_plan == "running" or (
                                j.cancel_plan == "queued" and j.epoch < epoch.number))]
                    unsubmitted = [j for j in L.jobs if j.pending or (
                        j.id is None and not j.unknown and j.epoch <= epoch.number)]
                if epoch.last and unsubmitted:
                    for job in unsubmitted:
                        if not self.post(epoch, job):
                            return
                    epoch.stop.wait(0.2)
                    continue
                if not todo:
                    break
                for job in todo:
                    status, _, data = epoch.server.request("GET", f"/v1/jobs/{job.id}")
                    if status != 200:
                        continue
                    state = json.loads(data)["status"]
                    L.observe_status(job, state, "client poll")
                    if state == "queued" and job.cancel_plan == "queued":
                        if not self.cancel(epoch, job):
                            return
                    elif state == "running":
                        if epoch.stop.wait(rng.uniform(0.0, 0.8)):
                            return
                        if not self.cancel(epoch, job):
                            return
                if epoch.stop.wait(0.1):
                    return
        except CONNECTION_ERRORS:
            return
        finally:
            epoch.submitted.set()

    def reader(self, epoch):
        """Reads statuses, results and figures of random jobs until the epoch ends."""
        rng = random.Random(epoch.plan["reader_seed"])
        L = self.ledger
        server = epoch.server
        try:
            while not epoch.stop.is_set():
                jobs = L.tracked()
                if not jobs:
                    epoch.stop.wait(0.05)
                    continue
                if rng.random() < 0.1:
                    self.read_listing(server, "listing")
                job = rng.choice(jobs)
                status, _, data = server.request("GET", f"/v1/jobs/{job.id}")
                if status == 404:
                    L.violation("lost", f"job {job.id} (#{job.index}): 404 after it was accepted")
                    continue
                detail = json.loads(data)
                L.observe_status(job, detail["status"], "GET job")
                if "result" in detail["links"]:
                    self.read_result(epoch, job, "reader")
                    plots = detail["links"].get("plots", [])
                    if plots:
                        self.read_figure(epoch, job, rng.choice(plots), "reader")
                epoch.stop.wait(rng.uniform(0.01, 0.1))
        except CONNECTION_ERRORS:
            return

    def read_result(self, epoch, job, where):
        with epoch.flight:
            epoch.in_read += 1
        try:
            status, _, data = epoch.server.request("GET", f"/v1/jobs/{job.id}/result")
        finally:
            with epoch.flight:
                epoch.in_read -= 1
        if status == 200:
            self.ledger.observe_result(job, data, where)
        elif status != 404 or job.final == "succeeded":
            self.ledger.violation("consistency",
                                  f"GET result of {job.id} ({job.final}): {status} {data[:200]!r}")

    def read_figure(self, epoch, job, path, where):
        name = path.rsplit("/", 1)[-1][: -len(".svg")]
        with epoch.flight:
            epoch.in_read += 1
        try:
            status, h, data = epoch.server.request("GET", path)
        finally:
            with epoch.flight:
                epoch.in_read -= 1
        if status == 200 and h.get("Content-Type", "").startswith("image/svg+xml"):
            self.ledger.observe_figure(job, name, data, where)
        else:
            self.ledger.violation("consistency", f"GET {path}: {status}")

    def read_listing(self, server, where):
        """Every job of the listing, page by page: none twice, none lost. Lost means accepted
        before the listing was asked for: a job accepted while its pages are read may miss
        them."""
        with self.ledger.lock:
            accepted_before = [j.id for j in self.ledger.jobs if j.accepted]
        listed, cursor = [], None
        while True:
            path = "/v1/jobs?limit=100" + (f"&cursor={cursor}" if cursor else "")
            status, _, data = server.request("GET", path)
            page = json.loads(data)
            listed += page["jobs"]
            cursor = page["next_cursor"]
            if not cursor:
                break
        ids = [j["id"] for j in listed]
        L = self.ledger
        if len(ids) != len(set(ids)):
            L.violation("duplicated", f"the listing names a job twice ({where})")
        with L.lock:
            for j in listed:
                job = L.by_id.get(j["id"])
                if job is not None and job.tracked():
                    L.observe_status(job, j["status"], where)
            missing = [job_id for job_id in accepted_before if job_id not in set(ids)]
        for job_id in missing:
            L.violation("lost", f"job {job_id} is not in the listing ({where})")
        return ids

    # -- checks ---------------------------------------------------------------------------

    def check_store(self, when):
        """The database with the server down, read-only."""
        L = self.ledger
        self.integrity_checks += 1
        conn = sqlite3.connect(f"file:{self.db}?mode=ro", uri=True, timeout=10)
        try:
            integrity = conn.execute("PRAGMA integrity_check").fetchall()
            if integrity == [("ok",)]:
                self.integrity_ok += 1
            else:
                L.violation("integrity", f"{when}: PRAGMA integrity_check: {integrity[:5]}")
            fk = conn.execute("PRAGMA foreign_key_check").fetchall()
            if fk:
                L.violation("integrity", f"{when}: PRAGMA foreign_key_check: {fk[:5]}")
            jobs = {row[0]: row for row in conn.execute(
                "SELECT id, status, spec, COALESCE(idempotency_key, ''), finished_at, "
                "cancel_requested, error_code, termination, attempts FROM jobs")}
            results = dict(conn.execute("SELECT job_id, result_json FROM results"))
            figures = collections.defaultdict(dict)
            for job_id, name, svg in conn.execute("SELECT job_id, name, svg FROM figures"):
                figures[job_id][name] = svg
            history = collections.defaultdict(list)
            for job_id, status, reason in conn.execute(
                    "SELECT job_id, status, reason FROM status_history ORDER BY rowid"):
                history[job_id].append((status, reason))
        finally:
            conn.close()

        def bad(message):
            L.violation("consistency", f"{when}: {message}")

        for job_id, (_, status, spec, key, finished_at, cancel, code, term, _) in jobs.items():
            if status not in STATUSES:
                bad(f"job {job_id}: status {status!r}")
            if status == "succeeded" and job_id not in results:
                bad(f"job {job_id} succeeded without a row in results")
            if job_id in results and status not in ("succeeded", "failed"):
                bad(f"job {job_id} is {status} with a result")
            if figures.get(job_id) and job_id not in results:
                bad(f"job {job_id} has figures without a result")
            if (finished_at > 0) != (status in FINAL):
                bad(f"job {job_id} is {status} with finished_at {finished_at}")
            h = [s for s, _ in history.get(job_id, [])]
            if not h or h[0] != "queued" or h[-1] != status:
                bad(f"job {job_id} is {status}, its history {h}")
            if sum(s in FINAL for s in h) > (1 if status in FINAL else 0):
                bad(f"job {job_id} finished more than once: history {h}")
            if job_id in results:
                try:
                    c = json.loads(results[job_id])["convergence"]
                    if (status == "succeeded") != (c["converged"] is True):
                        bad(f"job {job_id} is {status}, its result converged={c['converged']}")
                    if status == "failed" and code != c["termination"]:
                        bad(f"job {job_id} failed with {code!r}, result says {c['termination']!r}")
                except (ValueError, KeyError) as e:
                    bad(f"job {job_id}: its result does not parse: {e}")
        with L.lock:
            for job in L.jobs:
                if job.accepted and job.id not in jobs:
                    L.violation("lost", f"{when}: accepted job {job.id} (#{job.index}) is not "
                                "in the database")
                if job.tracked() and job.id in jobs and jobs[job.id][3] != (job.key or ""):
                    bad(f"job {job.id}: key {jobs[job.id][3]!r}, submitted with {job.key!r}")
            # Jobs the client was never told about: only from submissions whose answer was lost.
            for job_id, row in jobs.items():
                if job_id in L.by_id:
                    continue
                match = [j for j in L.jobs if (j.unknown or j.pending) and j.id is None
                         and j.body == row[2]]
                if len(match) == 1:
                    job = match[0]
                    L.set_id(job, job_id)
                    if job.unknown:
                        job.adopted = True
                        L.count("lost answers whose job was stored (no key: found in the store)")
                else:
                    L.violation("duplicated", f"{when}: job {job_id} in the database matches "
                                f"{len(match)} submissions whose answer was lost")
            for job_id, row in jobs.items():
                job = L.by_id.get(job_id)
                if job is None:
                    continue
                L.observe_status(job, row[1], when)
                if job_id in results:
                    L.observe_result(job, results[job_id].encode(), when)
                for name, svg in figures.get(job_id, {}).items():
                    L.observe_figure(job, name, svg.encode(), when)
        return jobs, history

    def check_http(self, server, when, figures="one"):
        """Every job the client knows, over HTTP, right after a restart."""
        L = self.ledger
        epoch = Epoch(-1, server, {}, False)
        self.read_listing(server, when)
        rng = random.Random(SEED + len(self.kill_log))
        for job in L.tracked():
            status, _, data = server.request("GET", f"/v1/jobs/{job.id}")
            if status != 200:
                L.violation("lost", f"{when}: GET job {job.id} (#{job.index}): {status}")
                continue
            detail = json.loads(data)
            L.observe_status(job, detail["status"], when)
            if "result" in detail["links"]:
                self.read_result(epoch, job, when)
                plots = detail["links"].get("plots", [])
                for path in (plots if figures == "all" else rng.sample(plots, min(1, len(plots)))):
                    self.read_figure(epoch, job, path, when)

    # -- kills ----------------------------------------------------------------------------

    def wait_kill_instant(self, epoch):
        """Sleeps until the plan's kill instant; returns what it aimed at."""
        plan, server, u = epoch.plan, epoch.server, epoch.plan["u"]
        mode = plan["mode"]
        est = self.est_solve()
        if mode == "restart":
            # Recovery's re-queued runs starting, the checks' first requests.
            time.sleep(max(0.0, server.started + u * 0.3 - time.monotonic()))
            return mode
        if mode == "submit":
            # Into the burst, then at a request in flight.
            if not (epoch.burst.wait(plan["calm"] + 30) and epoch.burst_posts):
                return "submit (no submissions: at the end of the calm)"
            # The k-th request of the burst, k drawn, as soon as it is in flight.
            k = 1 + int(u * epoch.burst_posts)
            if not self.wait_in_flight(epoch, "in_post", lambda: epoch.post_starts >= k):
                return "submit (none in flight)"
            time.sleep(u * 0.001)
            return mode
        time.sleep(plan["calm"])
        if mode == "read":
            if not self.wait_in_flight(epoch, "in_read"):
                return "read (none in flight within 5 s)"
            time.sleep(u * 0.0005)
            return mode
        # solve: some time into a run; finish: the end of a run (its result, figures, the
        # store's transaction, the DDS publication), found from its progress.
        if mode == "finish":
            return self.wait_run_end(epoch)
        deadline = time.monotonic() + 15
        with server.changed:
            while True:
                now = time.monotonic()
                if mode == "solve":
                    if server.running:
                        start = max(server.running.values())
                        target = max(now, start + 0.05) + u * 0.8 * est
                        break
                else:
                    ahead = [s + est * (0.75 + 0.5 * u) for s in server.running.values()]
                    ahead = [t for t in ahead if t > now]
                    if ahead:
                        target = min(ahead)
                        break
                if now > deadline or not server.changed.wait(deadline - now):
                    return f"{mode} (no job running within 15 s)"
        time.sleep(max(0.0, target - time.monotonic()))
        return mode

    @staticmethod
    def wait_in_flight(epoch, what, also=lambda: True, timeout=5.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with epoch.flight:
                if getattr(epoch, what) and also():
                    return True
            time.sleep(0.0005)
        return False

    def wait_run_end(self, epoch):
        """Follows a run from its first iteration, polling its progress every 5 ms. Its last
        iteration is the one whose gradient norm meets the jobs' convergence test (0.5 of the
        initial norm: quick_job's gradient tolerance); the initial norm is not reported, but
        on these jobs the last iteration's norm is 0.475-0.552 of the first iteration's and the
        one before 0.54-0.69 (measured), so 0.555 of it marks the last iteration, now and then
        the one before. Then the solver samples the step, draws the figures and stores them
        (about 35 ms here) and publishes on DDS: the kill follows within 0-100 ms."""
        server, u = epoch.server, epoch.plan["u"]
        deadline = time.monotonic() + 30
        tried = set()
        while True:
            with server.changed:
                while not [j for j in server.running if j not in tried]:
                    if not server.changed.wait(max(0.0, deadline - time.monotonic())):
                        return "finish (no run followed from its start within 30 s)"
                fresh = [j for j in server.running if j not in tried]
                job_id = max(fresh, key=server.running.get)
            tried.add(job_id)
            first = None
            while time.monotonic() < deadline:
                status, _, data = server.request("GET", f"/v1/jobs/{job_id}")
                job = json.loads(data)
                if job["status"] != "running":
                    if first is None:
                        break
                    return f"finish (missed: {job['status']} before its last iteration was seen)"
                p = job["progress"] or {}
                iteration = p.get("iteration")
                if first is None:
                    if iteration is None:
                        time.sleep(0.005)
                        continue
                    if iteration != 1:
                        break  # joined too late: another run
                    first = p["gradient_norm"]
                elif p["gradient_norm"] <= 0.555 * first:
                    time.sleep(u * 0.1)
                    self.aimed_job = job_id
                    return "finish"
                time.sleep(0.005)
            if time.monotonic() >= deadline:
                return "finish (no end of a run within 30 s)"

    @staticmethod
    def snapshot(epoch):
        """What is in flight, taken just before the kill."""
        server = epoch.server
        t_kill = time.monotonic()
        with server.changed:
            running = {j: t_kill - t for j, t in server.running.items()}
            finished = [(t_kill - t, j, s) for t, j, s, _ in server.finished if t <= t_kill]
        with epoch.flight:
            in_post, in_read = epoch.in_post, epoch.in_read
        return t_kill, running, finished, in_post, in_read

    def describe_kill(self, epoch, aimed, snapshot):
        server = epoch.server
        t_kill, running, finished, in_post, in_read = snapshot
        since_finish = min((d for d, _, _ in finished), default=None)
        record = {
            "epoch": epoch.number, "aimed": aimed, "uptime_s": round(t_kill - server.started, 3),
            "running": {j: round(d, 3) for j, d in running.items()},
            "post_in_flight": in_post, "read_in_flight": in_read,
            "since_last_finish_s": None if since_finish is None else round(since_finish, 4),
        }
        self.kill_log.append(record)
        L = self.ledger
        L.count(f"kills aimed at: {aimed.split(' ')[0]}")
        if in_post:
            L.count("kills with a submission in flight")
        if in_read:
            L.count("kills with a result or figure read in flight")
        if running:
            L.count("kills with a job running")
        if running and max(running.values()) > 0.75 * self.est_solve():
            L.count("kills in the last quarter of a run (result, figures, store)")
        if since_finish is not None and since_finish < 0.1:
            L.count("kills within 100 ms after a job finished (DDS publication)")
        log(f"kill {len(self.kill_log)}/{KILLS}: aimed at {aimed}, {record['uptime_s']} s after "
            f"start; running {record['running']}; POST in flight {in_post}, read in flight "
            f"{in_read}; last finish {record['since_last_finish_s']} s before")

    def harvest_solve_times(self, server):
        with server.changed:
            for _, _, status, secs in server.finished:
                if status == "succeeded":
                    self.solve_seconds.append(secs)
            if any("DDS is off" in l for _, l in server.lines):
                self.ledger.violation("consistency", "gaitoptd ran with DDS off: "
                                      + server.stderr_text()[-500:])
            for _, l in server.lines:
                if "BUG" in l or "not published on DDS" in l or "cannot store" in l:
                    self.ledger.count(f"server log: {l.split(':', 2)[-1].strip()[:60]}")

    # -- the run --------------------------------------------------------------------------

    def guarded(self, target, *args):
        """A thread's body: an exception of the harness itself is reported, not lost."""
        def run():
            try:
                target(*args)
            except Exception as e:  # noqa: BLE001 - any harness failure fails the test
                import traceback
                self.ledger.violation("harness", f"{target.__name__}: {e!r}\n"
                                      + traceback.format_exc())
        return threading.Thread(target=run, daemon=True)

    def run_epoch_threads(self, epoch):
        threads = [self.guarded(self.client, epoch), self.guarded(self.reader, epoch)]
        for t in threads:
            t.start()
        return threads

    def check_after_restart(self, epoch):
        """check_http, tolerating the kill only when this epoch's kill aims at the restart."""
        when = f"after restart {self.restarts}"
        try:
            self.check_http(epoch.server, when)
            self.ledger.count("HTTP checks after a restart completed")
        except CONNECTION_ERRORS as e:
            if epoch.plan["mode"] == "restart":
                self.ledger.count("HTTP checks after a restart cut by a kill aimed at the restart")
            else:
                self.ledger.violation("consistency", f"{when}: {e!r}")

    def test_random_kills(self):
        t0 = time.monotonic()
        L = self.ledger
        log(f"random kills: seed {SEED} (replay: GAITOPT_SEED={SEED} GAITOPT_KILLS={KILLS} "
            f"GAITOPT_KILL_JOBS={JOBS}), {KILLS} kills, {JOBS} jobs, {WORKERS} workers, "
            f"database {self.db}")
        self.make_jobs()
        # Kills spread over the stream: the calm before each aims at the expected total work.
        work = JOBS * 2.0 / min(WORKERS, 1.3)
        calm_mean = min(10.0, max(1.0, work / max(KILLS, 1) - 1.5))
        plans = [self.epoch_plan(e, calm_mean) for e in range(KILLS + 1)]
        server = self.start_server()
        for number in range(KILLS + 1):
            last = number == KILLS
            epoch = Epoch(number, server, plans[number], last)
            checker = None
            if number > 0:
                if epoch.plan["mode"] == "restart" and not last:
                    checker = self.guarded(self.check_after_restart, epoch)
                    checker.start()
                else:
                    self.check_after_restart(epoch)
            threads = self.run_epoch_threads(epoch)
            if checker:
                threads.append(checker)
            if not last:
                aimed = self.wait_kill_instant(epoch)
                snapshot = self.snapshot(epoch)
                server.kill9()
                epoch.stop.set()
                self.describe_kill(epoch, aimed, snapshot)
                for t in threads:
                    t.join(timeout=120)
                self.harvest_solve_times(server)
                jobs, _ = self.check_store(f"after kill {number + 1}")
                if aimed == "finish" and self.aimed_job in jobs:
                    landed = jobs[self.aimed_job][1]
                    where = ("after its commit" if landed in FINAL
                             else "before its commit: re-queued")
                    L.count(f"kills at the end of a run: {where}")
                    self.kill_log[-1]["end_of_run"] = f"{self.aimed_job} {landed}: {where}"
                    log(f"  the run of {self.aimed_job} ended {landed}: the kill landed {where}")
                server = self.start_server()
                self.restarts += 1
                continue
            # The last epoch: everything submitted, everything let finish, all read again.
            epoch.submitted.wait(FINAL_TIMEOUT)
            deadline = time.monotonic() + FINAL_TIMEOUT
            while time.monotonic() < deadline:
                with L.lock:
                    open_jobs = [j for j in L.jobs if j.tracked() and j.final is None]
                    unsubmitted = [j for j in L.jobs if j.id is None and not j.unknown]
                if not open_jobs and not unsubmitted:
                    break
                time.sleep(1.0)
                self.read_listing(server, "waiting for the last jobs")
            epoch.stop.set()
            for t in threads:
                t.join(timeout=120)
            for job in L.tracked():
                if job.final is None:
                    L.violation("lost", f"job {job.id} (#{job.index}) not final "
                                f"{FINAL_TIMEOUT:.0f} s after the last restart: {job.last_status}")
            for job in L.jobs:
                if job.id is None and not job.unknown:
                    L.violation("lost", f"job #{job.index} was never accepted")
            self.check_http(server, "at the end", figures="all")
            self.check_client(server)
            # Every keyed job re-sent once more: the same job, replayed.
            for job in L.jobs:
                if job.key and job.accepted:
                    self.post(Epoch(-1, server, {}, True), job)
            self.harvest_solve_times(server)
            code, _ = server.terminate()
            if code != 0:
                L.violation("consistency", f"gaitoptd exited {code} on SIGTERM")
            jobs, history = self.check_store("at the end")
            for job_id, row in jobs.items():
                if row[1] not in FINAL:
                    L.violation("lost", f"job {job_id} is {row[1]} in the store at the end")
        self.report(time.monotonic() - t0, jobs, history)

    def check_client(self, server):
        """The last reads of the results through the gaitopt client: the same bytes."""
        if not GAITOPT:
            return
        L = self.ledger
        for job in L.tracked():
            if job.result is None:
                continue
            p = subprocess.run([GAITOPT, "--server", server.url, "result", job.id],
                               capture_output=True, timeout=120)
            if p.returncode != 0:
                L.violation("consistency", f"gaitopt result {job.id}: exit {p.returncode}: "
                            f"{p.stderr[-300:]!r}")
            else:
                L.observe_result(job, p.stdout, "gaitopt result")
                L.count("results read by the gaitopt client")

    def report(self, seconds, jobs, history):
        L = self.ledger
        final = collections.Counter(j.final for j in L.tracked())
        attempts = collections.Counter(row[8] for row in jobs.values())
        requeued = sum(reason.startswith("re-queued") for h in history.values() for _, reason in h)
        cancels_200_not_cancelled = [j.id for j in L.tracked()
                                     if j.cancel_answer == 200 and j.final != "cancelled"]
        for job_id in cancels_200_not_cancelled:
            L.violation("consistency", f"job {job_id}: cancelled while queued (200), "
                        "ended otherwise")
        cancels_202 = collections.Counter(j.final for j in L.tracked() if j.cancel_answer == 202)
        kinds = collections.Counter(k for k, _ in L.violations)
        m = L.measures
        summary = {
            "seed": SEED, "kills": len(self.kill_log), "restarts": self.restarts,
            "jobs_planned": JOBS, "workers": WORKERS, "seconds": round(seconds, 1),
            "jobs_accepted": sum(j.accepted for j in L.jobs),
            "jobs_adopted": sum(j.adopted for j in L.jobs),
            "jobs_in_store": len(jobs),
            "final_statuses": dict(final),
            "attempts": dict(sorted(attempts.items())),
            "re_queued_by_restart": requeued,
            "cancel_202_final": dict(cancels_202),
            "lost": kinds["lost"], "duplicated": kinds["duplicated"],
            "differing": kinds["differing"], "laws": kinds["laws"],
            "consistency": kinds["consistency"],
            "integrity_checks": self.integrity_checks, "integrity_ok": self.integrity_ok,
            "counts": dict(sorted(L.counts.items())),
            "max_energy_error": max((x["energy_error"] for x in m), default=None),
            "median_energy_error": statistics.median([x["energy_error"] for x in m]) if m else None,
            "max_impact_error": max((x["impact_error"] for x in m), default=None),
            "max_joint_sum_error": max((x["joint_sum_error"] for x in m), default=None),
            "max_power_error": max((x["power_error"] for x in m), default=None),
            "max_residual": max((x["residual"] for x in m), default=None),
            "max_end_error": max((x["end_error"] for x in m), default=None),
            "median_solve_s": round(self.est_solve(), 2),
            "dev_shm_entries_before_after": [self.shm_before, self._shm_entries()],
            "kill_log": self.kill_log,
        }
        with open(os.path.join(WORKDIR, "random_kill_summary.json"), "w") as f:
            json.dump(summary, f, indent=1)
        log("\n== random kills: summary ==")
        for k, v in summary.items():
            if k not in ("counts", "kill_log"):
                log(f"{k}: {v}")
        for k, v in summary["counts"].items():
            log(f"  {k}: {v}")
        log(f"(seed {SEED}; summary in {os.path.join(WORKDIR, 'random_kill_summary.json')})")
        self.assertEqual(0, kinds["lost"], "accepted jobs lost")
        self.assertEqual(0, kinds["duplicated"], "jobs duplicated")
        self.assertEqual(0, kinds["differing"], "finished jobs changed")
        self.assertEqual(0, kinds["laws"], "results breaking the laws")
        self.assertEqual(0, kinds["integrity"], "integrity checks failed")
        self.assertEqual(self.integrity_checks, self.integrity_ok)
        self.assertEqual(KILLS + 1, self.integrity_checks)
        self.assertEqual(0, kinds["consistency"], "inconsistent answers or store")
        self.assertEqual(0, kinds["harness"], "the harness itself failed")
        self.assertEqual(KILLS, len(self.kill_log))
        self.assertGreater(final["succeeded"], 0)


if __name__ == "__main__":
    unittest.main(verbosity=2)
