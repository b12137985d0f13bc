"""gaitoptd with its jobs on PostgreSQL: a server the test starts itself (initdb into a
temporary folder, a Unix socket in it). Real solves are submitted, read, cancelled and
recovered across kill -9 and a restart; served again after the database restarts, and a solve
runs through such a restart and is stored once the database is back; a start
waits for the database up to --db-wait. Several servers on one database:
several_servers_test.py.

Run by ctest (tests/CMakeLists.txt) with GAITOPTD and WORKDIR set.
"""
import json
import os
import subprocess
import time
import unittest

from gaitoptd_harness import Postgres, Server, quick_job

GAITOPTD = os.environ["GAITOPTD"]
WORKDIR = os.environ["WORKDIR"]
LOG = os.path.join(WORKDIR, "postgres_store_gaitoptd.log")


class PostgresStoreTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        os.makedirs(WORKDIR, exist_ok=True)
        cls.pg = Postgres()
        cls.pg.create_database("gaitopt")
        cls.db = cls.pg.conninfo("gaitopt")

    @classmethod
    def tearDownClass(cls):
        cls.pg.stop()

    def server(self):
        # One id across restarts: a restarted server ends its own runs at once, not when their
        # leases expire.
        return Server(GAITOPTD, self.db, "--workers", "1", "--server-id", "pg-store-test",
                      log=LOG).start()

    def test_a_start_waits_for_the_database_up_to_db_wait(self):
        self.pg.halt()
        try:
            # Not there for longer than --db-wait: a clear message and status 1.
            t0 = time.monotonic()
            gone = subprocess.run([GAITOPTD, "--port", "0", "--db", self.db, "--db-wait", "1"],
                                  capture_output=True, text=True, timeout=60)
            self.assertEqual(gone.returncode, 1)
            self.assertIn("cannot connect to PostgreSQL", gone.stderr)
            self.assertIn("--db-wait", gone.stderr)
            self.assertLess(time.monotonic() - t0, 30)
            # Back within --db-wait: the server starts and serves.
            waiting = subprocess.Popen(
                [GAITOPTD, "--port", "0", "--db", self.db, "--db-wait", "60", "--workers", "1"],
                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            time.sleep(1.5)
            self.assertIsNone(waiting.poll())
        finally:
            self.pg.start()
        try:
            line = waiting.stdout.readline()
            self.assertTrue(line.startswith("gaitoptd listening on http://"), line)
            waiting.terminate()
            self.assertEqual(waiting.wait(timeout=60), 0)
            self.assertIn("waiting up to 60 s for the database", waiting.stderr.read())
        finally:
            if waiting.poll() is None:
                waiting.kill()
            waiting.stdout.close()
            waiting.stderr.close()

    def test_jobs_survive_kill_and_restart(self):
        s = self.server()
        try:
            status, done = s.json("POST", "/v1/jobs", quick_job(),
                                  headers={"Idempotency-Key": "pg-1"})
            self.assertEqual(status, 202, done)
            status, again = s.json("POST", "/v1/jobs", quick_job(),
                                   headers={"Idempotency-Key": "pg-1"})
            self.assertEqual(again["id"], done["id"])
            finished = s.wait_status(done["id"], {"succeeded"})
            self.assertEqual(finished["attempts"], 1)
            status, _, result = s.request("GET", f"/v1/jobs/{done['id']}/result")
            self.assertEqual(status, 200)
            self.assertTrue(json.loads(result)["convergence"]["converged"])

            # kill -9 while a job runs: the restarted server runs it again, from the store.
            status, running = s.json("POST", "/v1/jobs", quick_job())
            s.wait_status(running["id"], {"running"})
            s.kill9()
            s = self.server()
            status, job = s.json("GET", f"/v1/jobs/{done['id']}")
            self.assertEqual(job["status"], "succeeded")
            status, _, result_again = s.request("GET", f"/v1/jobs/{done['id']}/result")
            self.assertEqual(result_again, result)
            rerun = s.wait_status(running["id"], {"succeeded"})
            self.assertEqual(rerun["attempts"], 2)
            status, detail = s.json("GET", f"/v1/jobs/{running['id']}")
            self.assertIn("re-queued: the server stopped while it ran",
                          [h["reason"] for h in detail["history"]])

            # The database down: reads get 503 store_unavailable; back up, they are served
            # again without a restart of gaitoptd (its connections reconnect).
            self.pg.halt()
            status, error = s.json("GET", f"/v1/jobs/{done['id']}")
            self.assertEqual(status, 503, error)
            self.assertEqual(error["error"]["code"], "store_unavailable")
            self.pg.start()
            status, job = s.json("GET", f"/v1/jobs/{done['id']}")
            self.assertEqual(status, 200, job)

            # The database restarts while a job solves: the solve goes on, its start and end
            # are written once the database is back, and the job succeeds with its result.
            status, during = s.json("POST", "/v1/jobs", quick_job())
            self.assertEqual(status, 202, during)
            s.wait_status(during["id"], {"running"})
            self.pg.halt()
            time.sleep(2.0)
            self.pg.start()
            through = s.wait_status(during["id"], {"succeeded", "failed"})
            self.assertEqual(through["status"], "succeeded", through)
            self.assertEqual(through["attempts"], 1)
            status, _, _ = s.request("GET", f"/v1/jobs/{during['id']}/result")
            self.assertEqual(status, 200)

            # A cancel of a queued job, and the list across both runs.
            status, queued = s.json("POST", "/v1/jobs", quick_job())
            status, cancelled = s.json("DELETE", f"/v1/jobs/{queued['id']}")
            self.assertIn(status, (200, 202))
            s.wait_status(queued["id"], {"cancelled"})
            status, page = s.json("GET", "/v1/jobs?limit=10")
            self.assertEqual([j["id"] for j in page["jobs"]],
                             [queued["id"], during["id"], running["id"], done["id"]])
            code, _ = s.terminate()
            self.assertEqual(code, 0)
        finally:
            s.stop()


if __name__ == "__main__":
    unittest.main(verbosity=2)
