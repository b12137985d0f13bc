"""gaitoptd end to end, as a user meets it: the real server process with the real solver,
its SQLite store across kill -9 and SIGTERM, every response checked against api/openapi.yaml,
and the `gaitopt` client commands. Steps run in order and share the jobs they make.

Run by ctest (tests/CMakeLists.txt) with GAITOPTD, GAITOPT, OPENAPI and WORKDIR set.
"""
import json
import os
import subprocess
import sys
import time
import unittest

import jsonschema
import yaml

from gaitoptd_harness import Server, db_files, quick_job, remove_db

GAITOPTD = os.environ["GAITOPTD"]
GAITOPT = os.environ["GAITOPT"]
OPENAPI = os.environ["OPENAPI"]
WORKDIR = os.environ["WORKDIR"]

with open(OPENAPI) as f:
    DOC = yaml.safe_load(f)


def schema_validator(schema):
    resolver = jsonschema.RefResolver.from_schema(DOC)
    return jsonschema.Draft202012Validator(schema, resolver=resolver)


def check_response(case, path_template, method, status, headers, body):
    """The answer is one the document describes: its status for that operation, its content
    type, and (for JSON) a body valid against the schema."""
    op = DOC["paths"][path_template][method.lower()]
    case.assertIn(str(status), op["responses"],
                  f"{method} {path_template}: status {status} is not documented")
    response = op["responses"][str(status)]
    if "$ref" in response:
        response = DOC["components"]["responses"][response["$ref"].split("/")[-1]]
    content_type = headers.get("Content-Type", "").split(";")[0].strip()
    case.assertIn(content_type, response["content"],
                  f"{method} {path_template} {status}: content type {content_type}")
    if content_type == "application/json":
        errors = sorted(schema_validator(response["content"][content_type]["schema"])
                        .iter_errors(json.loads(body)), key=str)
        case.assertEqual([], [f"{list(e.absolute_path)}: {e.message}" for e in errors[:5]],
                         f"{method} {path_template} {status}")


