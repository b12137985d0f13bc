"""Trajectories on DDS end to end, every party in its own process: gaitoptd with its
publisher, gaitopt-listen, gaitopt-play, a ROS 2-typed subscriber built from an independent
IDL (ros2_listener) and a large-sample publisher (publish_large_trajectory). Tests wait for
DDS matching or for the samples themselves, never a fixed sleep.

Each run uses its own DDS domain and topic prefix, so that concurrent test runs do not hear
each other. All traffic stays on loopback, except in the two-namespace test, which runs inside
network namespaces it makes itself.
"""
import json
import os
import shutil
import subprocess
import sys
import time
import unittest

sys.path.insert(0, os.environ["SERVICE_TESTS"])
from gaitoptd_harness import Server, quick_biped12_job, quick_job, remove_db  # noqa: E402

GAITOPTD = os.environ["GAITOPTD"]
GAITOPT = os.environ["GAITOPT"]
LISTEN = os.environ["GAITOPT_LISTEN"]
PLAY = os.environ["GAITOPT_PLAY"]
ROS2_LISTENER = os.environ["ROS2_LISTENER"]
PUBLISH_LARGE = os.environ["PUBLISH_LARGE"]
WORKDIR = os.environ["WORKDIR"]

DOMAIN = str(100 + os.getpid() % 100)
PREFIX = f"gaitopt_test_{os.getpid()}"
DDS_ARGS = ["--dds-domain", DOMAIN, "--dds-topic-prefix", PREFIX]
LISTEN_ARGS = ["--domain", DOMAIN, "--topic-prefix", PREFIX]


class Listener:
    """gaitopt-listen in a child process; waits for its 'matched' line."""

    def __init__(self, *args, prefix=(), env=None):
        full_env = dict(os.environ, **env) if env else None
        self.proc = subprocess.Popen([*prefix, LISTEN, *args], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True, env=full_env)
        self.lines = []

    def wait_matched(self):
        for line in self.proc.stdout:
            self.lines.append(line)
            if line.startswith("gaitopt-listen: matched"):
                return
        raise AssertionError(f"gaitopt-listen ended unmatched: {self.lines} "
                             f"{self.proc.stderr.read()}")

    def finish(self, timeout=300):
        out, err = self.proc.communicate(timeout=timeout)
        self.lines += out.splitlines(keepends=True)
        return self.proc.returncode, self.lines, err


