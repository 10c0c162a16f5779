#!/usr/bin/env python3
"""The loopback fleet: redis-server, nginx and three `shadelab serve` replicas, for real.

Everything listens on 127.0.0.1 ephemeral ports (the replicas on port 0, reporting theirs;
Redis and nginx on ports the test holds for them, another one taken when a port is in use: see
"Ports" below), with its configuration generated into a temporary folder that is removed at
the end. The test

  1. submits a burst of mixed jobs (render, fill, transform, check, compare) through nginx, each
     with an Idempotency-Key (a client retries 502/504 and lost connections with the same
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

Nothing here sleeps to wait for something to happen: each wait is on the event itself. Redis is
ready when its log on stdout says "Ready to accept connections", nginx when its log on stderr
says it started its worker (at start and after a reload), a replica when its event lines on
stdout say `listening`, `redis_down` and `redis_up`; the job running on the victim and the jobs
finishing are seen through Redis keyspace notifications (`notify-keyspace-events`) on a
subscribed connection. Every wait is bounded by the deadline.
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


# ---- Ports ----------------------------------------------------------------------------------
#
# The replicas listen on port 0 and print the port they got (their `listening` event line), so
# nothing can take it from them. redis-server and nginx cannot report a port-0 bind: they are
# given a port, held by the test as a ReservedPort, and started by start_on_a_port, which takes
# another port when the child says its port was already in use.

class PortInUse(Exception):
    """A child could not listen: it said its port was already in use."""


class ReservedPort:
    """A loopback port held for a child server as long as the test needs it, across restarts of
    the child: a socket bound to port 0 with SO_REUSEADDR that never listens. While it is held
    the kernel gives the port to no other bind to port 0 and to no outgoing connection (the
    usual ways a port picked and released is taken before the child binds it), yet a server that
    sets SO_REUSEADDR too, as redis-server and nginx do, can bind it and listen. Only a process
    that asks for this very port could still take it, and start_on_a_port copes with that."""

    def __init__(self):
        self.sock = socket.socket()
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]

    def close(self):
        self.sock.close()


def start_on_a_port(start, what, reserve=ReservedPort, attempts=5):
    """Calls start(port) with the port of a new reservation (reserve()) until it returns rather
    than raising PortInUse, at most `attempts` times; returns the reservation, held. start must
    wait on the child's own word: listening, or its port in use (then it has stopped it)."""
    failures = []
    for _ in range(attempts):
        reservation = reserve()
        try:
            start(reservation.port)
            return reservation
        except PortInUse as e:
            reservation.close()
            failures.append("port %d: %s" % (reservation.port, e))
    raise RuntimeError("%s found its port already in use %d times:\n%s"
                       % (what, attempts, "\n".join(failures)))


def connections_to(pid, port):
    """The local ports of the process's established TCP connections to `port` on 127.0.0.1
    (from /proc). One the server has closed already (CLOSE_WAIT: the process has not noticed
    yet) is left out: the server knows it no more, and no command can come through it."""
    inodes = set()
    for fd in os.listdir("/proc/%d/fd" % pid):
        try:
            link = os.readlink("/proc/%d/fd/%s" % (pid, fd))
        except OSError:
            continue
        if link.startswith("socket:["):
            inodes.add(link[len("socket:["):-1])
    ports = []
    with open("/proc/net/tcp") as table:
        for row in table.read().splitlines()[1:]:
            f = row.split()
            if f[9] in inodes and int(f[2].split(":")[1], 16) == port and f[3] == "01":
                ports.append(int(f[1].split(":")[1], 16))
    return ports


def remaining(deadline):
    return max(0.0, deadline - time.monotonic())


class Output:
    """The lines of a child's stdout or stderr, read by a thread of its own (a pipe nobody
    drains would stall the child once full), and a wait for a line to come."""

    def __init__(self, stream):
        self.lines = []
        self.cond = threading.Condition()
        self.closed = False
        self.thread = threading.Thread(target=self._read, args=(stream,), daemon=True)
        self.thread.start()

    def _read(self, stream):
        for line in stream:
            with self.cond:
                self.lines.append(line.rstrip("\n"))
                self.cond.notify_all()
        stream.close()
        with self.cond:
            self.closed = True
            self.cond.notify_all()

    def mark(self):
        """Where the next line will be (for wait's `since`)."""
        with self.cond:
            return len(self.lines)

    def wait(self, match, since=0, timeout=20.0):
        """The first line from number `since` on for which match(line) is true; None when the
        stream ended or `timeout` seconds passed before one came."""
        end = time.monotonic() + timeout
        i = since
        with self.cond:
            while True:
                while i < len(self.lines):
                    if match(self.lines[i]):
                        return self.lines[i]
                    i += 1
                if self.closed or remaining(end) == 0:
                    return None
                self.cond.wait(remaining(end))

    def tail(self, n=20):
        with self.cond:
            return "\n".join(self.lines[-n:])