class GaitoptdService(unittest.TestCase):
    db = os.path.join(WORKDIR, "service_test.db")
    server = None
    shared = {}

    @classmethod
    def setUpClass(cls):
        os.makedirs(WORKDIR, exist_ok=True)
        remove_db(cls.db)

    @classmethod
    def tearDownClass(cls):
        if cls.server:
            cls.server.stop()
        remove_db(cls.db)

    def call(self, template, method, path, body=None, headers=None, content_type="application/json"):
        status, h, data = self.server.request(method, path, body, headers, content_type)
        check_response(self, template, method, status, h, data)
        return status, h, data

    def restart(self, *extra):
        if GaitoptdService.server:
            GaitoptdService.server.stop()
        GaitoptdService.server = Server(GAITOPTD, self.db, "--workers", "1", *extra).start()
        return GaitoptdService.server

    def cli(self, *args):
        return subprocess.run([GAITOPT, "--server", self.server.url, *args],
                              capture_output=True, text=True, timeout=600)

    def test_1_a_job_running_at_kill_9_runs_again_after_the_restart(self):
        self.restart()
        status, h, data = self.call("/v1/jobs", "POST", "/v1/jobs", quick_job(),
                                    {"Idempotency-Key": "crash-test"})
        self.assertEqual(status, 202)
        job_id = json.loads(data)["id"]
        self.assertEqual(h["Location"], f"/v1/jobs/{job_id}")
        self.server.wait_status(job_id, ["running"])
        self.server.kill9()

        self.restart()
        job = self.server.wait_status(job_id, ["succeeded"])
        self.assertEqual(job["attempts"], 2)
        reasons = [c["reason"] for c in job["history"]]
        self.assertIn("re-queued: the server stopped while it ran", reasons)
        self.assertEqual([c["status"] for c in job["history"]],
                         ["queued", "running", "queued", "running", "succeeded"])
        # The retried submission finds the job the dead server accepted.
        status, _, data = self.call("/v1/jobs", "POST", "/v1/jobs", quick_job(),
                                    {"Idempotency-Key": "crash-test"})
        self.assertEqual((status, json.loads(data)["id"]), (202, job_id))
        status, _, data = self.call("/v1/jobs/{id}/result", "GET", f"/v1/jobs/{job_id}/result")
        self.assertEqual(status, 200)
        result = json.loads(data)
        self.assertTrue(result["convergence"]["converged"])
        self.assertLess(result["convergence"]["residual"], 1e-6)
        GaitoptdService.shared["job"] = job_id
        GaitoptdService.shared["result"] = data

    def test_2_every_route_answers_as_the_openapi_document_says(self):
        job_id = self.shared["job"]
        status, _, data = self.call("/v1/jobs", "GET", "/v1/jobs")
        self.assertEqual(status, 200)
        self.assertEqual(json.loads(data)["jobs"][0]["id"], job_id)
        self.call("/v1/jobs", "GET", "/v1/jobs?status=succeeded&limit=1")
        status, _, data = self.call("/v1/jobs/{id}", "GET", f"/v1/jobs/{job_id}")
        plots = json.loads(data)["links"]["plots"]
        self.assertEqual(len(plots), 7)
        for plot in plots:
            status, h, svg = self.call("/v1/jobs/{id}/plots/{name}.svg", "GET", plot)
            self.assertEqual(status, 200)
            self.assertTrue(svg.startswith(b"<svg"))
        status, h, csv = self.call("/v1/jobs/{id}/result", "GET",
                                   f"/v1/jobs/{job_id}/result?format=csv")
        result = json.loads(self.shared["result"])
        self.assertEqual(csv.decode().count("\n"), 1 + len(result["trajectory"]["t"]))
        status, _, data = self.call("/v1/models", "GET", "/v1/models")
        for m in json.loads(data)["models"]:
            self.assertEqual(self.call("/v1/models/{name}", "GET", m["links"]["self"])[0], 200)
        self.assertEqual(self.call("/healthz", "GET", "/healthz")[0], 200)
        status, _, text = self.call("/metrics", "GET", "/metrics")
        self.assertIn(b'gaitopt_jobs_finished_total{status="succeeded"} 1\n', text)
        status, _, doc = self.call("/v1/openapi.yaml", "GET", "/v1/openapi.yaml")
        with open(OPENAPI, "rb") as f:
            self.assertEqual(doc, f.read())

        # The errors, each in the documented shape with the documented status.
        bad = json.dumps({"model": {"bundled": "five_link_runner"},
                          "gait": {"stride": 0.0, "period": 0.5}})
        status, _, data = self.call("/v1/jobs", "POST", "/v1/jobs", bad)
        self.assertEqual((status, json.loads(data)["error"]["field"]), (400, "gait.stride"))
        self.assertEqual(self.call("/v1/jobs", "POST", "/v1/jobs", quick_job(),
                                   content_type="text/plain")[0], 415)
        self.assertEqual(self.call("/v1/jobs", "POST", "/v1/jobs", " " * (9 << 20))[0], 413)
        self.assertEqual(self.call("/v1/jobs", "POST", "/v1/jobs", bad,
                                   {"Idempotency-Key": "crash-test"})[0], 400)
        other = quick_job().replace('"stride": 0.5', '"stride": 0.6')
        self.assertEqual(self.call("/v1/jobs", "POST", "/v1/jobs", other,
                                   {"Idempotency-Key": "crash-test"})[0], 409)
        self.assertEqual(self.call("/v1/jobs/{id}", "GET", "/v1/jobs/j0123456789abcdef")[0], 404)
        self.assertEqual(self.call("/v1/jobs/{id}", "DELETE", f"/v1/jobs/{job_id}")[0], 409)
        self.assertEqual(self.call("/v1/jobs", "GET", "/v1/jobs?limit=1000")[0], 400)
        status, h, _ = self.server.request("PATCH", "/v1/jobs", "{}")
        self.assertEqual((status, h["Allow"]), (405, "GET, POST"))

    def test_3_the_gaitopt_client_submits_waits_fetches_lists_and_cancels(self):
        warm = json.loads(self.shared["result"])["solution"]
        job_file = os.path.join(WORKDIR, "warm_job.json")
        with open(job_file, "w") as f:
            f.write(quick_job(warm))
        r = self.cli("submit", job_file)
        self.assertEqual(r.returncode, 0, r.stderr)
        job_id = r.stdout.strip()
        r = self.cli("wait", job_id, "--timeout", "300")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn(f"{job_id} succeeded", r.stdout)
        out = os.path.join(WORKDIR, "client_result.json")
        r = self.cli("result", job_id, "-o", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(out) as f:
            result = json.load(f)
        schema_validator({"$ref": "#/components/schemas/Result"}).validate(result)
        self.assertTrue(result["convergence"]["converged"])
        r = self.cli("status", job_id)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("succeeded", r.stdout)
        r = self.cli("list", "--status", "succeeded")
        self.assertIn(job_id, r.stdout)
        self.assertIn(self.shared["job"], r.stdout)

        bad_file = os.path.join(WORKDIR, "bad_job.json")
        with open(bad_file, "w") as f:
            f.write(quick_job().replace('"period": 0.5', '"period": -1'))
        r = self.cli("submit", bad_file)
        self.assertEqual(r.returncode, 2)
        self.assertIn("gait.period", r.stderr)

        # Cancel a running solve: it stops within the solver's second (plus polling).
        r = self.cli("submit", self._write("cancel_job.json", quick_job()))
        cancel_id = r.stdout.strip()
        self.server.wait_status(cancel_id, ["running"])
        t0 = time.monotonic()
        r = self.cli("cancel", cancel_id)
        self.assertEqual(r.returncode, 0, r.stderr)
        job = self.server.wait_status(cancel_id, ["cancelled", "succeeded", "failed"], timeout=10)
        stopped_after = time.monotonic() - t0
        self.assertEqual(job["status"], "cancelled")
        self.assertLess(stopped_after, 1.5, "the running solver did not stop within ~1 s")
        r = self.cli("wait", cancel_id)
        self.assertEqual(r.returncode, 1)
        r = self.cli("result", cancel_id)
        self.assertEqual(r.returncode, 2)  # 404 no_result
        self.assertIn("without a result", r.stderr)

    def _write(self, name, text):
        path = os.path.join(WORKDIR, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_4_sigterm_finishes_or_requeues_running_jobs_and_keeps_results(self):
        # --shutdown cancel: the running job is interrupted, re-queued, and runs after restart.
        self.restart("--shutdown", "cancel")
        status, data = self.server.json("POST", "/v1/jobs", quick_job())
        job_id = data["id"]
        self.server.wait_status(job_id, ["running"])
        code, _ = self.server.terminate()
        self.assertEqual(code, 0)
        self.restart("--shutdown", "finish", "--shutdown-grace", "900")
        status, job = self.server.json("GET", f"/v1/jobs/{job_id}")
        self.assertIn("re-queued: the server shut down while it ran",
                      [c["reason"] for c in job["history"]])
        # The restarted server runs it again; SIGTERM now waits for it to finish (the grace is
        # long enough for a loaded machine).
        self.server.wait_status(job_id, ["running"])
        code, _ = self.server.terminate(timeout=300)
        self.assertEqual(code, 0)
        self.restart()
        status, job = self.server.json("GET", f"/v1/jobs/{job_id}")
        self.assertEqual(job["status"], "succeeded")
        self.assertEqual(job["attempts"], 2)
        # Results written before all of this are intact, byte for byte.
        status, _, data = self.server.request("GET", f"/v1/jobs/{self.shared['job']}/result")
        self.assertEqual((status, data), (200, self.shared["result"]))

    def test_5_a_token_file_guards_every_route_but_health(self):
        token = self._write("token", "t0ken-for-the-test\n")
        self.restart("--auth-token-file", token)
        self.assertEqual(self.server.request("GET", "/healthz")[0], 200)
        status, _, data = self.call("/v1/jobs", "GET", "/v1/jobs")
        self.assertEqual(status, 401)
        self.assertEqual(json.loads(data)["error"]["code"], "unauthorized")
        r = self.cli("list")
        self.assertEqual(r.returncode, 1)
        self.assertIn("401", r.stderr)
        r = self.cli("--token-file", token, "list")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn(self.shared["job"], r.stdout)


if __name__ == "__main__":
    unittest.main(verbosity=2)
