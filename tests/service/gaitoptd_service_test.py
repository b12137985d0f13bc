"""gaitoptd end to end, as a user meets it: the real server process with the real solver,
its SQLite store across kill -9 and SIGTERM, every response checked against api/openapi.yaml,
and the `gaitopt` client commands. Steps run in order and share the jobs they make; the last
checks every request the others made against the document's operations.

Run by ctest (tests/CMakeLists.txt) with GAITOPTD, GAITOPT, OPENAPI and WORKDIR set.
"""
import json
import os
import re
import subprocess
import sys
import time
import unittest

import jsonschema
import yaml

from gaitoptd_harness import Server, db_files, long_job, quick_biped12_job, quick_job, remove_db

GAITOPTD = os.environ["GAITOPTD"]
GAITOPT = os.environ["GAITOPT"]
OPENAPI = os.environ["OPENAPI"]
WORKDIR = os.environ["WORKDIR"]

with open(OPENAPI) as f:
    DOC = yaml.safe_load(f)

HTTP_METHODS = ("get", "put", "post", "delete", "options", "head", "patch", "trace")

# (method, path, status, headers) of every answer the steps get from gaitoptd.
EXCHANGES = []

# A value for each path parameter that the server's route patterns accept.
PATH_EXAMPLES = {"id": "j0123456789abcdef", "name": "joint_angles", "file": "app.js"}


def operations():
    """(path template, method, operation) of every operation in the document."""
    for template, item in DOC["paths"].items():
        for method, op in item.items():
            if method in HTTP_METHODS:
                yield template, method, op


def path_template(path):
    """The document's path that a request path falls under, or None. Literal paths win over
    templated ones, as OpenAPI says."""
    path = path.split("?")[0]
    if path in DOC["paths"]:
        return path
    for template in DOC["paths"]:
        pattern = "".join("[^/]+" if part.startswith("{") else re.escape(part)
                          for part in re.split(r"(\{[^}]+\})", template))
        if re.fullmatch(pattern, path):
            return template
    return None


def concrete(template):
    return re.sub(r"\{([^}]+)\}", lambda m: PATH_EXAMPLES[m.group(1)], template)