def event_of(line):
    """The `event` of a replica's JSON line on stdout ('' for another line)."""
    try:
        return json.loads(line).get("event", "")
    except (ValueError, AttributeError):
        return ""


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

    def send(self, *args):
        """Sends one command without reading its reply."""
        if self.sock is None:
            self._connect()
        out = b"*%d\r\n" % len(args)
        for a in args:
            a = a if isinstance(a, bytes) else str(a).encode()
            out += b"$%d\r\n%s\r\n" % (len(a), a)
        try:
            self.sock.sendall(out)
        except (OSError, ConnectionError):
            self.sock = None
            raise

    def call(self, *args):
        self.send(*args)
        try:
            return self._reply()
        except (OSError, ConnectionError):
            self.sock = None
            raise

    def close(self):
        if self.sock:
            self.sock.close()
            self.sock = None


class Notifications:
    """Keyspace notifications (the test's Redis has `notify-keyspace-events Khz`: changes of
    hashes and sorted sets), and the test's own wake-up channel, on a connection of their own in
    subscribe mode. Subscribed before the caller's first look, so nothing that happens after that
    look is missed: look, then wait for the next change, then look again."""

    WAKE = "shadelab-fleet-test:wake"

    def __init__(self, port, patterns):
        self.redis = Redis(port)
        self.redis.send("PSUBSCRIBE", *patterns)
        for _ in patterns:
            self.redis._reply()

    def next(self, deadline):
        """The key (or channel) of the next notification, once it comes; None past `deadline`."""
        self.redis.sock.settimeout(max(0.001, remaining(deadline)))
        try:
            kind, _, channel, _ = self.redis._reply()
        except socket.timeout:
            return None
        assert kind == b"pmessage", kind
        channel = channel.decode()
        return channel.split(":", 1)[1] if channel.startswith("__keyspace@") else channel

    def until(self, deadline, probe, what):
        """Asks `probe` now and after each notification until it is true; False (and a failed
        check) when the deadline passes first."""
        while not probe():
            if self.next(deadline) is None:
                check(False, "timed out waiting for: " + what)
                return False
        return True

    def close(self):
        self.redis.close()

    @staticmethod
    def wake(port):
        """Wakes every subscriber of WAKE (for a change that Redis does not see)."""
        r = Redis(port)
        r.call("PUBLISH", Notifications.WAKE, "1")
        r.close()


# ---- Processes ------------------------------------------------------------------------------