class GaitoptDds(unittest.TestCase):
    shared = {}

    @classmethod
    def setUpClass(cls):
        os.makedirs(WORKDIR, exist_ok=True)
        cls.db = os.path.join(WORKDIR, "dds_test.db")
        remove_db(cls.db)
        cls.server = Server(GAITOPTD, cls.db, "--workers", "1", *DDS_ARGS).start()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        remove_db(cls.db)

    def out_dir(self, name):
        d = os.path.join(WORKDIR, name)
        shutil.rmtree(d, ignore_errors=True)
        return d

    def rest_result(self, job_id):
        status, _, data = self.server.request("GET", f"/v1/jobs/{job_id}/result")
        self.assertEqual(status, 200)
        return data

    def test_1_a_rest_job_arrives_on_dds_equal_to_its_rest_result_with_events_in_order(self):
        out = self.out_dir("listen1")
        listener = Listener(*LISTEN_ARGS, "--events", "--once", "--out", out, "--timeout", "600")
        listener.wait_matched()
        status, job = self.server.json("POST", "/v1/jobs", quick_job())
        self.assertEqual(status, 202)
        job_id = job["id"]
        code, lines, err = listener.finish()
        self.assertEqual(code, 0, err)
        with open(os.path.join(out, f"{job_id}.json"), "rb") as f:
            dds_copy = f.read()
        rest = self.rest_result(job_id)
        self.assertEqual(dds_copy, rest)  # the same bytes, so the same doubles
        events = [line.split()[2] for line in lines
                  if line.startswith("event ") and line.split()[1] == job_id]
        self.assertEqual(events, ["queued", "running", "succeeded"])
        summary = [line for line in lines if line.startswith("trajectory ")]
        self.assertEqual(len(summary), 1)
        self.assertIn("five_link_runner", summary[0])
        GaitoptDds.shared["first"] = job_id
        GaitoptDds.shared["solution"] = json.loads(rest)["solution"]

    def test_2_a_late_subscriber_receives_the_three_finished_trajectories(self):
        ids = [self.shared["first"]]
        for _ in range(2):
            status, job = self.server.json("POST", "/v1/jobs",
                                           quick_job(self.shared["solution"]))
            ids.append(job["id"])
        for job_id in ids:
            self.server.wait_status(job_id, ["succeeded"])
        out = self.out_dir("listen2")
        listener = Listener(*LISTEN_ARGS, "--count", "3", "--out", out, "--timeout", "60")
        code, lines, err = listener.finish()
        self.assertEqual(code, 0, err)
        self.assertEqual(sorted(f[:-5] for f in os.listdir(out)), sorted(ids))
        for job_id in ids:
            with open(os.path.join(out, f"{job_id}.json"), "rb") as f:
                self.assertEqual(f.read(), self.rest_result(job_id))
        GaitoptDds.shared["last"] = ids[-1]

    def test_3_a_ros2_typed_subscriber_decodes_the_joint_trajectory(self):
        r = subprocess.run([ROS2_LISTENER, DOMAIN, PREFIX, "30"], capture_output=True,
                           text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr + r.stdout)
        got = json.loads(r.stdout.splitlines()[-1])
        self.assertEqual(got["type"], "trajectory_msgs::msg::dds_::JointTrajectory_")
        self.assertEqual(got["count"], 3)  # the publisher's history: three jobs
        result = json.loads(self.rest_result(self.shared["last"]))
        actuated = result["model"]["actuated"]
        self.assertEqual(got["joint_names"], actuated)
        self.assertEqual(got["frame_id"], result["model"]["base_link"])
        tr = result["trajectory"]
        self.assertEqual(got["points"], len(tr["t"]) - 1)  # take-off once
        self.assertEqual(got["first_positions"], tr["q"][0][:len(actuated)])
        self.assertEqual(got["first_velocities"], tr["qd"][0][:len(actuated)])
        self.assertEqual(got["first_effort"], tr["tau"][0])
        self.assertAlmostEqual(got["last_time"], result["gait"]["period"], places=9)

    def test_3b_a_biped12_joint_trajectory_carries_its_twelve_joints_as_the_rest_result(self):
        status, job = self.server.json("POST", "/v1/jobs", quick_biped12_job())
        self.assertEqual(status, 202)
        job_id = job["id"]
        self.server.wait_status(job_id, ["succeeded", "failed"], timeout=600)
        status, job = self.server.json("GET", f"/v1/jobs/{job_id}")
        self.assertEqual(job["status"], "succeeded", job)
        r = subprocess.run([ROS2_LISTENER, DOMAIN, PREFIX, "30"], capture_output=True,
                           text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr + r.stdout)
        got = json.loads(r.stdout.splitlines()[-1])
        result = json.loads(self.rest_result(job_id))
        self.assertEqual(result["model"]["base"], "free")
        actuated = result["model"]["actuated"]
        self.assertEqual(len(actuated), 12)
        self.assertEqual(got["joint_names"], actuated)
        # Every point equals the REST trajectory's sample (the take-off instant once, as its
        # flight sample), the base coordinates left out: ROS 2 commands the joints.
        tr = result["trajectory"]
        kept = [i for i in range(len(tr["t"]))
                if i + 1 == len(tr["t"]) or tr["t"][i + 1] != tr["t"][i]]
        self.assertEqual(got["points"], len(kept))
        GaitoptDds.shared["last"] = job_id  # gaitopt-play's test plays it: the 3D reflection
        for k, i in enumerate(kept):
            self.assertEqual(got["positions"][k], tr["q"][i][:12])
            self.assertEqual(got["velocities"][k], tr["qd"][i][:12])
            self.assertEqual(got["accelerations"][k], tr["qdd"][i][:12])
            self.assertEqual(got["efforts"][k], tr["tau"][i])
            self.assertAlmostEqual(got["times"][k], tr["t"][i], places=8)

    def test_4_gaitopt_play_streams_continuous_set_points_from_the_latest_gait(self):
        out = os.path.join(WORKDIR, "setpoints.csv")
        r = subprocess.run([PLAY, *LISTEN_ARGS, "--steps", "4", "--no-pacing", "--out", out,
                            "--timeout", "60"], capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn(self.shared["last"], r.stderr)  # the newest trajectory
        with open(out) as f:
            header = f.readline().strip().split(",")
            rows = [line.strip().split(",") for line in f]
        result = json.loads(self.rest_result(self.shared["last"]))
        na = len(result["model"]["actuated"])
        self.assertEqual(header[3:3 + na], result["model"]["actuated"])
        self.assertEqual(len(rows), 4 * 500 + 1)  # 1 kHz over 4 steps of 0.5 s
        self.assertEqual([r[1] for r in rows[499:502]], ["0", "1", "1"])
        self.assertEqual(rows[600][2], "right")  # the legs swap at each boundary
        tr = result["trajectory"]
        self.assertAlmostEqual(float(rows[0][3]), tr["q"][0][0], places=7)
        # Continuous positions: no change between set-points larger than the fastest joint
        # allows in 1 ms (with the interpolation's margin), boundaries included.
        vmax = max(abs(v) for row in tr["qd"] for v in row[:na])
        for a, b in zip(rows, rows[1:]):
            for j in range(3, 3 + na):
                self.assertLessEqual(abs(float(b[j]) - float(a[j])), 1.5 * vmax * 1e-3,
                                     f"jump at t = {b[0]}")

    def test_5_a_large_trajectory_arrives_whole(self):
        sent = os.path.join(WORKDIR, "large_sent.json")
        pub = subprocess.Popen([PUBLISH_LARGE, DOMAIN, PREFIX + "_large", sent],
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        try:
            self.assertIn("published", pub.stdout.readline())
            out = self.out_dir("listen_large")
            listener = Listener("--domain", DOMAIN, "--topic-prefix", PREFIX + "_large",
                                "--once", "--out", out, "--timeout", "120")
            code, lines, err = listener.finish()
            self.assertEqual(code, 0, err)
        finally:
            pub.stdin.close()
            pub.wait(timeout=60)
            pub.stdout.close()
        line = [ln for ln in lines if ln.startswith("trajectory ")][0]
        self.assertIn("samples 10000 joints 12", line)
        with open(sent, "rb") as a, open(os.path.join(out, "jlarge0000000000.json"), "rb") as b:
            self.assertEqual(a.read(), b.read())

    def test_6_a_dds_failure_leaves_the_job_succeeded_and_stored(self):
        bad = os.path.join(WORKDIR, "invalid_profile.xml")
        with open(bad, "w") as f:
            f.write("<dds><profiles><participant profile_name=")
        db = os.path.join(WORKDIR, "dds_failure.db")
        remove_db(db)
        server = Server(GAITOPTD, db, "--workers", "1", *DDS_ARGS,
                        env={"FASTRTPS_DEFAULT_PROFILES_FILE": bad}).start()
        try:
            status, job = server.json("POST", "/v1/jobs", quick_job(self.shared["solution"]))
            done = server.wait_status(job["id"], ["succeeded", "failed"])
            self.assertEqual(done["status"], "succeeded")
            status, _, data = server.request("GET", f"/v1/jobs/{job['id']}/result")
            self.assertEqual(status, 200)
            self.assertTrue(json.loads(data)["convergence"]["converged"])
            # queued, running, the trajectory, succeeded: each one counted, by the publisher's
            # own thread, so wait for the count rather than race it.
            deadline = time.monotonic() + 30
            while True:
                _, _, metrics = server.request("GET", "/metrics")
                failures = [line for line in metrics.decode().splitlines()
                            if line.startswith("gaitopt_dds_publish_failures_total ")]
                count = int(failures[0].split()[1])
                if count >= 4 or time.monotonic() > deadline:
                    break
                time.sleep(0.05)
            self.assertGreaterEqual(count, 4)
        finally:
            server.stop()
            remove_db(db)

    def test_7_the_trajectory_crosses_between_two_network_namespaces(self):
        reason = netns_unavailable()
        if reason:
            print(f"\nskipped: two-namespace DDS test: {reason}", file=sys.stderr)
            self.skipTest(reason)
        ns = Namespaces()
        try:
            ns.create()
            db = os.path.join(WORKDIR, "netns.db")
            remove_db(db)
            server = Server(GAITOPTD, db, "--workers", "1", *DDS_ARGS,
                            prefix=ns.exec_a, env={"FASTRTPS_DEFAULT_PROFILES_FILE": ns.profile_a})
            server.start()
            try:
                out = self.out_dir("listen_netns")
                listener = Listener(*LISTEN_ARGS, "--once", "--out", out, "--timeout", "300",
                                    prefix=ns.exec_b,
                                    env={"FASTRTPS_DEFAULT_PROFILES_FILE": ns.profile_b})
                listener.wait_matched()
                job_file = os.path.join(WORKDIR, "netns_job.json")
                with open(job_file, "w") as f:
                    f.write(quick_job(self.shared["solution"]))
                r = subprocess.run([*ns.exec_a, GAITOPT, "--server", server.url, "submit",
                                    job_file], capture_output=True, text=True, timeout=60)
                self.assertEqual(r.returncode, 0, r.stderr)
                job_id = r.stdout.strip()
                code, lines, err = listener.finish()
                self.assertEqual(code, 0, err)
                rest = os.path.join(WORKDIR, "netns_rest.json")
                r = subprocess.run([*ns.exec_a, GAITOPT, "--server", server.url, "result", job_id,
                                    "-o", rest], capture_output=True, text=True, timeout=60)
                self.assertEqual(r.returncode, 0, r.stderr)
                with open(rest, "rb") as a, open(os.path.join(out, f"{job_id}.json"), "rb") as b:
                    self.assertEqual(a.read(), b.read())
            finally:
                server.stop()
                remove_db(db)
        finally:
            ns.delete()


def netns_unavailable():
    if os.geteuid() != 0:
        return "not running as root"
    if shutil.which("ip") is None:
        return "no ip command (iproute2)"
    name = f"gaitopt_probe_{os.getpid()}"
    r = subprocess.run(["ip", "netns", "add", name], capture_output=True, text=True)
    if r.returncode != 0:
        return f"ip netns add failed: {r.stderr.strip()}"
    subprocess.run(["ip", "netns", "delete", name], capture_output=True)
    return None


class Namespaces:
    """Two namespaces of this test's own, joined by a veth pair, with UDP-only Fast DDS
    profiles on the veth addresses (shared memory would bypass the network: /dev/shm is
    shared between namespaces)."""

    def __init__(self):
        tag = os.getpid() % 100000
        self.a, self.b = f"gaitoptA{tag}", f"gaitoptB{tag}"
        self.veth_a, self.veth_b = f"gva{tag}", f"gvb{tag}"
        self.ip_a, self.ip_b = "10.213.7.1", "10.213.7.2"
        self.exec_a = ["ip", "netns", "exec", self.a]
        self.exec_b = ["ip", "netns", "exec", self.b]
        self.profile_a = os.path.join(WORKDIR, "profile_a.xml")
        self.profile_b = os.path.join(WORKDIR, "profile_b.xml")

    def run(self, *cmd):
        subprocess.run(cmd, check=True, capture_output=True)

    def create(self):
        self.run("ip", "netns", "add", self.a)
        self.run("ip", "netns", "add", self.b)
        self.run("ip", "link", "add", self.veth_a, "type", "veth", "peer", "name", self.veth_b)
        self.run("ip", "link", "set", self.veth_a, "netns", self.a)
        self.run("ip", "link", "set", self.veth_b, "netns", self.b)
        for ns, dev, ip in ((self.a, self.veth_a, self.ip_a), (self.b, self.veth_b, self.ip_b)):
            self.run("ip", "-n", ns, "addr", "add", f"{ip}/24", "dev", dev)
            self.run("ip", "-n", ns, "link", "set", dev, "up")
            self.run("ip", "-n", ns, "link", "set", "lo", "up")
        write_profile(self.profile_a, self.ip_a, self.ip_b)
        write_profile(self.profile_b, self.ip_b, self.ip_a)

    def delete(self):
        for ns in (self.a, self.b):
            subprocess.run(["ip", "netns", "delete", ns], capture_output=True)


def write_profile(path, own, peer):
    with open(path, "w") as f:
        f.write(f"""<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>veth_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>{own}</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="veth_only" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>veth_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>{peer}</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
""")


if __name__ == "__main__":
    unittest.main(verbosity=2)
