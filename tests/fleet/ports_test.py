#!/usr/bin/env python3
"""How the fleet tests start redis-server and nginx when a port is taken (fleet_test.py, "Ports"):
given first a port this test already listens on, each child says the port is in use, and
start_on_a_port starts it again on another port, where it answers; Redis restarted comes back
on the port it had; when every port tried is taken the start fails, naming each port, with no
child left running. And what ReservedPort promises: while held, its port cannot be bound by a
socket without SO_REUSEADDR and refuses connections, yet redis-server listens on it. And the
fleet test's retry of a 503 from the replica it cut from Redis (Outages).

Real redis-server and nginx, on loopback; under a second in all. Nothing sleeps: each start
waits on the child's log line (listening, or its port in use).
"""

import os
import shutil
import socket
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fleet_test as ft  # noqa: E402


class Taken:
    """A reservation of a port that another socket (held by the test) listens on."""

    def __init__(self, port):
        self.port = port

    def close(self):
        pass


class Candidates:
    """What start_on_a_port is given: first `taken` ports this test listens on, then real
    reservations; `given` is every port handed out, in order."""

    def __init__(self, taken):
        self.listeners = []
        for _ in range(taken):
            s = socket.socket()
            s.bind(("127.0.0.1", 0))
            s.listen(1)
            self.listeners.append(s)
        self.given = []

    def __call__(self):
        n = len(self.given)
        r = Taken(self.listeners[n].getsockname()[1]) if n < len(self.listeners) else ft.ReservedPort()
        self.given.append(r.port)
        return r

    def close(self):
        for s in self.listeners:
            s.close()


def refused(port):
    try:
        socket.create_connection(("127.0.0.1", port), timeout=5).close()
        return False
    except ConnectionRefusedError:
        return True


class PortsTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="shadelab-ports-")
        self.addCleanup(shutil.rmtree, self.tmp, ignore_errors=True)

    def fleet(self, candidates):
        fleet = ft.Fleet(None, self.tmp, 0, reserve=candidates)
        self.addCleanup(candidates.close)
        self.addCleanup(fleet.stop_all)
        return fleet

    def test_redis_takes_another_port_and_restarts_on_it(self):
        candidates = Candidates(1)
        fleet = self.fleet(candidates)
        fleet.start_redis()
        self.assertEqual(len(candidates.given), 2)
        self.assertEqual(fleet.redis_port, candidates.given[1])
        self.assertNotEqual(fleet.redis_port, candidates.given[0])
        redis = ft.Redis(fleet.redis_port)
        self.assertEqual(redis.call("SET", "k", "v"), "OK")
        redis.close()
        fleet.stop_redis()
        self.assertTrue(refused(fleet.redis_port))  # held, nothing listens
        fleet.start_redis()
        self.assertEqual(fleet.redis_port, candidates.given[1])
        redis = ft.Redis(fleet.redis_port)
        self.assertEqual(redis.call("GET", "k"), b"v")  # the same server, from its AOF
        redis.close()

    def test_nginx_takes_another_port(self):
        candidates = Candidates(1)
        fleet = self.fleet(candidates)
        upstream = socket.socket()  # a replica that refuses: nginx answers 502 itself
        upstream.bind(("127.0.0.1", 0))
        self.addCleanup(upstream.close)
        fleet.replicas["gone"] = (None, upstream.getsockname()[1])
        self.addCleanup(fleet.replicas.clear)  # no process of a replica to stop
        fleet.start_nginx()
        self.assertEqual(len(candidates.given), 2)
        self.assertEqual(fleet.nginx_port, candidates.given[1])
        client = ft.Client(fleet.nginx_port)
        status, headers, _ = client.request("GET", "/healthz")
        if client.conn:
            client.conn.close()
        self.assertEqual(status, 502)
        self.assertTrue(headers.get("server", "").startswith("nginx"), headers)

    def test_every_port_taken_is_a_clear_error(self):
        candidates = Candidates(5)
        fleet = self.fleet(candidates)
        with self.assertRaises(RuntimeError) as ctx:
            fleet.start_redis()
        message = str(ctx.exception)
        self.assertIn("redis-server found its port already in use 5 times", message)
        for port in candidates.given:
            self.assertIn("port %d: " % port, message)
        self.assertEqual(len(candidates.given), 5)
        self.assertIsNone(fleet.redis_proc)
        self.assertIsNone(fleet.redis_port)

    def test_a_reserved_port_is_kept_from_others_but_not_from_its_server(self):
        reservation = ft.ReservedPort()
        self.addCleanup(reservation.close)
        other = socket.socket()
        self.addCleanup(other.close)
        with self.assertRaises(OSError) as ctx:
            other.bind(("127.0.0.1", reservation.port))
        self.assertEqual(ctx.exception.errno, 98)  # EADDRINUSE
        self.assertTrue(refused(reservation.port))
        fleet = self.fleet(Candidates(0))
        fleet._run_redis(reservation.port)
        redis = ft.Redis(reservation.port)
        self.assertEqual(redis.call("PING"), "PONG")
        redis.close()


class OutagesTest(unittest.TestCase):
    """The fleet test's retry of a 503 from a replica it cut from Redis: only from that replica,
    once its `redis_up` line came after the cut, or once it is gone."""

    def replica(self):
        read, write = os.pipe()
        output = ft.Output(os.fdopen(read))
        writer = os.fdopen(write, "w")
        self.addCleanup(lambda: writer.closed or writer.close())
        return output, writer

    def test_a_503_is_retried_only_from_the_cut_replica_once_it_is_back(self):
        output, writer = self.replica()
        writer.write('{"event":"redis_up","replica":"r2","reconnects":0}\n')
        writer.flush()
        self.assertIsNotNone(output.wait(lambda l: ft.event_of(l) == "redis_up"))
        outages = ft.Outages()
        outages.begin("r2", output)  # the line above came before the cut: not the end of it
        deadline = ft.time.monotonic() + 60
        self.assertFalse(outages.wait_over({"x-shadelab-replica": "r1"}, deadline))
        self.assertFalse(outages.wait_over({}, deadline))
        writer.write('{"event":"redis_down","replica":"r2","error":"cut"}\n')
        writer.write('{"event":"redis_up","replica":"r2","reconnects":1}\n')
        writer.flush()
        self.assertTrue(outages.wait_over({"x-shadelab-replica": "r2"}, deadline))

    def test_a_replica_gone_ends_its_outage(self):
        output, writer = self.replica()
        outages = ft.Outages()
        outages.begin("r2", output)
        writer.close()  # the process died: its stdout ends
        self.assertTrue(outages.wait_over({"x-shadelab-replica": "r2"},
                                          ft.time.monotonic() + 60))


if __name__ == "__main__":
    unittest.main()
