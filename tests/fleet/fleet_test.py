#!/usr/bin/env python3
"""The loopback fleet: redis-server, nginx and three `shadelab serve` replicas, for real.

Everything listens on 127.0.0.1 ephemeral ports, with its configuration generated into a
temporary folder that is removed at the end. The test

  1. submits a burst of mixed jobs (render, fill, transform, check, compare) through nginx, each
     with an Idempotency-Key (a client retries 502/503/504 and lost connections with the same
     key, as a grading script should);
  2. SIGKILLs one replica while Redis shows it running a job, and starts a new one in its place;
  3. stops Redis (SIGTERM) with jobs still unfinished and starts it again on its append-only file;
  4. submits a second wave after the restart;

and checks: every job reaches `succeeded`, its result was written exactly once (`writes` = 1 in
its Redis hash), the job the killed replica was running was taken over and finished elsewhere,
every result has the bytes (and ETag) of the same synchronous request, results are fetched
through replicas other than the one that ran them (directly from each other replica too), and
all results are still there after the Redis restart. Bounded: a fixed number of requests and a
deadline for the whole run (--deadline, default 240 s). Figures are printed at the end.
"""

import argparse
import base64
import http.client
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

FAILURES = []


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAIL:", what, flush=True)
    return cond


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# ---- A minimal RESP client (Redis protocol), for the checks that read Redis directly --------

class Redis:
    def __init__(self, port):
        self.port = port
        self.sock = None

    def _connect(self):
        self.sock = socket.create_connection(("127.0.0.1", self.port), timeout=5)
        self.buf = b""

    def _line(self):
        while b"\r\n" not in self.buf:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise ConnectionError("redis closed")
            self.buf += chunk
        line, self.buf = self.buf.split(b"\r\n", 1)
        return line

    def _exact(self, n):
        while len(self.buf) < n + 2:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise ConnectionError("redis closed")
            self.buf += chunk
        data, self.buf = self.buf[:n], self.buf[n + 2:]
        return data

    def _reply(self):
        line = self._line()
        t, rest = line[:1], line[1:]
        if t == b"+":
            return rest.decode()
        if t == b"-":
            raise RuntimeError(rest.decode())
        if t == b":":
            return int(rest)
        if t == b"$":
            n = int(rest)
            return None if n < 0 else self._exact(n)
        if t == b"*":
            n = int(rest)
            return None if n < 0 else [self._reply() for _ in range(n)]
        raise RuntimeError("bad reply %r" % line)

    def call(self, *args):
        if self.sock is None:
            self._connect()
        out = b"*%d\r\n" % len(args)
        for a in args:
            a = a if isinstance(a, bytes) else str(a).encode()
            out += b"$%d\r\n%s\r\n" % (len(a), a)
        try:
            self.sock.sendall(out)
            return self._reply()
        except (OSError, ConnectionError):
            self.sock = None
            raise

    def close(self):
        if self.sock:
            self.sock.close()
            self.sock = None


# ---- Processes ------------------------------------------------------------------------------

