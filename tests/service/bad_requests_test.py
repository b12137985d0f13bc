"""gaitoptd against hostile and careless requests: numbers beyond a double, bytes that are not
UTF-8, keys given twice, nesting without end, physically absurd magnitudes, oversized arrays,
bad query strings and headers. Each is answered with its documented 4xx, error code and field
(checked against api/openapi.yaml), none with a 500, and the server stays up throughout.

Run by ctest (tests/CMakeLists.txt) with GAITOPTD, OPENAPI and WORKDIR set.
"""
import copy
import http.client
import json
import os
import socket
import unittest
import urllib.parse

from gaitoptd_harness import Server, quick_biped12_job, quick_job, remove_db
from gaitoptd_service_test import DOC, check_response, path_template

GAITOPTD = os.environ["GAITOPTD"]
WORKDIR = os.environ["WORKDIR"]

FIVE_LINK = json.loads(quick_job())
BIPED12 = json.loads(quick_biped12_job())


def edited(job, *path_and_value, delete=None):
    """A copy of `job` with job[a][b]... = value for each (path, value), or a key deleted."""
    out = copy.deepcopy(job)
    for path, value in path_and_value:
        node = out
        for key in path[:-1]:
            node = node.setdefault(key, {})
        node[path[-1]] = value
    if delete:
        node = out
        for key in delete[:-1]:
            node = node[key]
        del node[delete[-1]]
    return json.dumps(out)


FIVE_LINK_TEXT = json.dumps(FIVE_LINK).encode()


def replaced(old, new):
    """The five-link job's JSON text with `old` replaced: for what json.dumps cannot write
    (1e400, NaN, a key twice, bytes that are not UTF-8)."""
    assert old in FIVE_LINK_TEXT, old
    return FIVE_LINK_TEXT.replace(old, new, 1)


S = ("gait", "stride")
T = ("gait", "period")
V_ROWS = [[0.0] * 8 for _ in range(401)]