class Fleet:
    def __init__(self, exe, tmp, replicas, reserve=ReservedPort):
        self.exe, self.tmp = exe, tmp
        self.reserve = reserve  # where start_on_a_port takes the ports of Redis and nginx
        self.reservations = []
        self.redis_port = None  # known once Redis listens (the same after a restart)
        self.nginx_port = None
        self.replica_count = replicas
        self.redis_proc = None
        self.redis_out = None
        self.nginx_proc = None
        self.nginx_err = None
        self.replicas = {}   # name -> (proc, port)
        self.outputs = {}    # name -> Output of the replica's stdout (its event lines)
        self.logs = []

    def start_redis(self):
        """Starts redis-server on its append-only file and returns once it accepts commands.
        The first start takes a port (start_on_a_port); a restart listens on the same one, held
        by the test meanwhile so that nothing else is given it."""
        if self.redis_port is None:
            reservation = start_on_a_port(self._run_redis, "redis-server", self.reserve)
            self.reservations.append(reservation)
            self.redis_port = reservation.port
        else:
            try:
                self._run_redis(self.redis_port)
            except PortInUse as e:
                raise RuntimeError("redis-server could not listen again on its port %d, held by "
                                   "the test but asked for by another process: %s"
                                   % (self.redis_port, e)) from None

    def _run_redis(self, port):
        """redis-server on `port`, once its log (on stdout, `logfile ""`) says it accepts
        connections (after the AOF is loaded); PortInUse (it has exited) when it says the port
        is in use."""
        conf = os.path.join(self.tmp, "redis.conf")
        with open(conf, "w") as f:
            f.write("bind 127.0.0.1\nport %d\ndir %s\nappendonly yes\nappendfsync always\n"
                    "save \"\"\ndaemonize no\nprotected-mode yes\nlogfile \"\"\n"
                    "notify-keyspace-events Khz\n" % (port, self.tmp))
        self.redis_proc = subprocess.Popen(["redis-server", conf], stdout=subprocess.PIPE,
                                           stderr=subprocess.STDOUT, text=True)
        self.redis_out = Output(self.redis_proc.stdout)
        line = self.redis_out.wait(lambda l: "Ready to accept connections" in l
                                   or "Address already in use" in l)
        if line is not None and "Address already in use" in line:
            self.redis_proc.wait(timeout=20)  # it aborts by itself
            self.redis_proc = None
            raise PortInUse(line)
        if line is None:
            raise RuntimeError("redis-server did not start:\n" + self.redis_out.tail())

    def stop_redis(self):
        self.redis_proc.send_signal(signal.SIGTERM)
        self.redis_proc.wait(timeout=20)

    def start_replica(self, name, extra=("--redis-visibility-timeout", "2")):
        """Starts a replica and returns its port once it listens and reaches Redis (its event
        lines `listening` and `redis_up`)."""
        log = open(os.path.join(self.tmp, name + ".log"), "w")
        self.logs.append(log)
        proc = subprocess.Popen(
            [self.exe, "serve", "--host", "127.0.0.1", "--port", "0",
             "--redis", "redis://127.0.0.1:%d" % self.redis_port,
             "--replica-id", name, "--workers", "1", "--io-threads", "1",
             "--no-access-log"] + list(extra),
            stdout=subprocess.PIPE, stderr=log, text=True)
        out = Output(proc.stdout)
        self.outputs[name] = out
        line = out.wait(lambda l: event_of(l) != "")
        if line is None or event_of(line) != "listening":
            raise RuntimeError("%s did not start: %s" % (name, out.tail()))
        port = json.loads(line)["port"]
        if out.wait(lambda l: event_of(l) == "redis_up") is None:
            raise RuntimeError("%s did not reach Redis: %s" % (name, out.tail()))
        self.replicas[name] = (proc, port)
        return port

    def write_nginx(self):
        servers = "".join("        server 127.0.0.1:%d max_fails=1 fail_timeout=2s;\n" % port
                          for _, port in self.replicas.values())
        user = "user root;\n" if os.geteuid() == 0 else ""
        with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "nginx.conf.in")) as f:
            conf = f.read()
        conf = (conf.replace("@USER@", user).replace("@TMP@", self.tmp)
                .replace("@PORT@", str(self.nginx_port)).replace("@SERVERS@", servers))
        path = os.path.join(self.tmp, "nginx.conf")
        with open(path, "w") as f:
            f.write(conf)
        return path

    def _nginx_started_workers(self, since, what):
        # The master logs "start worker process PID" (notice) once the listening socket of the
        # configuration is open and a worker is forked for it: at start and after a reload.
        line = self.nginx_err.wait(lambda l: "start worker process " in l or "[emerg]" in l,
                                   since)
        if line is not None and "[emerg]" in line and "Address already in use" in line:
            raise PortInUse(line)
        if line is None or "[emerg]" in line:
            raise RuntimeError("nginx did not %s:\n%s" % (what, self.nginx_err.tail()))

    def start_nginx(self):
        """Starts nginx in front of the replicas started so far (their ports known from their
        `listening` lines) on a port of its own (start_on_a_port)."""
        self.reservations.append(start_on_a_port(self._run_nginx, "nginx", self.reserve))

    def _run_nginx(self, port):
        self.nginx_port = port
        path = self.write_nginx()
        # -e stderr: the log before the configuration is read goes there too (not /var/log).
        self.nginx_proc = subprocess.Popen(["nginx", "-e", "stderr", "-p", self.tmp, "-c", path],
                                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                           text=True)
        self.nginx_err = Output(self.nginx_proc.stderr)
        try:
            self._nginx_started_workers(0, "start")
        except PortInUse:
            # nginx would try the bind four times more, half a second apart: stopped at once
            # (it has no worker yet).
            self.nginx_proc.kill()
            self.nginx_proc.wait()
            self.nginx_proc = self.nginx_port = None
            raise

    def reload_nginx(self):
        """Points nginx at the current replicas; returns once a worker runs the new
        configuration."""
        self.write_nginx()
        since = self.nginx_err.mark()
        self.nginx_proc.send_signal(signal.SIGHUP)
        self._nginx_started_workers(since, "reload")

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
        for reservation in self.reservations:
            reservation.close()
        self.reservations = []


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