class Fleet:
    def __init__(self, exe, tmp, replicas):
        self.exe, self.tmp = exe, tmp
        self.redis_port = free_port()
        self.nginx_port = free_port()
        self.replica_count = replicas
        self.redis_proc = None
        self.nginx_proc = None
        self.replicas = {}   # name -> (proc, port)
        self.logs = []

    def start_redis(self):
        conf = os.path.join(self.tmp, "redis.conf")
        with open(conf, "w") as f:
            f.write("bind 127.0.0.1\nport %d\ndir %s\nappendonly yes\nappendfsync always\n"
                    "save \"\"\ndaemonize no\nprotected-mode yes\nlogfile %s\n"
                    % (self.redis_port, self.tmp, os.path.join(self.tmp, "redis.log")))
        self.redis_proc = subprocess.Popen(["redis-server", conf], stdout=subprocess.DEVNULL,
                                           stderr=subprocess.DEVNULL)
        r = Redis(self.redis_port)
        deadline = time.monotonic() + 20
        while True:
            try:
                if r.call("PING") == "PONG":
                    # A freshly started Redis answers LOADING while it reads its AOF.
                    r.call("DBSIZE")
                    break
            except (OSError, ConnectionError, RuntimeError):
                pass
            if time.monotonic() > deadline or self.redis_proc.poll() is not None:
                raise RuntimeError("redis-server did not start")
            time.sleep(0.05)
        r.close()

    def stop_redis(self):
        self.redis_proc.send_signal(signal.SIGTERM)
        self.redis_proc.wait(timeout=20)

    def start_replica(self, name):
        log = open(os.path.join(self.tmp, name + ".log"), "w")
        self.logs.append(log)
        proc = subprocess.Popen(
            [self.exe, "serve", "--host", "127.0.0.1", "--port", "0",
             "--redis", "redis://127.0.0.1:%d" % self.redis_port,
             "--replica-id", name, "--workers", "1", "--io-threads", "1",
             "--redis-visibility-timeout", "2", "--no-access-log"],
            stdout=subprocess.PIPE, stderr=log, text=True)
        line = proc.stdout.readline()
        event = json.loads(line)
        assert event["event"] == "listening", line
        self.replicas[name] = (proc, event["port"])
        return event["port"]

    def write_nginx(self):
        servers = "".join("        server 127.0.0.1:%d max_fails=1 fail_timeout=2s;\n" % port
                          for _, port in self.replicas.values())
        user = "user root;\n" if os.geteuid() == 0 else ""
        conf = open(os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                 "nginx.conf.in")).read()
        conf = (conf.replace("@USER@", user).replace("@TMP@", self.tmp)
                .replace("@PORT@", str(self.nginx_port)).replace("@SERVERS@", servers))
        path = os.path.join(self.tmp, "nginx.conf")
        with open(path, "w") as f:
            f.write(conf)
        return path

    def start_nginx(self):
        path = self.write_nginx()
        self.nginx_proc = subprocess.Popen(["nginx", "-p", self.tmp, "-c", path],
                                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        deadline = time.monotonic() + 20
        while True:
            try:
                with socket.create_connection(("127.0.0.1", self.nginx_port), timeout=1):
                    break
            except OSError:
                if time.monotonic() > deadline or self.nginx_proc.poll() is not None:
                    raise RuntimeError("nginx did not start: %s" %
                                       self.nginx_proc.stderr.read().decode())
                time.sleep(0.05)

    def reload_nginx(self):
        self.write_nginx()
        self.nginx_proc.send_signal(signal.SIGHUP)

    def stop_all(self):
        for proc, _ in self.replicas.values():
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
        for proc, _ in self.replicas.values():
            try:
                proc.wait(timeout=40)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        for p in (self.nginx_proc, self.redis_proc):
            if p is not None and p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        for log in self.logs:
            log.close()


# ---- HTTP -----------------------------------------------------------------------------------

class Client:
    """One keep-alive connection; request() retries lost connections once."""

    def __init__(self, port):
        self.port = port
        self.conn = None

    def request(self, method, path, body=None, headers=None):
        headers = dict(headers or {})
        data = None
        if body is not None:
            data = json.dumps(body).encode()
            headers["Content-Type"] = "application/json"
        for attempt in range(2):
            if self.conn is None:
                self.conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=30)
            try:
                self.conn.request(method, path, body=data, headers=headers)
                res = self.conn.getresponse()
                payload = res.read()
                if res.getheader("Connection", "").lower() == "close":
                    self.conn.close()
                    self.conn = None
                return res.status, {k.lower(): v for k, v in res.getheaders()}, payload
            except (OSError, http.client.HTTPException):
                self.conn.close()
                self.conn = None
                if attempt == 1:
                    return 0, {}, b""
        return 0, {}, b""


RETRYABLE = {0, 502, 503, 504}


def with_retries(client, deadline, method, path, body=None, headers=None):
    """Retries what a client should retry (lost connection, 502, 503 with Retry-After, 504)."""
    delay = 0.05
    while True:
        status, hdrs, payload = client.request(method, path, body, headers)
        if status not in RETRYABLE or time.monotonic() > deadline:
            return status, hdrs, payload
        wait = delay
        if "retry-after" in hdrs:
            wait = min(float(hdrs["retry-after"]), 1.0)
        time.sleep(wait)
        delay = min(delay * 2, 0.5)


# ---- The jobs -------------------------------------------------------------------------------

def heavy(i):
    """The jobs the replica is killed under: long enough (a 1536x1536 Phong sphere of 256
    segments, about 0.1 s) that one cannot finish between the look and the kill, and each one
    different (its own light), so that none is a result-cache hit that ends as it starts."""
    return i % 20 == 10


def render_request(i):
    size = 1536 if heavy(i) else (128 if i % 7 == 0 else 48)
    light_x = 3 + i / 64 if heavy(i) else 3 + (i % 11)
    return {"width": size, "height": size, "background": [0.1, 0.1, 0.1],
            "lights": [{"type": "point", "position": [light_x, 4, 5],
                        "intensity": [1, 1, 1]}],
            "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1,
                         "segments": 256 if heavy(i) else 24 + 4 * (i % 5)}],
            "shading": "phong" if heavy(i) else ["flat", "gouraud", "phong"][i % 3]}