# name, body, status, code, field: POST /v1/jobs with Content-Type: application/json.
JOB_CASES = [
    # Not a double, not UTF-8, not one value per key, not a bounded document.
    ("stride beyond a double", replaced(b'"stride": 0.5', b'"stride": 1e400'), 400,
     "invalid_job", "gait.stride"),
    ("period below minus a double", replaced(b'"period": 0.5', b'"period": -1e400'), 400,
     "invalid_job", "gait.period"),
    ("overflow in an array", edited(FIVE_LINK, (("initial_guess",), {"z0p": [0.0], "V": [[0.0]]}))
     .replace('"z0p": [0.0]', '"z0p": [0.0, 1e999]'), 400, "invalid_job", "initial_guess.z0p[1]"),
    ("NaN literal", replaced(b'"stride": 0.5', b'"stride": NaN'), 400, "invalid_json",
     "gait.stride"),
    ("Infinity literal", replaced(b'"period": 0.5', b'"period": Infinity'), 400, "invalid_json",
     "gait.period"),
    ("invalid UTF-8 in a value", replaced(b"five_link_runner", b"five_link\xff\xfe"), 400,
     "invalid_json", "model.bundled"),
    ("invalid UTF-8 in a key", replaced(b'"bundled"', b'"bund\xc3(led"'), 400, "invalid_json",
     "model"),
    ("overlong UTF-8", replaced(b"five_link_runner", b"five\xc0\xaf"), 400, "invalid_json",
     "model.bundled"),
    ("lone surrogate escape", replaced(b"five_link_runner", b"five\\ud800"), 400,
     "invalid_json", "model.bundled"),
    ("control character in a string", replaced(b"five_link_runner", b"five\x01"), 400,
     "invalid_json", "model.bundled"),
    ("key twice at the top", replaced(b"{", b'{"samples": 300, '), 400, "invalid_json",
     "samples"),
    ("key twice in gait", replaced(b'"gait": {', b'"gait": {"stride": 0.6, '), 400,
     "invalid_json", "gait.stride"),
    ("nesting without end", edited(FIVE_LINK, (("initial_guess",), {"z0p": [], "V": []}))
     .replace('"V": []', '"V": ' + "[" * 100 + "]" * 100), 400, "invalid_json",
     "initial_guess.V" + "[0]" * 30),
    ("trailing garbage", json.dumps(FIVE_LINK) + " {}", 400, "invalid_json", ""),
    ("empty body", "", 400, "invalid_json", ""),
    ("not an object", "[1, 2, 3]", 400, "invalid_job", ""),
    ("null document", "null", 400, "invalid_job", ""),
    # Physically absurd magnitudes.
    ("a stride of 10 km", edited(FIVE_LINK, (S, 1e4)), 400, "invalid_job", "gait.stride"),
    ("a zero stride", edited(FIVE_LINK, (S, 0)), 400, "invalid_job", "gait.stride"),
    ("a negative stride", edited(FIVE_LINK, (S, -0.5)), 400, "invalid_job", "gait.stride"),
    ("a period of 1e308 s", edited(FIVE_LINK, (T, 1e308)), 400, "invalid_job", "gait.period"),
    ("a period of 1 ms", edited(FIVE_LINK, (T, 1e-3)), 400, "invalid_job", "gait.period"),
    ("lateral offset on a planar base", edited(FIVE_LINK, (("gait", "lateral_offset"), 0.1)), 400,
     "invalid_job", "gait.lateral_offset"),
    ("lateral offset of 5 m", edited(BIPED12, (("gait", "lateral_offset"), 5.0)), 400,
     "invalid_job", "gait.lateral_offset"),
    ("support ratio 1", edited(FIVE_LINK, (("gait", "support_ratio"), 1.0)), 400, "invalid_job",
     "gait.support_ratio"),
    ("negative support ratio", edited(FIVE_LINK, (("gait", "support_ratio"), -0.2)), 400,
     "invalid_job", "gait.support_ratio"),
    ("stance nowhere", edited(FIVE_LINK, (("gait", "stance"), "middle")), 400, "invalid_job",
     "gait.stance"),
    ("one node", edited(FIVE_LINK, (("solver", "nodes"), 1)), 400, "invalid_job", "solver.nodes"),
    ("no iterations", edited(FIVE_LINK, (("solver", "max_iterations"), 0)), 400, "invalid_job",
     "solver.max_iterations"),
    ("iterations beyond int", edited(FIVE_LINK, (("solver", "max_iterations"), 2**40)), 400,
     "invalid_job", "solver.max_iterations"),
    ("gradient tolerance 5", edited(FIVE_LINK, (("solver", "gradient_tolerance"), 5.0)), 400,
     "invalid_job", "solver.gradient_tolerance"),
    ("negative function tolerance", edited(FIVE_LINK, (("solver", "function_tolerance"), -1)),
     400, "invalid_job", "solver.function_tolerance"),
    ("zero continuity tolerance", edited(FIVE_LINK, (("solver", "continuity_tolerance"), 0)),
     400, "invalid_job", "solver.continuity_tolerance"),
    ("torque weight 1e9", edited(FIVE_LINK, (("solver", "torque_weight"), 1e9)), 400,
     "invalid_job", "solver.torque_weight"),
    ("negative control scale", edited(FIVE_LINK, (("solver", "control_scale"), -1)), 400,
     "invalid_job", "solver.control_scale"),
    ("loose integration", edited(FIVE_LINK, (("solver", "integration_tolerance"), 0.1)), 400,
     "invalid_job", "solver.integration_tolerance"),
    ("zero adjoint tolerance", edited(FIVE_LINK, (("solver", "adjoint_tolerance"), 0)), 400,
     "invalid_job", "solver.adjoint_tolerance"),
    ("zero cost tolerance", edited(FIVE_LINK, (("solver", "cost_tolerance"), 0)), 400,
     "invalid_job", "solver.cost_tolerance"),
    ("a solve of 4 months", edited(FIVE_LINK, (("solver", "max_time_seconds"), 1e7)), 400,
     "invalid_job", "solver.max_time_seconds"),
    ("1000 corrections", edited(FIVE_LINK, (("solver", "max_corrections"), 1000)), 400,
     "invalid_job", "solver.max_corrections"),
    ("unknown minimizer", edited(FIVE_LINK, (("solver", "minimizer"), "newton")), 400,
     "invalid_job", "solver.minimizer"),
    ("restoration tolerance 2", edited(FIVE_LINK, (("solver", "restoration"), {"tolerance": 2})),
     400, "invalid_job", "solver.restoration.tolerance"),
    ("restoration steps 1e5", edited(FIVE_LINK, (("solver", "restoration"),
                                                {"max_iterations": 100000})),
     400, "invalid_job", "solver.restoration.max_iterations"),
    ("restoration row scale 1000 s", edited(FIVE_LINK, (("solver", "restoration"),
                                                       {"velocity_row_scale_s": 1000})),
     400, "invalid_job", "solver.restoration.velocity_row_scale_s"),
    ("unknown cost", edited(FIVE_LINK, (("cost",), {"type": "joules"})), 400, "invalid_job",
     "cost.type"),
    ("smoothing for net work", edited(FIVE_LINK, (("cost",), {"smoothing_W": 1.0})), 400,
     "invalid_job", "cost.smoothing_W"),
    ("smoothing of 1 GW", edited(FIVE_LINK, (("cost",), {"type": "positive_work",
                                                          "smoothing_W": 1e9})),
     400, "invalid_job", "cost.smoothing_W"),
    ("friction coefficient 100", edited(FIVE_LINK, (("constraints",),
                                                   {"friction_coefficient": 100})),
     400, "invalid_job", "constraints.friction_coefficient"),
    ("penalty weight 1e20", edited(FIVE_LINK, (("constraints",), {"weight": 1e20})), 400,
     "invalid_job", "constraints.weight"),
    ("margin 1", edited(FIVE_LINK, (("constraints",), {"margin": 1.0})), 400, "invalid_job",
     "constraints.margin"),
    ("a flag as a string", edited(FIVE_LINK, (("constraints",), {"friction": "yes"})), 400,
     "invalid_job", "constraints.friction"),
    ("ten samples", edited(FIVE_LINK, (("samples",), 10)), 400, "invalid_job", "samples"),
    ("fractional samples", edited(FIVE_LINK, (("samples",), 250.5)), 400, "invalid_job",
     "samples"),
    # Oversized or misshapen arrays.
    ("401 control nodes", edited(FIVE_LINK, (("initial_guess",), {"z0p": [0.0] * 7, "V": V_ROWS})),
     400, "invalid_job", "initial_guess.V"),
    ("ragged controls", edited(FIVE_LINK, (("initial_guess",), {"z0p": [0.0] * 7,
                                                                "V": [[0.0] * 8, [0.0] * 3]})),
     400, "invalid_job", "initial_guess.V[1]"),
    ("a stride of a megabyte", edited(FIVE_LINK, (S, "9" * (1 << 20))), 400, "invalid_job",
     "gait.stride"),
]

