"""Runs the real gaitoptd in a child process for the service tests: on a free loopback port,
on a database in a temporary folder, and talks to it with the standard library's HTTP client.
"""
import json
import os
import signal
import subprocess
import time
import urllib.error
import urllib.request

# The repository's root, for its examples.
ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))


class Server:
    """One gaitoptd process. start() waits for its ready line, never a fixed sleep. With a list
    as `exchanges`, every answer request() gets is appended to it as (method, path, status,
    headers), for checks over all the requests a test made."""

    def __init__(self, binary, db, *extra, prefix=None, env=None, exchanges=None, log=None):
        self.binary = binary
        self.db = db
        self.extra = list(extra)
        self.prefix = list(prefix or [])  # e.g. ["ip", "netns", "exec", NAME]
        self.env = env
        self.exchanges = exchanges
        self.log = log  # a path: the server's stderr is appended there
        self.proc = None
        self.url = None

    def start(self):
        """Its first stdout line is the ready line; a server that dies first gives ''."""
        env = dict(os.environ, **self.env) if self.env else None
        stderr = open(self.log, "a") if self.log else None
        self.proc = subprocess.Popen(
            [*self.prefix, self.binary, "--port", "0", "--db", self.db, *self.extra],
            stdout=subprocess.PIPE, stderr=stderr, text=True, env=env)
        if stderr:
            stderr.close()  # the child has its own copy
        line = self.proc.stdout.readline()
        if not line.startswith("gaitoptd listening on http://"):
            self.proc.kill()
            raise RuntimeError(f"gaitoptd did not start: {line!r}")
        self.url = line.split()[-1]
        return self

    def kill9(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait()
        self.proc.stdout.close()

    def terminate(self, timeout=30.0):
        """SIGTERM; returns (exit code, seconds it took to exit)."""
        t0 = time.monotonic()
        self.proc.send_signal(signal.SIGTERM)
        code = self.proc.wait(timeout=timeout)
        self.proc.stdout.close()
        return code, time.monotonic() - t0

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        if self.proc and not self.proc.stdout.closed:
            self.proc.stdout.close()

    def request(self, method, path, body=None, headers=None, content_type="application/json"):
        """(status, headers, body bytes) for any answer, errors included."""
        data = body.encode() if isinstance(body, str) else body
        req = urllib.request.Request(self.url + path, data=data, method=method)
        if data is not None and content_type:
            req.add_header("Content-Type", content_type)
        for k, v in (headers or {}).items():
            req.add_header(k, v)
        try:
            with urllib.request.urlopen(req, timeout=60) as r:
                status, answer_headers, data = r.status, r.headers, r.read()
        except urllib.error.HTTPError as e:
            status, answer_headers, data = e.code, e.headers, e.read()
        if self.exchanges is not None:
            self.exchanges.append((method, path, status, answer_headers))
        return status, answer_headers, data

    def json(self, method, path, body=None, headers=None):
        status, _, data = self.request(method, path, body, headers)
        return status, json.loads(data)

    def wait_status(self, job_id, statuses, timeout=300.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            status, job = self.json("GET", f"/v1/jobs/{job_id}")
            if status == 200 and job["status"] in statuses:
                return job
            time.sleep(0.05)
        raise AssertionError(f"job {job_id} never reached {statuses}: {job}")


def quick_job(models_warm_start=None):
    """The five-link job with a loose convergence test and few samples: a real solve of about a
    second (less from a warm start)."""
    job = {
        "model": {"bundled": "five_link_runner"},
        "gait": {"stride": 0.5, "period": 0.5},
        "solver": {"gradient_tolerance": 0.5, "max_iterations": 50},
        "samples": 200,
    }
    if models_warm_start is not None:
        job["initial_guess"] = models_warm_start
    return json.dumps(job)


def long_job():
    """A five-link job that runs until cancelled (or for its 5000 iterations), for a test that
    needs a job running while it acts: the physical example's problem, whose penalty's tail is
    long, under convergence tests it cannot meet (the net-work problem under them stalled in its
    line search after about 9 s)."""
    job = json.loads(quick_job())
    with open(os.path.join(ROOT, "examples", "five_link_running_physical.json")) as f:
        physical = json.load(f)
    for key in ("gait", "cost", "constraints"):
        job[key] = physical[key]
    job["solver"] = {"gradient_tolerance": 1e-14, "function_tolerance": 0.0, "max_iterations": 5000}
    return json.dumps(job)


def quick_biped12_job():
    """The 3D biped's example job with the loose convergence test of quick_job: a real solve of
    its free-base problem (restoration, line searches, convergence) of some seconds."""
    return json.dumps({
        "model": {"bundled": "biped12"},
        "gait": {"stride": 0.5, "period": 0.5},
        "solver": {"gradient_tolerance": 0.5, "max_iterations": 50},
        "samples": 200,
    })


def db_files(db):
    return [db + s for s in ("", "-wal", "-shm")]


def remove_db(db):
    for f in db_files(db):
        if os.path.exists(f):
            os.remove(f)


class Postgres:
    """A PostgreSQL server of the test's own (Debian's postgresql): initdb into a temporary
    folder, started by pg_ctl on a Unix socket in it (no TCP port), stopped and removed by
    stop(). PostgreSQL refuses to run as root: as root, its tools run as `nobody`."""

    PORT = 5432  # names the socket file in the server's own folder only

    def __init__(self):
        import pwd
        import shutil
        import tempfile
        self._shutil = shutil
        bindir = subprocess.run(["pg_config", "--bindir"], capture_output=True, text=True)
        self.bindir = bindir.stdout.strip() if bindir.returncode == 0 else ""
        if not os.path.exists(os.path.join(self.bindir, "initdb")):
            self.bindir = "/usr/lib/postgresql/15/bin"  # Debian's postgresql-15
        self.dir = tempfile.mkdtemp(prefix="gaitopt-pg-")
        self.as_user = []
        if os.geteuid() == 0:
            nobody = pwd.getpwnam("nobody")
            os.chown(self.dir, nobody.pw_uid, nobody.pw_gid)
            self.as_user = ["runuser", "-u", "nobody", "--"]
        self._tool("initdb", "-D", self.dir + "/data", "-U", "postgres", "--auth=trust",
                   "-E", "UTF8", "--no-locale", "-N")
        self.start()

    def _tool(self, name, *args):
        subprocess.run([*self.as_user, os.path.join(self.bindir, name), *args], check=True,
                       stdout=subprocess.DEVNULL)

    def start(self):
        self._tool("pg_ctl", "-D", self.dir + "/data", "-l", self.dir + "/log", "-w", "-o",
                   f"-k {self.dir} -c listen_addresses='' -p {self.PORT}", "start")

    def restart(self):
        """pg_ctl restart: every connection is ended, the data kept."""
        self._tool("pg_ctl", "-D", self.dir + "/data", "-l", self.dir + "/log", "-w", "-m",
                   "fast", "-o", f"-k {self.dir} -c listen_addresses='' -p {self.PORT}",
                   "restart")

    def conninfo(self, dbname="postgres"):
        return f"host={self.dir} port={self.PORT} user=postgres dbname={dbname}"

    def create_database(self, name):
        subprocess.run(["psql", "-q", "-v", "ON_ERROR_STOP=1", self.conninfo(), "-c",
                        f"CREATE DATABASE {name}"], check=True)

    def halt(self):
        """Stops the server, keeping its data for start()."""
        self._tool("pg_ctl", "-D", self.dir + "/data", "-m", "fast", "-w", "stop")

    def stop(self):
        self.halt()
        self._shutil.rmtree(self.dir, ignore_errors=True)
