#!/usr/bin/env python3
"""A replica takes a job from the Redis stream only when the job's estimated memory fits its
memory budget (`--memory-budget`); one that does not fit is put back for a replica with room.

redis-server and two `shadelab serve` replicas on 127.0.0.1 ephemeral ports:

  1. "big" (default budget, one worker) runs a long job L (a maximal render), so it takes
     nothing else;
  2. a job J (a 1024 x 1024 render, estimated about 20 MB) is submitted through "big", and big
     is frozen (SIGSTOP), so however soon L would end, big cannot take J before step 4;
  3. "small" (a budget of 4 MiB) starts: it reads J from the stream, cannot admit it and puts it
     back (its requeue counter grows, it takes nothing, J stays queued with no run started);
  4. big is let go (SIGCONT) and L canceled: "big" takes J and runs it.

Checks each step from /metrics and the job's Redis hash. Every wait is on the event: a change of
a job's hash, told by a Redis keyspace notification (each put-back rewrites the job's stream
entry in its hash), after which the step's condition is asked again; bounded by a deadline
(--deadline, default 120 s). Uses the RESP client, notifications and process helpers of
fleet_test.py beside it.
"""

import argparse
import json
import os
import shutil
import signal
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fleet_test as ft  # noqa: E402

LONG = {"width": 4096, "height": 4096, "lights": [{"type": "point", "position": [5, 5, 5]}],
        "objects": [{"type": "sphere", "segments": 1400}]}
SMALL = {"width": 1024, "height": 1024, "lights": [{"type": "point", "position": [5, 5, 5]}],
         "objects": [{"type": "sphere", "segments": 64}]}


def start_replica(fleet, name, extra):
    return ft.Client(fleet.start_replica(name, extra))


def metric(client, line_start):
    status, _, payload = client.request("GET", "/metrics")
    if status != 200:
        return None
    for line in payload.decode().splitlines():
        if line.startswith(line_start + " "):
            return float(line.split()[-1])
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--shadelab", required=True)
    ap.add_argument("--deadline", type=float, default=120)
    args = ap.parse_args()
    deadline = time.monotonic() + args.deadline
    tmp = tempfile.mkdtemp(prefix="shadelab-budget-")
    fleet = ft.Fleet(args.shadelab, tmp, 2)
    try:
        fleet.start_redis()
        redis = ft.Redis(fleet.redis_port)
        watch = ft.Notifications(fleet.redis_port, ["__keyspace@0__:shadelab:job:*"])
        big = start_replica(fleet, "big", [])

        def submit(client, request):
            status, _, payload = client.request("POST", "/v1/jobs",
                                                {"kind": "render", "request": request})
            ft.check(status == 202, "submit answered %d: %s" % (status, payload[:200]))
            return json.loads(payload)["id"] if status == 202 else ""

        def field(job, name):
            return redis.call("HGET", "shadelab:job:" + job, name)

        long_id = submit(big, LONG)
        watch.until(deadline, lambda: field(long_id, "state") == b"running",
                    "the long job to run on big")
        small_id = submit(big, SMALL)
        # Big is frozen while it runs the long job (SIGSTOP, done once waitpid reports it), so
        # it takes the small job only once it is let go again, however soon the long job would
        # end: until then only small can take it.
        big_proc = fleet.replicas["big"][0]
        big_proc.send_signal(signal.SIGSTOP)
        os.waitpid(big_proc.pid, os.WUNTRACED)
        ft.check(field(long_id, "state") == b"running", "the long job runs on big when frozen")

        small = start_replica(fleet, "small", ["--memory-budget", "4MiB"])
        # The counter grows before the put-back's script runs, so it is up to date when the
        # script's change of the hash is told.
        watch.until(deadline,
                    lambda: (metric(small, "shadelab_redis_jobs_requeued_total") or 0) >= 2,
                    "small to put the job back twice")
        ft.check(metric(small, 'shadelab_redis_jobs_taken_total{how="new"}') == 0,
                 "small took no job")
        ft.check(field(small_id, "state") == b"queued", "the job is still queued")
        ft.check(field(small_id, "runs") == b"0", "no run of the job was started")
        big_proc.send_signal(signal.SIGCONT)
        # The cancel frees big's worker at once; a long job that ended meanwhile is a 409.
        status, _, _ = big.request("POST", "/v1/jobs/%s/cancel" % long_id)
        ft.check(status in (200, 409), "cancel of the long job answered %d" % status)
        watch.until(deadline, lambda: field(small_id, "state") in (b"succeeded", b"failed"),
                    "the job to succeed")
        ft.check(field(small_id, "state") == b"succeeded", "the job succeeded")
        ft.check(field(small_id, "finished_by") == b"big", "big ran it (%r)"
                 % field(small_id, "finished_by"))
        ft.check(field(small_id, "runs") == b"1", "it ran once")
        ft.check(metric(small, 'shadelab_redis_jobs_taken_total{how="new"}') == 0,
                 "small never took it")
        watch.close()
        redis.close()
    finally:
        for proc, _ in fleet.replicas.values():
            proc.send_signal(signal.SIGCONT)  # a frozen replica could not stop
        fleet.stop_all()
        shutil.rmtree(tmp, ignore_errors=True)
    if ft.FAILURES:
        print("%d failure(s)" % len(ft.FAILURES))
        return 1
    print("ok: a job past a replica's budget waited for a replica with room")
    return 0


if __name__ == "__main__":
    sys.exit(main())