# name, method, path, headers, status, code, field: requests without a job body.
OTHER_CASES = [
    ("limit not a number", "GET", "/v1/jobs?limit=abc", {}, 400, "invalid_query", "limit"),
    ("limit beyond a page", "GET", "/v1/jobs?limit=100000000000000000000", {}, 400,
     "invalid_query", "limit"),
    ("status not UTF-8", "GET", "/v1/jobs?status=%FF%FE", {}, 400, "invalid_query", "status"),
    ("cursor with a NUL", "GET", "/v1/jobs?cursor=%00", {}, 400, "invalid_query", "cursor"),
    ("unknown parameter", "GET", "/v1/jobs?colour=red", {}, 400, "invalid_query", "colour"),
    ("result in XML", "GET", "/v1/jobs/j0123456789abcdef/result?format=xml", {}, 400,
     "invalid_query", "format"),
    ("a job id that is no id", "GET", "/v1/jobs/%2e%2e%2fetc", {}, 404, "not_found", ""),
    ("an unknown figure", "GET", "/v1/jobs/j0123456789abcdef/plots/nothing.svg", {}, 404,
     "not_found", ""),
    ("an unknown model", "GET", "/v1/models/%00", {}, 404, "not_found", ""),
    ("PUT a job", "PUT", "/v1/jobs", {}, 405, "method_not_allowed", ""),
]