def documented_methods(template):
    return {m.upper() for m in DOC["paths"][template] if m in HTTP_METHODS}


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
        GaitoptdService.server = Server(GAITOPTD, self.db, "--workers", "1", *extra,
                                        exchanges=EXCHANGES).start()
        return GaitoptdService.server

    def cli(self, *args):
        return subprocess.run([GAITOPT, "--server", self.server.url, *args],
                              capture_output=True, text=True, timeout=600)

    def submit(self, body, headers=None):
        status, _, data = self.call("/v1/jobs", "POST", "/v1/jobs", body, headers)
        self.assertEqual(status, 202, data)
        return json.loads(data)["id"]

    def test_0_every_operation_has_a_unique_camel_case_operation_id(self):
        ids = [op.get("operationId") for _, _, op in operations()]
        self.assertTrue(ids, "the document has no operations")
        for (template, method, _), op_id in zip(operations(), ids):
            self.assertIsNotNone(op_id, f"{method.upper()} {template} has no operationId")
            self.assertRegex(op_id, r"^[a-z][a-zA-Z0-9]*$", f"{method.upper()} {template}")
        self.assertEqual(sorted(ids), sorted(set(ids)), "an operationId is used twice")

    def test_1_kill_9_loses_no_job_duplicates_none_and_keeps_earlier_results(self):
        self.restart()
        # An earlier result, to read back after the crash.
        first = self.submit(quick_job(), {"Idempotency-Key": "crash-test"})
        self.server.wait_status(first, ["succeeded"])
        earlier = self.server.request("GET", f"/v1/jobs/{first}/result")[2]
        warm = json.loads(earlier)["solution"]
        # One job running (a solve of some seconds from the default guess), two waiting.
        running = self.submit(quick_job())
        waiting = [self.submit(quick_job(warm)) for _ in range(2)]
        self.server.wait_status(running, ["running"])
        for job_id in waiting:
            self.assertEqual(self.server.json("GET", f"/v1/jobs/{job_id}")[1]["status"], "queued")
        self.server.kill9()

        self.restart()
        for job_id in [running, *waiting]:
            self.server.wait_status(job_id, ["succeeded"])
        job = self.server.json("GET", f"/v1/jobs/{running}")[1]
        self.assertEqual(job["attempts"], 2)
        self.assertIn("re-queued: the server stopped while it ran",
                      [c["reason"] for c in job["history"]])
        self.assertEqual([c["status"] for c in job["history"]],
                         ["queued", "running", "queued", "running", "succeeded"])
        for job_id in waiting:
            self.assertEqual(self.server.json("GET", f"/v1/jobs/{job_id}")[1]["attempts"], 1)
        listed = [j["id"] for j in self.server.json("GET", "/v1/jobs?limit=100")[1]["jobs"]]
        self.assertEqual(sorted(listed), sorted([first, running, *waiting]))  # none lost or doubled
        self.assertEqual(self.server.request("GET", f"/v1/jobs/{first}/result")[2], earlier)
        # The retried submission finds the job the dead server accepted.
        status, _, data = self.call("/v1/jobs", "POST", "/v1/jobs", quick_job(),
                                    {"Idempotency-Key": "crash-test"})
        self.assertEqual((status, json.loads(data)["id"]), (202, first))
        result = json.loads(earlier)
        self.assertTrue(result["convergence"]["converged"])
        self.assertLess(result["convergence"]["residual"], 1e-6)
        GaitoptdService.shared["job"] = first
        GaitoptdService.shared["result"] = earlier

    def test_1b_bad_requests_get_their_documented_errors_and_the_server_stays_up(self):
        example = quick_job()
        stride = json.loads(example)
        stride["gait"]["stride"] = "fast"
        no_gait = json.loads(example)
        del no_gait["gait"]
        unknown = json.loads(example)
        unknown["colour"] = "red"
        nodes = json.loads(example)
        nodes["solver"]["nodes"] = 10**9
        samples = json.loads(example)
        samples["samples"] = 10**12
        urdf = {"model": {"urdf": "<robot name='x'><link name=", "contacts": {
                    "left": {"link": "a", "point": [0, 0, 0]},
                    "right": {"link": "b", "point": [0, 0, 0]}}, "mirror": []},
                "gait": {"stride": 0.5, "period": 0.5}}
        model = json.loads(example)
        model["model"]["bundled"] = "unicycle"
        J = json.dumps
        cases = [
            # name, method, path, body, content type, status, code, field
            ("malformed JSON", "POST", "/v1/jobs", "{not json", "application/json",
             400, "invalid_json", ""),
            ("truncated JSON", "POST", "/v1/jobs", example[: len(example) // 2],
             "application/json", 400, "invalid_json", "gait.period"),
            ("wrong type", "POST", "/v1/jobs", J(stride), "application/json",
             400, "invalid_job", "gait.stride"),
            ("missing field", "POST", "/v1/jobs", J(no_gait), "application/json",
             400, "invalid_job", "gait"),
            ("unknown field", "POST", "/v1/jobs", J(unknown), "application/json",
             400, "invalid_job", "colour"),
            ("absurd node count", "POST", "/v1/jobs", J(nodes), "application/json",
             400, "invalid_job", "solver.nodes"),
            ("absurd sample count", "POST", "/v1/jobs", J(samples), "application/json",
             400, "invalid_job", "samples"),
            ("bad URDF", "POST", "/v1/jobs", J(urdf), "application/json",
             400, "invalid_model", "model.urdf"),
            ("unknown model", "POST", "/v1/jobs", J(model), "application/json",
             400, "unknown_model", "model.bundled"),
            ("oversized body", "POST", "/v1/jobs", " " * (9 << 20), "application/json",
             413, "body_too_large", ""),
            ("wrong content type", "POST", "/v1/jobs", example, "text/plain",
             415, "unsupported_media_type", ""),
            ("unknown job id", "GET", "/v1/jobs/j00000000deadbeef", None, None,
             404, "not_found", ""),
            ("bad pagination cursor", "GET", "/v1/jobs?cursor=next-please", None, None,
             400, "invalid_query", "cursor"),
            ("bad page size", "GET", "/v1/jobs?limit=-3", None, None,
             400, "invalid_query", "limit"),
        ]
        for name, method, path, body, ctype, status, code, field in cases:
            with self.subTest(name):
                got, headers, data = self.server.request(method, path, body, content_type=ctype)
                template = path_template(path)
                check_response(self, template, method, got, headers, data)
                error = json.loads(data)["error"]
                self.assertEqual((got, error["code"], error["field"]), (status, code, field),
                                 error["message"])
                if field:
                    self.assertIn(field, error["message"])
                self.assertEqual(self.server.request("GET", "/healthz")[0], 200)

    def test_2_every_route_answers_as_the_openapi_document_says(self):
        job_id = self.shared["job"]
        status, _, data = self.call("/v1/jobs", "GET", "/v1/jobs")
        self.assertEqual(status, 200)
        self.assertIn(job_id, [j["id"] for j in json.loads(data)["jobs"]])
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
        status, _, data = self.call("/v1/jobs/{id}/poses", "GET", f"/v1/jobs/{job_id}/poses")
        poses = json.loads(data)
        self.assertEqual((status, poses["t"]), (200, result["trajectory"]["t"]))
        self.assertEqual(self.call("/", "GET", "/")[0], 200)
        self.assertEqual(self.call("/web/{file}", "GET", "/web/app.js")[0], 200)
        self.assertEqual(self.call("/web/{file}", "GET", "/web/missing.js")[0], 404)
        status, _, data = self.call("/v1/models", "GET", "/v1/models")
        for m in json.loads(data)["models"]:
            self.assertEqual(self.call("/v1/models/{name}", "GET", m["links"]["self"])[0], 200)
        self.assertEqual(self.call("/healthz", "GET", "/healthz")[0], 200)
        status, _, text = self.call("/metrics", "GET", "/metrics")
        finished = re.search(rb'^gaitopt_jobs_finished_total\{status="succeeded"\} (\d+)$', text,
                             re.MULTILINE)
        self.assertGreaterEqual(int(finished.group(1)), 3)  # the three run since the restart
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
        self.assertEqual(self.call("/v1/jobs/{id}/poses", "GET",
                                   "/v1/jobs/j0123456789abcdef/poses")[0], 404)
        self.assertEqual(self.call("/v1/jobs/{id}", "DELETE", f"/v1/jobs/{job_id}")[0], 409)
        self.assertEqual(self.call("/v1/jobs/{id}", "DELETE", f"/v1/jobs/{job_id}",
                                   " " * (9 << 20))[0], 413)
        self.assertEqual(self.call("/v1/jobs", "GET", "/v1/jobs?limit=1000")[0], 400)
        status, h, _ = self.server.request("PATCH", "/v1/jobs", "{}")
        self.assertEqual((status, h["Allow"]), (405, "GET, POST"))
        # Every path answers a method it does not document with 405, Allow naming the ones
        # it does.
        for template in DOC["paths"]:
            with self.subTest(template):
                status, h, data = self.server.request("PUT", concrete(template), "{}")
                self.assertEqual(status, 405, data)
                self.assertEqual(set(h["Allow"].split(", ")), documented_methods(template))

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
        r = self.cli("submit", self._write("cancel_job.json", long_job()))
        cancel_id = r.stdout.strip()
        r = self.cli("submit", job_file)  # queued behind it (one solver thread)
        next_id = r.stdout.strip()
        self.server.wait_status(cancel_id, ["running"])
        t0 = time.monotonic()
        r = self.cli("cancel", cancel_id)
        self.assertEqual(r.returncode, 0, r.stderr)
        job = self.server.wait_status(cancel_id, ["cancelled", "succeeded", "failed"], timeout=10)
        stopped_after = time.monotonic() - t0
        self.assertEqual(job["status"], "cancelled")
        self.assertLess(stopped_after, 1.5, "the running solver did not stop within ~1 s")
        # The freed solver thread takes the next job.
        self.server.wait_status(next_id, ["running", "succeeded"], timeout=30)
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

    def _served_and_solved(self, job_file, local_name):
        """The job solved at once by gaitoptd and by `gaitopt solve`: both results, without
        their wall-clock times."""
        local = os.path.join(WORKDIR, local_name)
        solve = subprocess.Popen([GAITOPT, "solve", job_file, "-o", local, "-q"],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        with open(job_file) as f:
            job_id = self.submit(f.read())
        self.server.wait_status(job_id, ["succeeded"], timeout=900)
        _, err = solve.communicate(timeout=900)
        self.assertEqual(solve.returncode, 0, err)
        served = json.loads(self.server.request("GET", f"/v1/jobs/{job_id}/result")[2])
        with open(local) as f:
            solved = json.load(f)
        for r in (served, solved):
            del r["convergence"]["times"]
        return served, solved

    def test_6_the_five_link_example_over_http_equals_gaitopt_solve(self):
        self.restart()
        example = os.path.join(os.path.dirname(OPENAPI), "..", "examples", "five_link_running.json")
        served, solved = self._served_and_solved(example, "solve_result.json")
        # Everything but the wall-clock times is the same, every double included.
        self.assertEqual(served, solved)
        self.assertTrue(served["convergence"]["converged"])

    def test_6b_a_biped12_job_over_http_equals_gaitopt_solve(self):
        job_file = self._write("biped12_job.json", quick_biped12_job())
        served, solved = self._served_and_solved(job_file, "biped12_solve_result.json")
        self.assertEqual(served, solved)
        self.assertEqual(served["model"]["base"], "free")
        self.assertEqual(len(served["model"]["actuated"]), 12)
        self.assertEqual(len(served["trajectory"]["grf"][0]), 3)

    def test_5_a_token_file_guards_every_route_but_health(self):
        token = self._write("token", "t0ken-for-the-test\n")
        self.restart("--auth-token-file", token)
        self.assertEqual(self.server.request("GET", "/healthz")[0], 200)
        # The web page holds no data: it is served without the token and asks for it.
        self.assertEqual(self.call("/", "GET", "/")[0], 200)
        self.assertEqual(self.call("/web/{file}", "GET", "/web/app.js")[0], 200)
        status, _, data = self.call("/v1/jobs", "GET", "/v1/jobs")
        self.assertEqual(status, 401)
        self.assertEqual(json.loads(data)["error"]["code"], "unauthorized")
        r = self.cli("list")
        self.assertEqual(r.returncode, 1)
        self.assertIn("401", r.stderr)
        r = self.cli("--token-file", token, "list")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn(self.shared["job"], r.stdout)
        # Without the token, every operation the document secures answers 401.
        for template, method, op in operations():
            if op.get("security") == [{}]:
                continue
            with self.subTest(f"{method.upper()} {template}"):
                body = "{}" if method in ("post", "put", "patch") else None
                status, _, _ = self.call(template, method.upper(), concrete(template), body)
                self.assertEqual(status, 401)

    def test_9_every_request_made_is_a_documented_operation_and_its_4xx_are_listed(self):
        self.assertTrue(EXCHANGES, "no requests recorded: run with the steps before this one")
        undocumented = []
        for method, path, status, headers in EXCHANGES:
            template = path_template(path)
            if template is None:
                undocumented.append(f"{method} {path} ({status}): no such path in the document")
                continue
            op = DOC["paths"][template].get(method.lower())
            if op is None:
                # A method the path does not list is refused, naming the ones it lists.
                allowed = set(headers.get("Allow", "").split(", "))
                if (status, allowed) != (405, documented_methods(template)):
                    undocumented.append(f"{method} {path} ({status}, Allow {allowed}): not an "
                                        f"operation of {template}, yet not a 405 with Allow "
                                        "naming the ones it documents")
                continue
            if not op.get("operationId"):
                undocumented.append(f"{method} {template}: no operationId")
            if 400 <= status < 500 and str(status) not in op["responses"]:
                undocumented.append(f"{op.get('operationId')} ({method} {path}): {status} is "
                                    "not among its responses")
        self.assertEqual([], sorted(set(undocumented)))


if __name__ == "__main__":
    unittest.main(verbosity=2)
