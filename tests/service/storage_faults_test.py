"""gaitoptd when its disk fails it: the database on a small filesystem that the test fills,
then on one that is read-only. Submissions get 503 store_unavailable with a reason and
Retry-After, reads go on, a finished solve waits for the store and is written when space
returns, nothing half-written stays, and the server recovers by itself.

The test mounts its own tmpfs, so ctest runs it in a private mount namespace (unshare -m):
the mount is invisible to the rest of the machine and goes away with the test.

Run by ctest (tests/CMakeLists.txt) with GAITOPTD, OPENAPI and WORKDIR set.
"""
import json
import os
import sqlite3
import subprocess
import time
import unittest

from gaitoptd_harness import Server, quick_job
from gaitoptd_service_test import check_response

GAITOPTD = os.environ["GAITOPTD"]
WORKDIR = os.environ["WORKDIR"]
MOUNT = os.path.join(WORKDIR, "storage_faults_fs")
DB = os.path.join(MOUNT, "jobs.db")
LOG = os.path.join(WORKDIR, "storage_faults_gaitoptd.log")
FILLER = os.path.join(MOUNT, "filler")


def short_job():
    """quick_job with 4 control nodes and integration tolerance 1e-9: a real solve of 1-3 s
    here, and a minute at most under the sanitizers (make test-sanitize)."""
    job = json.loads(quick_job())
    job["solver"].update(nodes=4, integration_tolerance=1e-9, adjoint_tolerance=1e-8)
    return json.dumps(job)


def mount(*options):
    subprocess.run(["mount", *options], check=True)


def fill_disk():
    """Writes until the filesystem is full; returns the bytes written."""
    written = 0
    with open(FILLER, "ab", buffering=0) as f:
        chunk = b"\0" * 65536
        while True:
            try:
                written += f.write(chunk)
            except OSError:
                break
        # Whatever a smaller write still fits.
        for size in (4096, 512, 1):
            while True:
                try:
                    written += f.write(b"\0" * size)
                except OSError:
                    break
    return written


def log_text():
    with open(LOG) as f:
        return f.read()


def wait_for(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"{what}: not within {timeout} s")


class StorageFaults(unittest.TestCase):
    server = None

    @classmethod
    def setUpClass(cls):
        os.makedirs(MOUNT, exist_ok=True)
        # Private to this process's mount namespace (ctest starts it under unshare -m).
        mount("--make-rprivate", "/")
        mount("-t", "tmpfs", "-o", "size=6m", "tmpfs", MOUNT)
        if os.path.exists(LOG):
            os.remove(LOG)

    @classmethod
    def tearDownClass(cls):
        if cls.server:
            cls.server.stop()
        subprocess.run(["umount", MOUNT], check=False)

    def start(self):
        # A queue deep enough for the submissions that fill the disk; a stop that does not
        # wait for the solves they queued.
        StorageFaults.server = Server(GAITOPTD, DB, "--workers", "1", "--no-dds", "--queue-size",
                                      "100000", "--shutdown", "cancel", log=LOG).start()
        return StorageFaults.server

    def submit(self, body):
        status, headers, data = self.server.request("POST", "/v1/jobs", body)
        check_response(self, "/v1/jobs", "POST", status, headers, data)
        return status, headers, json.loads(data)

    def test_1_a_full_disk_refuses_submissions_keeps_the_solve_and_recovers_by_itself(self):
        server = self.start()
        status, _, job = self.submit(short_job())
        self.assertEqual(status, 202, job)
        running = job["id"]
        server.wait_status(running, {"running"}, timeout=60)

        self.assertGreater(fill_disk(), 0)
        # SQLite writes into space it already holds until it needs more: submissions are
        # accepted until then, and every accepted one is stored whole.
        accepted, refused = [], None
        for _ in range(5000):
            status, headers, answer = self.submit(short_job())
            if status == 202:
                accepted.append(answer["id"])
                continue
            refused = (status, answer["error"]["code"], headers.get("Retry-After"))
            message = answer["error"]["message"]
            break
        self.assertEqual(refused, (503, "store_unavailable", "5"), "no submission was refused")
        self.assertIn("full", message)
        self.assertEqual(server.request("GET", "/healthz")[0], 200)
        status, page = server.json("GET", "/v1/jobs?limit=100")
        self.assertEqual(status, 200)

        # The solve ends and its result cannot be written: the job stays running meanwhile.
        wait_for(lambda: f"job {running}: cannot store its result" in log_text(), 300,
                 "the result's write failing")
        self.assertEqual(server.json("GET", f"/v1/jobs/{running}")[1]["status"], "running")

        os.remove(FILLER)
        job = server.wait_status(running, {"succeeded"}, timeout=60)
        self.assertIsNone(job["error"])
        status, _, result = server.request("GET", f"/v1/jobs/{running}/result")
        self.assertEqual(status, 200)
        self.assertTrue(json.loads(result)["convergence"]["converged"])
        status, _, job = self.submit(short_job())
        self.assertEqual(status, 202, job)
        for job_id in accepted + [job["id"]]:
            self.assertEqual(server.json("GET", f"/v1/jobs/{job_id}")[0], 200, job_id)
        StorageFaults.accepted = accepted + [job["id"]]
        StorageFaults.finished = (running, result)

    def test_2_a_read_only_database_is_served_and_refuses_every_write(self):
        code, _ = self.server.terminate()
        self.assertEqual(code, 0)
        self.assertFalse(os.path.exists(DB + "-wal"), "the WAL is not checkpointed at shutdown")
        mount("-o", "remount,ro", MOUNT)
        try:
            server = self.start()
            self.assertIn("is read-only", log_text())
            status, _, page = server.request("GET", "/v1/jobs?limit=100")
            self.assertEqual(status, 200)
            listed = {j["id"] for j in json.loads(page)["jobs"]}
            self.assertLessEqual(set(self.accepted[-50:]), listed)
            # The finished job's result is served byte for byte.
            finished, result = self.finished
            self.assertEqual(server.request("GET", f"/v1/jobs/{finished}/result")[::2],
                             (200, result))
            status, _, data = server.request("GET", f"/v1/jobs/{self.accepted[-1]}")
            self.assertEqual(status, 200)
            queued = json.loads(data)

            status, headers, answer = self.submit(short_job())
            self.assertEqual((status, answer["error"]["code"], headers.get("Retry-After")),
                             (503, "store_unavailable", "5"))
            self.assertIn("readonly", answer["error"]["message"])
            status, _, data = server.request("DELETE", f"/v1/jobs/{queued['id']}")
            self.assertEqual((status, json.loads(data)["error"]["code"]),
                             (503, "store_unavailable"))
            self.assertEqual(server.request("GET", "/healthz")[0], 200)
            # Nothing ran: the queued jobs are still queued.
            time.sleep(1.0)
            self.assertEqual(server.json("GET", f"/v1/jobs/{queued['id']}")[1]["status"],
                             queued["status"])
            server.terminate()
        finally:
            mount("-o", "remount,rw", MOUNT)
        db = sqlite3.connect(f"file:{DB}?mode=ro", uri=True)
        try:
            self.assertEqual(db.execute("PRAGMA integrity_check").fetchall(), [("ok",)])
            stored = {r[0] for r in db.execute("SELECT id FROM jobs")}
            self.assertLessEqual(set(self.accepted), stored)
            half = db.execute("SELECT count(*) FROM jobs WHERE status = 'succeeded' AND id NOT IN "
                              "(SELECT job_id FROM results)").fetchone()[0]
            self.assertEqual(half, 0)
        finally:
            db.close()


if __name__ == "__main__":
    unittest.main(verbosity=2)