RETRYABLE = {0, 502, 504}
RETRIES = {}  # status -> retries made (a figure)
RETRIES_LOCK = threading.Lock()


class Outages:
    """Replicas the test cut from Redis and let go again (a freeze of the victim undone after its
    connections were cut, below): until one is back on Redis, its next `redis_up` line, its job
    routes answer 503 with Retry-After, as documented for a replica without Redis."""

    def __init__(self):
        self.lock = threading.Lock()
        self.cut = {}  # replica name -> (its Output, the mark after which redis_up ends it)

    def begin(self, name, output):
        with self.lock:
            self.cut[name] = (output, output.mark())

    def wait_over(self, hdrs, deadline):
        """True once the replica that answered (X-Shadelab-Replica), if it is one the test cut,
        is back on Redis or gone (killed: nginx sends the next try elsewhere); False at once for
        any other replica, and past 10 s (the longest reconnect backoff is 5 s)."""
        with self.lock:
            entry = self.cut.get(hdrs.get("x-shadelab-replica"))
        if entry is None:
            return False
        output, since = entry
        return output.wait(lambda l: event_of(l) == "redis_up", since,
                           min(10.0, remaining(deadline))) is not None or output.closed


OUTAGES = Outages()


def with_retries(client, deadline, method, path, body=None, headers=None, attempts=5):
    """Retries what a client should retry at once, `attempts` tries in all and none past
    `deadline`: a lost connection, 502 and 504 (nginx has marked the replica that failed, and
    sends the next try to another). A 503 is answered to the caller, whose check fails on it:
    the test stays under every limit that answers 503 (8 clients against a queue depth of 64 and
    a memory budget of 896 MiB, no job submitted while Redis is away), so none is expected;
    except from a replica the test itself cut from Redis (OUTAGES), retried once it is back."""
    for attempt in range(attempts):
        status, hdrs, payload = client.request(method, path, body, headers)
        if attempt + 1 == attempts or time.monotonic() > deadline:
            return status, hdrs, payload
        if status not in RETRYABLE and not (status == 503 and OUTAGES.wait_over(hdrs, deadline)):
            return status, hdrs, payload
        with RETRIES_LOCK:
            RETRIES[status] = RETRIES.get(status, 0) + 1
    return status, hdrs, payload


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
        progress = threading.Condition()   # guards ids and the counts below
        submitted = [0]
        submitters_done = [0]

        def wake():
            try:
                Notifications.wake(fleet.redis_port)
            except (OSError, ConnectionError):
                pass  # nobody waits on it while Redis is away

        def submit_range(indices):
            client = Client(fleet.nginx_port)
            for i in indices:
                kind, request = jobs[i]
                status, hdrs, payload = with_retries(
                    client, deadline, "POST", "/v1/jobs", {"kind": kind, "request": request},
                    {"Idempotency-Key": "fleet-%d" % i})
                ok = check(status == 202, "job %d: submit answered %d %s" % (i, status, payload[:200]))
                with progress:
                    if ok:
                        ids[i] = json.loads(payload)["id"]
                    submitted[0] += 1
                    progress.notify_all()
                if ok and heavy(i):
                    # The victim search looks at a heavy job when Redis tells that its hash
                    # changed; one that started before its id was known here is looked at now.
                    wake()
            with progress:
                submitters_done[0] += 1
            wake()

        def run_wave(first, count):
            with progress:
                submitters_done[0] = 0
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
        victim_proc = fleet.replicas[victim][0]
        victim_job = None

        freezes_undone = {"before_the_cut": 0, "after_the_cut": 0}  # a figure

        def runs_on_victim(job_id):
            fields = redis.call("HMGET", "shadelab:job:" + job_id, "state", "worker")
            return fields[0] == b"running" and fields[1] == victim.encode()

        def frozen_running(job_id):
            """True when the victim runs job_id and still does once frozen (SIGSTOP)."""
            if not runs_on_victim(job_id):
                return False
            # Frozen before the second look: a stopped replica writes nothing more, so a job
            # still running on it now dies with it. The signal only asks: the stop is done when
            # waitpid reports it (every thread stopped). What it wrote before may still wait in
            # Redis's socket (a finish with its result takes several reads): its connections
            # are closed from Redis's side, which drops a command not run yet. Then the look
            # sees every change the victim will ever make.
            victim_proc.send_signal(signal.SIGSTOP)
            os.waitpid(victim_proc.pid, os.WUNTRACED)
            # A job that ended between the first look and the stop is seen now, before the
            # connections are cut: the victim goes on with them intact. Cut and let go, it would
            # answer 503 to the submissions nginx sends it until it is back on Redis.
            if not runs_on_victim(job_id):
                freezes_undone["before_the_cut"] += 1
                victim_proc.send_signal(signal.SIGCONT)
                return False
            cut = True
            for port in connections_to(victim_proc.pid, fleet.redis_port):
                try:
                    redis.call("CLIENT", "KILL", "127.0.0.1:%d" % port)
                except RuntimeError:
                    cut = False  # not accepted by Redis yet: its commands may still run
            if cut and runs_on_victim(job_id):
                return True
            # Let go without (some of) its connections, it answers 503 to job routes until it
            # is back on Redis: with_retries makes those submissions again once it is.
            freezes_undone["after_the_cut"] += 1
            OUTAGES.begin(victim, fleet.outputs[victim])
            victim_proc.send_signal(signal.SIGCONT)
            return False

        # Mid-burst: once 40 % of the wave is in, a heavy job running on the victim. Looked at
        # when Redis tells that the job's hash changed (it starts: state running, the worker),
        # and all of them when a submitter learns a heavy job's id or ends.
        with progress:
            progress.wait_for(lambda: submitted[0] >= args.jobs * 0.4, remaining(deadline))
        watch = Notifications(fleet.redis_port,
                              ["__keyspace@0__:shadelab:job:*", Notifications.WAKE])
        key = Notifications.WAKE  # first a look at every heavy job known so far
        while victim_job is None and key is not None:
            with progress:
                known = {x for i, x in enumerate(ids[: args.jobs]) if x and heavy(i)}
                all_in = submitters_done[0] == args.clients
            if key == Notifications.WAKE:
                victim_job = next((x for x in sorted(known) if frozen_running(x)), None)
                if victim_job is None and all_in and not any(
                        redis.call("HGET", "shadelab:job:" + x, "state") in (b"queued", b"running")
                        for x in known):
                    break  # every heavy job finished without one running on the victim
            elif key.startswith("shadelab:job:") and key[len("shadelab:job:"):] in known:
                if frozen_running(key[len("shadelab:job:"):]):
                    victim_job = key[len("shadelab:job:"):]
            if victim_job is None:
                key = watch.next(deadline)
        watch.close()
        check(victim_job is not None, "found a job running on %s to kill it under" % victim)
        victim_proc.send_signal(signal.SIGKILL)
        victim_proc.wait()
        if victim_job:
            fields = redis.call("HMGET", "shadelab:job:" + victim_job, "state", "worker")
            check(fields == [b"running", victim.encode()],
                  "the victim's job was still running on it when it died: %s" % fields)
        killed_at = submitted[0]
        figures["killed_after_submissions"] = killed_at
        figures["victim_freezes_undone"] = freezes_undone
        # Its replacement (a new pod, a new name), and nginx told about it.
        del fleet.replicas[victim]
        fleet.start_replica("r4")
        fleet.reload_nginx()
        for t in threads:
            t.join()
        figures["wave1_submit_s"] = round(time.monotonic() - t_burst, 2)

        def told_by_every_replica(event, marks, timeout):
            """Waits for each replica's `event` line after its mark in `marks`."""
            end = time.monotonic() + timeout
            for name in sorted(fleet.replicas):
                line = fleet.outputs[name].wait(lambda l: event_of(l) == event, marks[name],
                                                min(remaining(end), remaining(deadline)))
                check(line is not None, "%s printed %s" % (name, event))

        # Redis restarted on its append-only file, with jobs still unfinished.
        unfinished = 0
        for job_id in ids[: args.jobs]:
            if job_id and redis.call("HGET", "shadelab:job:" + job_id, "state") in (b"queued", b"running"):
                unfinished += 1
        figures["unfinished_at_redis_restart"] = unfinished
        redis.close()
        marks = {name: out.mark() for name, out in fleet.outputs.items()}
        fleet.stop_redis()
        t_lost = time.monotonic()
        # Without Redis a replica is not ready and job routes are 503 problems, at once.
        told_by_every_replica("redis_down", marks, 10)
        figures["redis_down_told_s"] = round(time.monotonic() - t_lost, 2)
        name, (_, port) = sorted(fleet.replicas.items())[0]
        probe = Client(port)
        s_ready, h_ready, _ = probe.request("GET", "/readyz")
        check(s_ready == 503 and "retry-after" in h_ready, "%s /readyz without Redis: %d" % (name, s_ready))
        t_req = time.monotonic()
        s_job, h_job, b_job = probe.request("POST", "/v1/jobs", {"kind": "transform",
                                                                 "request": transform_request(1)})
        figures["job_route_without_redis_ms"] = round(1000 * (time.monotonic() - t_req), 1)
        check(s_job == 503 and h_job.get("content-type") == "application/problem+json"
              and "retry-after" in h_job, "POST /v1/jobs without Redis: %d %s" % (s_job, b_job[:200]))
        s_sync, _, _ = probe.request("POST", "/v1/transform", transform_request(1))
        check(s_sync == 200, "sync route without Redis: %d" % s_sync)
        marks = {name: out.mark() for name, out in fleet.outputs.items()}
        fleet.start_redis()
        t_back = time.monotonic()
        # The replicas reconnect with backoff (100 ms doubling to 5 s).
        told_by_every_replica("redis_up", marks, 20)
        figures["ready_again_after_redis_s"] = round(time.monotonic() - t_back, 2)
        for name, (_, port) in sorted(fleet.replicas.items()):
            s_ready, _, _ = Client(port).request("GET", "/readyz")
            check(s_ready == 200, "%s ready again after Redis came back: %d" % (name, s_ready))
        threads = run_wave(args.jobs, args.second_wave)
        for t in threads:
            t.join()

        # Every job to its end. The finish script adds the job to the sorted set `finished`
        # (a notification); after each, the jobs not in it yet are asked for again.
        watch = Notifications(fleet.redis_port, ["__keyspace@0__:shadelab:finished"])
        pending = [x for x in ids if x]

        def all_finished():
            if pending:
                scores = redis.call("ZMSCORE", "shadelab:finished", *pending)
                pending[:] = [x for x, score in zip(pending, scores) if score is None]
            return not pending

        watch.until(deadline, all_finished, "every job to finish")
        watch.close()
        check(not pending, "%d jobs unfinished at the deadline: %s" % (len(pending), pending[:5]))
        done_at = time.monotonic()
        # Their state, through nginx, once each.
        state = {}
        for i, job_id in enumerate(ids):
            if not job_id:
                continue
            status, _, payload = with_retries(front, deadline, "GET", "/v1/jobs/" + job_id)
            if check(status == 200, "job %d status answered %d" % (i, status)):
                state[i] = json.loads(payload)["status"]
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
            "retries_by_status": {str(k): v for k, v in sorted(RETRIES.items())},
            "total_s": round(time.monotonic() - t0, 2),
        })
    finally:
        fleet.stop_all()
        for name in ("r1", "r2", "r3", "r4"):
            path = os.path.join(tmp, name + ".log")
            if FAILURES and os.path.exists(path):
                sys.stdout.write("--- %s stderr ---\n%s" % (name, open(path).read()[-2000:]))
                if name in fleet.outputs:
                    sys.stdout.write("--- %s stdout ---\n%s\n" % (name, fleet.outputs[name].tail()))
        for name, out in (("redis", fleet.redis_out), ("nginx", fleet.nginx_err)):
            if FAILURES and out is not None:
                sys.stdout.write("--- %s log ---\n%s\n" % (name, out.tail()))
        subprocess.run(["rm", "-rf", tmp])
    print("fleet figures:", json.dumps(figures, indent=1))
    if FAILURES:
        print("%d checks failed" % len(FAILURES))
        return 1
    print("fleet: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
