"""Several gaitoptd on one PostgreSQL database (a server the test starts itself: initdb into a
temporary folder, a Unix socket in it): the jobs table is their shared queue. Real solves are
submitted round robin and run exactly once, each server serving the same bytes; a server
killed or frozen while it runs a job loses it to another when its lease expires, and the job's
trajectory is published on DDS once; a cancel on one server stops a job running on another; an
Idempotency-Key holds across servers; the database restarts under a stream of jobs and nothing
accepted is lost.

Every server runs with --lease 2 (a run not renewed for 2 s may be taken over) and one solver
thread, so that three of them on this machine's two cores still share the work.

Run by ctest (tests/CMakeLists.txt) with GAITOPTD, GAITOPT_LISTEN and WORKDIR set.
"""
import collections
import json
import os
import signal
import subprocess
import threading
import time
import unittest

from gaitoptd_harness import Postgres, Server, long_job, quick_job

GAITOPTD = os.environ["GAITOPTD"]
LISTEN = os.environ["GAITOPT_LISTEN"]
WORKDIR = os.environ["WORKDIR"]
LOG = os.path.join(WORKDIR, "several_servers_gaitoptd.log")
LEASE = 2.0  # [s]

DOMAIN = str(100 + (os.getpid() + 37) % 100)
PREFIX = f"gaitopt_servers_{os.getpid()}"

FINAL = ("succeeded", "failed", "cancelled")