# name, raw request, path template, method, status, code, field: what urllib cannot send.
RAW_CASES = [
    ("path not UTF-8", b"GET /v1/models/\xff\xfe HTTP/1.1\r\nHost: x\r\n\r\n", None, "GET", 404,
     "not_found", ""),
    ("unknown route not UTF-8", b"GET /nothing\xff HTTP/1.1\r\nHost: x\r\n\r\n", None, "GET", 404,
     "not_found", ""),
    ("Idempotency-Key not UTF-8", b"POST /v1/jobs HTTP/1.1\r\nHost: x\r\n"
     b"Content-Type: application/json\r\nIdempotency-Key: \xff\xfe\r\nContent-Length: 2\r\n\r\n{}",
     "/v1/jobs", "POST", 400, "invalid_header", "Idempotency-Key"),
    ("Idempotency-Key with a control byte", b"POST /v1/jobs HTTP/1.1\r\nHost: x\r\n"
     b"Content-Type: application/json\r\nIdempotency-Key: a\x01b\r\nContent-Length: 2\r\n\r\n{}",
     "/v1/jobs", "POST", 400, "invalid_header", "Idempotency-Key"),
    ("request line of garbage", b"\x00\x01\x02 / HTTP/1.1\r\nHost: x\r\n\r\n", None, None, 400,
     "bad_request", ""),
]


class BadRequests(unittest.TestCase):
    db = os.path.join(WORKDIR, "bad_requests_test.db")

    @classmethod
    def setUpClass(cls):
        os.makedirs(WORKDIR, exist_ok=True)
        remove_db(cls.db)
        cls.server = Server(GAITOPTD, cls.db, "--workers", "1", "--no-dds").start()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        remove_db(cls.db)

    def raw(self, request):
        url = urllib.parse.urlparse(self.server.url)
        with socket.create_connection((url.hostname, url.port), timeout=30) as s:
            s.sendall(request)
            answer = http.client.HTTPResponse(s)
            answer.begin()
            return answer.status, answer.headers, answer.read()

    def check(self, template, method, status, headers, data, expected):
        if template is not None:
            check_response(self, template, method, status, headers, data)
        error = json.loads(data)["error"]
        self.assertEqual((status, error["code"], error["field"]), expected, error["message"])
        if expected[2]:
            self.assertIn(expected[2], error["message"])
        self.assertTrue(headers.get("X-Request-Id"), "no X-Request-Id")
        self.assertEqual(self.server.request("GET", "/healthz")[0], 200)

    def test_every_case_is_its_documented_4xx(self):
        self.assertGreaterEqual(len(JOB_CASES) + len(OTHER_CASES) + len(RAW_CASES), 54)
        for name, body, status, code, field in JOB_CASES:
            with self.subTest(name):
                got, headers, data = self.server.request("POST", "/v1/jobs", body)
                self.check("/v1/jobs", "POST", got, headers, data, (status, code, field))
        for name, method, path, headers, status, code, field in OTHER_CASES:
            with self.subTest(name):
                got, answer_headers, data = self.server.request(method, path, None, headers)
                template = path_template(path)
                if template is not None and method.lower() not in DOC["paths"][template]:
                    template = None  # a 405: no operation to check it against
                self.check(template, method, got, answer_headers, data, (status, code, field))
        for name, request, template, method, status, code, field in RAW_CASES:
            with self.subTest(name):
                got, headers, data = self.raw(request)
                self.check(template, method, got, headers, data, (status, code, field))

    def test_nothing_was_stored_and_no_answer_was_a_500(self):
        self.test_every_case_is_its_documented_4xx()
        status, page = self.server.json("GET", "/v1/jobs")
        self.assertEqual((status, page["jobs"]), (200, []))
        _, _, metrics = self.server.request("GET", "/metrics")
        self.assertNotIn('code="500"', metrics.decode())

    def test_a_client_request_id_is_echoed_and_a_hostile_one_replaced(self):
        _, headers, _ = self.server.request("GET", "/healthz", None, {"X-Request-Id": "run-7.a:1"})
        self.assertEqual(headers["X-Request-Id"], "run-7.a:1")
        _, headers, _ = self.server.request("GET", "/healthz", None, {"X-Request-Id": "a b<c>"})
        self.assertNotEqual(headers["X-Request-Id"], "a b<c>")
        self.assertRegex(headers["X-Request-Id"], r"^[0-9a-f]{8}-[0-9a-f]+$")


if __name__ == "__main__":
    unittest.main(verbosity=2)