def fill_request(i):
    return {"width": 40, "height": 30, "background": [1, 1, 1], "algorithm": "parity",
            "shapes": [{"contours": [[[2, 2], [30 + (i % 9), 6], [12, 27]]],
                        "color": [(i % 10) / 10, 0.2, 0.5]}]}


def transform_request(i):
    return {"point": [i % 13, 1, 2], "rotation": {"axis": ["x", "y", "z"][i % 3],
                                                   "angle_deg": 15 * (i % 24)}}


def check_request(i):
    return {"problem": {"point": [10, 0, 10], "rotation": {"axis": "x", "angle_deg": 60,
                                                            "through": [5, 5, 5]}},
            "answer": {"point": [10, 2.5 - 4.33 + (i % 3), 7.5 - 4.33]}, "tolerance": 1e-3}


def job_of(i, candidates):
    kind = ["render", "fill", "transform", "check", "compare"][i % 5]
    if kind == "render":
        return kind, render_request(i)
    if kind == "fill":
        return kind, fill_request(i)
    if kind == "transform":
        return kind, transform_request(i)
    if kind == "check":
        return kind, check_request(i)
    # compare: a candidate rendered by the fleet itself (one of a few), against requests that
    # share its canvas; every fifth passes, the others differ by their light.
    j = (i // 5) % len(candidates)
    req, png = candidates[j]
    request = json.loads(json.dumps(req))
    request["lights"][0]["position"][1] += (i // 5) % 3
    return kind, {"kind": "render", "request": request,
                  "candidate_png_base64": base64.b64encode(png).decode()}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--shadelab", required=True)
    ap.add_argument("--jobs", type=int, default=500, help="jobs of the first wave")
    ap.add_argument("--second-wave", type=int, default=100)
    ap.add_argument("--clients", type=int, default=8)
    ap.add_argument("--deadline", type=float, default=240)
    args = ap.parse_args()

    t0 = time.monotonic()
    deadline = t0 + args.deadline
    tmp = tempfile.mkdtemp(prefix="shadelab-fleet-")
    fleet = Fleet(args.shadelab, tmp, 3)
    figures = {}
    try:
        fleet.start_redis()
        for n in range(3):
            fleet.start_replica("r%d" % (n + 1))
        fleet.start_nginx()
        front = Client(fleet.nginx_port)
        redis = Redis(fleet.redis_port)

        # Compare candidates: a few renders made through the fleet (the 48x48 canvas).
        candidates = []
        for j in range(3):
            req = render_request(5 * j + 1)
            req["width"] = req["height"] = 48
            status, _, png = with_retries(front, deadline, "POST", "/v1/render", req)
            check(status == 200, "candidate render answered %d" % status)
            candidates.append((req, png))

        total = args.jobs + args.second_wave
        jobs = [job_of(i, candidates) for i in range(total)]
        ids = [None] * total
        lock = threading.Lock()
        submitted = [0]

        def submit_range(indices):
            client = Client(fleet.nginx_port)
            for i in indices:
                kind, request = jobs[i]
                status, hdrs, payload = with_retries(
                    client, deadline, "POST", "/v1/jobs", {"kind": kind, "request": request},
                    {"Idempotency-Key": "fleet-%d" % i})
                if check(status == 202, "job %d: submit answered %d %s" % (i, status, payload[:200])):
                    ids[i] = json.loads(payload)["id"]
                with lock:
                    submitted[0] += 1

        def run_wave(first, count):
            threads = []
            for c in range(args.clients):
                idx = list(range(first + c, first + count, args.clients))
                threads.append(threading.Thread(target=submit_range, args=(idx,)))
            for t in threads:
                t.start()
            return threads

        # Wave 1, with a replica killed while it runs a job.
        t_burst = time.monotonic()
        threads = run_wave(0, args.jobs)
        victim = "r2"
        victim_job = None
        # Mid-burst: once 40 % of the wave is in, a heavy job running on the victim.
        while victim_job is None and time.monotonic() < deadline:
            with lock:
                count = submitted[0]
                known = [(i, x) for i, x in enumerate(ids[: args.jobs]) if x and heavy(i)]
            if count < args.jobs * 0.4:
                time.sleep(0.01)
                continue
            for _, job_id in known:
                fields = redis.call("HMGET", "shadelab:job:" + job_id, "state", "worker")
                if fields[0] == b"running" and fields[1] == victim.encode():
                    # Frozen before the second look: a stopped replica writes nothing more, so a
                    # job still running on it now dies with it.
                    fleet.replicas[victim][0].send_signal(signal.SIGSTOP)
                    fields = redis.call("HMGET", "shadelab:job:" + job_id, "state", "worker")
                    if fields[0] == b"running" and fields[1] == victim.encode():
                        victim_job = job_id
                        break
                    fleet.replicas[victim][0].send_signal(signal.SIGCONT)
            if victim_job is None and all(not t.is_alive() for t in threads):
                # Everything is in: go on looking while a heavy job is unfinished.
                left = [x for _, x in known if redis.call(
                    "HGET", "shadelab:job:" + x, "state") in (b"queued", b"running")]
                if not left:
                    break
        check(victim_job is not None, "found a job running on %s to kill it under" % victim)
        proc, _ = fleet.replicas[victim]
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        if victim_job:
            fields = redis.call("HMGET", "shadelab:job:" + victim_job, "state", "worker")
            check(fields == [b"running", victim.encode()],
                  "the victim's job was still running on it when it died: %s" % fields)
        killed_at = submitted[0]
        figures["killed_after_submissions"] = killed_at
        # Its replacement (a new pod, a new name), and nginx told about it.
        del fleet.replicas[victim]
        fleet.start_replica("r4")
        fleet.reload_nginx()
        for t in threads:
            t.join()
        figures["wave1_submit_s"] = round(time.monotonic() - t_burst, 2)

        # Redis restarted on its append-only file, with jobs still unfinished.
        unfinished = 0
        for job_id in ids[: args.jobs]:
            if job_id and redis.call("HGET", "shadelab:job:" + job_id, "state") in (b"queued", b"running"):
                unfinished += 1
        figures["unfinished_at_redis_restart"] = unfinished
        redis.close()
        fleet.stop_redis()
        # Without Redis a replica is not ready and job routes are 503 problems, at once.
        name, (_, port) = sorted(fleet.replicas.items())[0]
        probe = Client(port)
        t_lost = time.monotonic()
        while time.monotonic() < t_lost + 5:
            s_ready, h_ready, _ = probe.request("GET", "/readyz")
            if s_ready == 503:
                break
            time.sleep(0.05)
        check(s_ready == 503 and "retry-after" in h_ready, "%s /readyz without Redis: %d" % (name, s_ready))
        t_req = time.monotonic()
        s_job, h_job, b_job = probe.request("POST", "/v1/jobs", {"kind": "transform",
                                                                 "request": transform_request(1)})
        figures["job_route_without_redis_ms"] = round(1000 * (time.monotonic() - t_req), 1)
        check(s_job == 503 and h_job.get("content-type") == "application/problem+json"
              and "retry-after" in h_job, "POST /v1/jobs without Redis: %d %s" % (s_job, b_job[:200]))
        s_sync, _, _ = probe.request("POST", "/v1/transform", transform_request(1))
        check(s_sync == 200, "sync route without Redis: %d" % s_sync)
        fleet.start_redis()
        t_back = time.monotonic()
        while time.monotonic() < t_back + 15:
            s_ready, _, _ = probe.request("GET", "/readyz")
            if s_ready == 200:
                break
            time.sleep(0.05)
        check(s_ready == 200, "%s ready again after Redis came back" % name)
        figures["ready_again_after_redis_s"] = round(time.monotonic() - t_back, 2)
        threads = run_wave(args.jobs, args.second_wave)
        for t in threads:
            t.join()

        # Every job to the end, through nginx.
        state = {}
        for i, job_id in enumerate(ids):
            if not job_id:
                continue
            while True:
                status, hdrs, payload = with_retries(front, deadline, "GET", "/v1/jobs/" + job_id)
                if status != 200:
                    check(False, "job %d status answered %d" % (i, status))
                    break
                body = json.loads(payload)
                if body["status"] not in ("queued", "running") or time.monotonic() > deadline:
                    state[i] = body["status"]
                    break
                time.sleep(0.05)
        done_at = time.monotonic()
        bad = {i: s for i, s in state.items() if s != "succeeded"}
        check(not bad, "jobs not succeeded: %s" % list(bad.items())[:10])
        check(len(state) == total, "%d of %d jobs were followed" % (len(state), total))

        # Exactly once: one result write per job; the killed replica's job ran again elsewhere.
        runs_hist = {}
        writes_bad = []
        for i, job_id in enumerate(ids):
            if not job_id:
                continue
            writes, runs, by = redis.call("HMGET", "shadelab:job:" + job_id, "writes", "runs",
                                          "finished_by")
            if writes != b"1":
                writes_bad.append((i, writes))
            runs_hist[int(runs or 0)] = runs_hist.get(int(runs or 0), 0) + 1
        check(not writes_bad, "jobs whose result was not written exactly once: %s" % writes_bad[:10])
        if victim_job:
            runs, by, st = redis.call("HMGET", "shadelab:job:" + victim_job, "runs", "finished_by",
                                      "state")
            check(st == b"succeeded" and int(runs) >= 2 and by != victim.encode(),
                  "the killed replica's job: state %s runs %s finished by %s" % (st, runs, by))
            figures["killed_job_finished_by"] = by.decode() if by else None

        # Idempotency across replicas: the same key and body is the same job.
        status, hdrs, payload = with_retries(front, deadline, "POST", "/v1/jobs",
                                             {"kind": jobs[0][0], "request": jobs[0][1]},
                                             {"Idempotency-Key": "fleet-0"})
        check(status == 202 and json.loads(payload)["id"] == ids[0] and
              hdrs.get("idempotent-replayed") == "true", "replayed key gives the same job")

        # Bytes and ETag of every result equal to the synchronous answer; fetched through nginx
        # and directly from a replica that did not run it.
        sync_cache = {}
        other_replica_fetches = 0
        via_nginx_elsewhere = 0
        direct = {name: Client(port) for name, (_, port) in fleet.replicas.items()}
        for i, job_id in enumerate(ids):
            if not job_id:
                continue
            kind, request = jobs[i]
            status, hdrs, result = with_retries(front, deadline, "GET",
                                                "/v1/jobs/%s/result" % job_id)
            if not check(status == 200, "job %d result answered %d" % (i, status)):
                continue
            ran_by = hdrs.get("x-shadelab-ran-by")
            if hdrs.get("x-shadelab-replica") != ran_by:
                via_nginx_elsewhere += 1
            key = json.dumps([kind, request], sort_keys=True)
            if key not in sync_cache:
                s2, h2, sync = with_retries(front, deadline, "POST", "/v1/" + kind, request)
                check(s2 == 200, "sync %s answered %d" % (kind, s2))
                sync_cache[key] = (sync, h2.get("etag"))
            sync, etag = sync_cache[key]
            check(result == sync, "job %d (%s): result bytes differ from the sync answer" % (i, kind))
            check(hdrs.get("etag") == etag, "job %d: ETag %s vs sync %s" % (i, hdrs.get("etag"), etag))
            for name, client in direct.items():
                if name != ran_by:
                    s3, h3, again = client.request("GET", "/v1/jobs/%s/result" % job_id)
                    check(s3 == 200 and again == result and h3.get("x-shadelab-replica") == name,
                          "job %d fetched from %s: %d" % (i, name, s3))
                    other_replica_fetches += 1
                    break
        check(via_nginx_elsewhere > 0, "some results came through nginx from another replica")

        # /metrics and /readyz of each replica.
        for name, client in direct.items():
            s, _, text = client.request("GET", "/metrics")
            check(s == 200 and b"shadelab_redis_up 1" in text, "%s /metrics: redis up" % name)
            s, _, _ = client.request("GET", "/readyz")
            check(s == 200, "%s ready after the Redis restart" % name)
        reclaimed = 0
        for name, client in direct.items():
            _, _, text = client.request("GET", "/metrics")
            for line in text.decode().splitlines():
                if line.startswith('shadelab_redis_jobs_taken_total{how="reclaimed"}'):
                    reclaimed += int(float(line.split()[-1]))

        figures.update({
            "jobs": total, "replicas": 3, "replicas_killed": 1, "redis_restarts": 1,
            "runs_per_job": {str(k): v for k, v in sorted(runs_hist.items())},
            "reclaimed_by_survivors": reclaimed,
            "results_fetched_from_another_replica": other_replica_fetches,
            "results_through_nginx_from_another_replica": via_nginx_elsewhere,
            "all_jobs_done_s": round(done_at - t_burst, 2),
            "total_s": round(time.monotonic() - t0, 2),
        })
    finally:
        fleet.stop_all()
        for name in ("r1", "r3", "r4"):
            path = os.path.join(tmp, name + ".log")
            if FAILURES and os.path.exists(path):
                sys.stdout.write("--- %s stderr ---\n%s" % (name, open(path).read()[-2000:]))
        subprocess.run(["rm", "-rf", tmp])
    print("fleet figures:", json.dumps(figures, indent=1))
    if FAILURES:
        print("%d checks failed" % len(FAILURES))
        return 1
    print("fleet: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