class Trajectories:
    """gaitopt-listen on the servers' DDS domain, its lines collected as they arrive."""

    def __init__(self):
        self.proc = subprocess.Popen(
            [LISTEN, "--domain", DOMAIN, "--topic-prefix", PREFIX, "--depth", "100",
             "--timeout", "3600"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.lines = []
        self.matched = threading.Event()
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.append(line)
            if line.startswith("gaitopt-listen: matched"):
                self.matched.set()

    def published(self):
        """How many trajectories each job id arrived with."""
        return collections.Counter(line.split()[1] for line in list(self.lines)
                                   if line.startswith("trajectory "))

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.reader.join(timeout=10)
        self.proc.stderr.close()


class SeveralServersTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        os.makedirs(WORKDIR, exist_ok=True)
        cls.pg = Postgres()

    @classmethod
    def tearDownClass(cls):
        cls.pg.stop()

    def setUp(self):
        name = self.id().split(".")[-1][:40]
        self.pg.create_database(name)
        self.db = self.pg.conninfo(name)
        self.servers = {}

    def tearDown(self):
        for s in self.servers.values():
            s.stop()

    def start(self, server_id, *extra):
        s = Server(GAITOPTD, self.db, "--server-id", server_id, "--lease", str(LEASE),
                   "--workers", "1", "--shutdown", "cancel", "--dds-domain", DOMAIN,
                   "--dds-topic-prefix", PREFIX, *extra, log=LOG).start()
        self.servers[server_id] = s
        return s

    def wait_final(self, server, ids, timeout=600.0):
        deadline = time.monotonic() + timeout
        jobs = {}
        for job_id in ids:
            jobs[job_id] = server.wait_status(job_id, FINAL, max(1.0, deadline - time.monotonic()))
        return jobs

    def history(self, server, job_id):
        status, detail = server.json("GET", f"/v1/jobs/{job_id}")
        self.assertEqual(status, 200, detail)
        return [(h["status"], h["reason"]) for h in detail["history"]]

    def assert_ran_once_to_success(self, server, job_id, attempts=1):
        status, job = server.json("GET", f"/v1/jobs/{job_id}")
        self.assertEqual(job["status"], "succeeded", job)
        self.assertEqual(job["attempts"], attempts, job)
        statuses = [s for s, _ in self.history(server, job_id)]
        self.assertEqual(statuses.count("succeeded"), 1, statuses)
        self.assertEqual(statuses.count("running"), attempts, statuses)
        return job

    def test_twelve_jobs_round_robin_run_once_and_every_server_serves_the_same_bytes(self):
        dds = Trajectories()
        try:
            servers = [self.start(name) for name in ("a", "b", "c")]
            self.assertTrue(dds.matched.wait(60), "the listener matched no server")
            ids = []
            for i in range(12):
                status, job = servers[i % 3].json("POST", "/v1/jobs", quick_job())
                self.assertEqual(status, 202, job)
                ids.append(job["id"])
            self.wait_final(servers[0], ids)
            ran_on = collections.Counter()
            for job_id in ids:
                job = self.assert_ran_once_to_success(servers[1], job_id)
                ran_on[job["server"]] += 1
                bodies = {s.request("GET", f"/v1/jobs/{job_id}/result")[2] for s in servers}
                self.assertEqual(len(bodies), 1, f"{job_id}: the servers differ")
                figures = {s.request("GET", f"/v1/jobs/{job_id}/plots/joint_angles.svg")[2]
                           for s in servers}
                self.assertEqual(len(figures), 1)
            self.assertTrue(set(ran_on) <= {"a", "b", "c"}, ran_on)
            self.assertGreaterEqual(len(ran_on), 2, f"one server ran every job: {ran_on}")
            # Every route on every server: the same list, the queue (the database's) empty.
            pages = {json.dumps(s.json("GET", "/v1/jobs?limit=20")[1]["jobs"][0]["id"])
                     for s in servers}
            self.assertEqual(pages, {json.dumps(ids[-1])})
            for s in servers:
                status, _, text = s.request("GET", "/metrics")
                self.assertIn(b"gaitopt_queue_depth 0\n", text)
            deadline = time.monotonic() + 60
            while sum(dds.published().values()) < 12 and time.monotonic() < deadline:
                time.sleep(0.1)
            time.sleep(1.0)  # a second publication of any job would arrive by now
        finally:
            dds.stop()
        self.assertEqual(dds.published(), collections.Counter({i: 1 for i in ids}))

    def test_a_killed_or_frozen_server_loses_its_job_to_another_and_it_is_published_once(self):
        dds = Trajectories()
        try:
            self.start("a")
            self.start("b")
            self.assertTrue(dds.matched.wait(60))
            # kill -9 of the server running a job: another finishes it once its lease expires.
            status, job = self.servers["a"].json("POST", "/v1/jobs", quick_job())
            killed_job = job["id"]
            running = self.servers["a"].wait_status(killed_job, {"running"})
            victim = running["server"]
            survivor = "b" if victim == "a" else "a"
            self.servers[victim].kill9()
            done = self.servers[survivor].wait_status(killed_job, FINAL)
            self.assertEqual(done["server"], survivor)
            self.assert_ran_once_to_success(self.servers[survivor], killed_job, attempts=2)
            self.assertIn(("queued", "re-queued: its server stopped renewing its lease"),
                          self.history(self.servers[survivor], killed_job))
            # The killed server restarted rejoins: it serves every job and runs new ones.
            back = self.start(victim)
            status, _, result = back.request("GET", f"/v1/jobs/{killed_job}/result")
            self.assertEqual(status, 200)
            self.assertEqual(result,
                             self.servers[survivor].request(
                                 "GET", f"/v1/jobs/{killed_job}/result")[2])

            # A server frozen (SIGSTOP) longer than the lease while it runs a job: the other
            # takes the job over; woken, the frozen one finds its lease gone and writes and
            # publishes nothing.
            status, job = back.json("POST", "/v1/jobs", quick_job())
            frozen_job = job["id"]
            running = back.wait_status(frozen_job, {"running"})
            frozen = self.servers[running["server"]]
            other = next(s for s in self.servers.values() if s is not frozen)
            frozen.proc.send_signal(signal.SIGSTOP)
            try:
                done = other.wait_status(frozen_job, FINAL)
            finally:
                frozen.proc.send_signal(signal.SIGCONT)
            self.assertNotEqual(done["server"], running["server"])
            self.assert_ran_once_to_success(other, frozen_job, attempts=2)
            result = other.request("GET", f"/v1/jobs/{frozen_job}/result")[2]
            time.sleep(2 * LEASE)  # the woken server's run ends; its result would be written
            self.assertEqual(frozen.request("GET", f"/v1/jobs/{frozen_job}/result")[2], result)
            self.assertEqual(frozen.json("GET", f"/v1/jobs/{frozen_job}")[1]["attempts"], 2)
            time.sleep(1.0)
        finally:
            dds.stop()
        published = dds.published()
        self.assertEqual(published[killed_job], 1, published)
        self.assertEqual(published[frozen_job], 1, published)

    def test_cancel_and_idempotency_keys_hold_across_servers(self):
        a, b = self.start("a"), self.start("b")
        status, job = a.json("POST", "/v1/jobs", long_job())
        self.assertEqual(status, 202, job)
        running = a.wait_status(job["id"], {"running"})
        runner = self.servers[running["server"]]
        elsewhere = b if runner is a else a
        status, answer = elsewhere.json("DELETE", f"/v1/jobs/{job['id']}")
        self.assertEqual(status, 202, answer)
        self.assertTrue(answer["cancel_requested"])
        t0 = time.monotonic()
        cancelled = elsewhere.wait_status(job["id"], FINAL, timeout=60)
        took = time.monotonic() - t0
        self.assertEqual(cancelled["status"], "cancelled", cancelled)
        self.assertLess(took, 2.0, "the cancel took longer than 2 s to reach the other server")
        self.assertEqual(cancelled["error"]["code"], "cancelled")

        # One key, replayed on the other server: the same job; another body: 409 on either.
        status, first = a.json("POST", "/v1/jobs", quick_job(), headers={"Idempotency-Key": "k1"})
        self.assertEqual(status, 202, first)
        status, headers, data = b.request("POST", "/v1/jobs", quick_job(),
                                          headers={"Idempotency-Key": "k1"})
        self.assertEqual(status, 202)
        self.assertEqual(json.loads(data)["id"], first["id"])
        self.assertEqual(headers["Idempotent-Replayed"], "true")
        other_body = json.loads(quick_job())
        other_body["gait"]["stride"] = 0.6
        for s in (a, b):
            status, error = s.json("POST", "/v1/jobs", json.dumps(other_body),
                                   headers={"Idempotency-Key": "k1"})
            self.assertEqual(status, 409, error)
            self.assertEqual(error["error"]["code"], "idempotency_key_reused")
        self.wait_final(b, [first["id"]])
        self.assert_ran_once_to_success(a, first["id"])

    def test_a_database_restart_under_a_stream_of_jobs_loses_nothing(self):
        servers = [self.start(name) for name in ("a", "b", "c")]
        ids = []
        for i in range(6):
            status, job = servers[i % 3].json("POST", "/v1/jobs", quick_job())
            self.assertEqual(status, 202, job)
            ids.append(job["id"])
        servers[0].wait_status(ids[0], {"running"} | set(FINAL))
        self.pg.restart()
        # While it restarts and after: submissions are answered 202 or 503 (with Retry-After),
        # never lost; the servers reconnect by themselves.
        deadline = time.monotonic() + 120
        for i in range(6, 9):
            while True:
                status, headers, data = servers[i % 3].request("POST", "/v1/jobs", quick_job())
                if status == 202:
                    ids.append(json.loads(data)["id"])
                    break
                self.assertEqual(status, 503, data)
                self.assertIn("Retry-After", headers)
                self.assertLess(time.monotonic(), deadline, "the servers never recovered")
                time.sleep(0.2)
        jobs = self.wait_final(servers[2], ids)
        for job_id, job in jobs.items():
            self.assertEqual(job["status"], "succeeded", job)
            statuses = [s for s, _ in self.history(servers[1], job_id)]
            self.assertEqual(statuses.count("succeeded"), 1, statuses)
            self.assertEqual(statuses.count("running"), job["attempts"], statuses)
            bodies = {s.request("GET", f"/v1/jobs/{job_id}/result")[2] for s in servers}
            self.assertEqual(len(bodies), 1)
        listed = [j["id"] for j in servers[0].json("GET", "/v1/jobs?limit=50")[1]["jobs"]]
        self.assertEqual(sorted(listed), sorted(ids))
        for s in servers:
            self.assertEqual(s.proc.poll(), None, "a server exited")


if __name__ == "__main__":
    unittest.main(verbosity=2)
