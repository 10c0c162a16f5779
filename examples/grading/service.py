"""The HTTP client of the shadelab service: JSON in and out, one keep-alive connection per
thread, a student's independent requests pipelined on it (HTTP/1.1, call_many), bounded
retries of 429/503 after their Retry-After. Standard library only."""

import email.utils
import http.client
import json
import socket
import sys
import threading
import time
import urllib.parse


class ServiceError(Exception):
    """The service cannot be used (unreachable, overloaded for too long, or misbehaving)."""


def retry_after_seconds(value, default, cap):
    """Seconds to wait from a Retry-After header (delta-seconds or an HTTP date), capped."""
    if value is None:
        return min(default, cap)
    value = value.strip()
    try:
        return max(0.0, min(float(int(value)), cap))
    except ValueError:
        pass
    try:
        when = email.utils.parsedate_to_datetime(value)
        return max(0.0, min(when.timestamp() - time.time(), cap))
    except (TypeError, ValueError, OverflowError):
        return min(default, cap)


class _Response:
    def __init__(self, status, headers, body):
        self.status = status
        self.headers = headers
        self.body = body

    def getheader(self, name):
        return self.headers.get(name.lower())

    @property
    def will_close(self):
        return self.headers.get("connection", "").lower() == "close"


class _PlainConnection:
    """HTTP/1.1 over one kept-alive TCP socket, the request in one write. Enough for the
    service's answers (Content-Length or chunked bodies); used for http:// URLs, because
    http.client parses every header with the email package and sends a request in two
    writes, which together cost more than the JSON work at thousands of requests a second."""

    MAX_HEADER = 64 * 1024

    def __init__(self, host, port, timeout):
        self.sock = socket.create_connection((host, port or 80), timeout=timeout)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.host = host if port in (None, 80) else f"{host}:{port}"
        self.buffer = b""

    def close(self):
        self.sock.close()

    def _fill(self):
        chunk = self.sock.recv(262144)
        if not chunk:
            raise http.client.RemoteDisconnected("the service closed the connection")
        self.buffer += chunk

    def _take(self, n):
        while len(self.buffer) < n:
            self._fill()
        out, self.buffer = self.buffer[:n], self.buffer[n:]
        return out

    def _line(self):
        while True:
            end = self.buffer.find(b"\r\n")
            if end >= 0:
                out, self.buffer = self.buffer[:end], self.buffer[end + 2:]
                return out
            if len(self.buffer) > self.MAX_HEADER:
                raise http.client.BadStatusLine("header too long")
            self._fill()

    pipelines = True

    def _encode(self, method, path, body, headers):
        lines = [f"{method} {path} HTTP/1.1", f"Host: {self.host}"]
        lines += [f"{k}: {v}" for k, v in headers.items()]
        if body is not None:
            lines.append(f"Content-Length: {len(body)}")
        return "\r\n".join(lines).encode("latin-1") + b"\r\n\r\n" + (body or b"")

    def request(self, method, path, body, headers):
        self.sock.sendall(self._encode(method, path, body, headers))
        return self._response(method)

    def request_many(self, requests):
        """HTTP/1.1 pipelining: every request in one write, then the answers in order. Yields
        each answer as it is read; an error ends the iteration with that exception."""
        self.sock.sendall(b"".join(self._encode(*r) for r in requests))
        for r in requests:
            yield self._response(r[0])

    def _response(self, method):
        status_line = self._line()
        parts = status_line.split(b" ", 2)
        if len(parts) < 2 or not parts[0].startswith(b"HTTP/1.") or not parts[1].isdigit():
            raise http.client.BadStatusLine(repr(status_line[:80]))
        found = {}
        while True:
            line = self._line()
            if not line:
                break
            name, _, value = line.partition(b":")
            found[name.strip().lower().decode("latin-1")] = value.strip().decode("latin-1")
        status = int(parts[1])
        if parts[0] == b"HTTP/1.0" and found.get("connection", "").lower() != "keep-alive":
            found["connection"] = "close"
        if method == "HEAD" or status in (204, 304) or 100 <= status < 200:
            data = b""
        elif found.get("transfer-encoding", "").lower() == "chunked":
            pieces = []
            while True:
                size = int(self._line().split(b";")[0], 16)
                if size == 0:
                    while self._line():
                        pass
                    break
                pieces.append(self._take(size))
                self._take(2)
            data = b"".join(pieces)
        elif "content-length" in found:
            data = self._take(int(found["content-length"]))
        else:  # the body runs to the end of the connection
            found["connection"] = "close"
            while True:
                try:
                    self._fill()
                except http.client.RemoteDisconnected:
                    break
            data, self.buffer = self.buffer, b""
        return _Response(status, found, data)


class _HTTPSConnection:
    """http.client for https:// URLs, behind the same small interface (no pipelining)."""

    pipelines = False

    def __init__(self, host, port, timeout):
        self.conn = http.client.HTTPSConnection(host, port, timeout=timeout)

    def close(self):
        self.conn.close()

    def request(self, method, path, body, headers):
        self.conn.request(method, path, body=body, headers=headers)
        response = self.conn.getresponse()
        headers = {k.lower(): v for k, v in response.getheaders()}
        return _Response(response.status, headers, response.read())


class Client:
    """A small JSON client for the shadelab API, safe to share between threads."""

    def __init__(self, url, retries=5, max_wait=30.0, timeout=120.0, log=None, sleep=time.sleep):
        parsed = urllib.parse.urlsplit(url.rstrip("/"))
        if parsed.scheme not in ("http", "https") or not parsed.hostname:
            raise ServiceError(f"{url!r} is not an http:// or https:// URL")
        self.url = url.rstrip("/")
        self._scheme = parsed.scheme
        self._host = parsed.hostname
        self._port = parsed.port
        self._base = parsed.path.rstrip("/")
        self.retries = retries
        self.max_wait = max_wait
        self.timeout = timeout
        self.log = log or (lambda message: print(message, file=sys.stderr))
        self.sleep = sleep
        self._local = threading.local()

    def _connection(self, fresh=False):
        conn = getattr(self._local, "conn", None)
        if conn is not None and fresh:
            conn.close()
            conn = None
        if conn is None:
            if self._scheme == "https":
                conn = _HTTPSConnection(self._host, self._port, self.timeout)
            else:
                conn = _PlainConnection(self._host, self._port, self.timeout)
            self._local.conn = conn
        return conn

    def close(self):
        conn = getattr(self._local, "conn", None)
        if conn is not None:
            conn.close()
            self._local.conn = None

    def call(self, method, path, body=None, headers=None):
        """Returns (status, parsed JSON body or None) for any answer the service gives, after
        retrying 503 and 429 answers. Raises ServiceError when the service cannot be reached."""
        data = None
        sent_headers = {"Accept": "application/json"}
        if body is not None:
            data = json.dumps(body, separators=(",", ":")).encode("utf-8")
            sent_headers["Content-Type"] = "application/json"
        sent_headers.update(headers or {})
        attempt = 0
        resets = 0
        while True:
            try:
                conn = self._connection(fresh=resets > 0)
                response = conn.request(method, self._base + path, data, sent_headers)
                status = response.status
                raw = response.body
                retry_after = response.getheader("Retry-After")
                if response.will_close:
                    self.close()
            except (ConnectionResetError, BrokenPipeError, http.client.RemoteDisconnected,
                    http.client.BadStatusLine) as error:
                # A kept-alive connection closed by the server, a restart, a proxy: once on a
                # fresh connection, then twice more after a short pause.
                self.close()
                if resets < 3:
                    resets += 1
                    if resets > 1:
                        self.sleep(0.5 * resets)
                    continue
                raise ServiceError(f"the connection to {self.url} was lost during "
                                   f"{method} {path}: {error}") from None
            except ConnectionRefusedError:
                self.close()
                raise ServiceError(
                    f"cannot reach the shadelab service at {self.url} (connection refused). "
                    f"Is it running? Start it with `shadelab serve --port 8080` and pass "
                    f"--url http://127.0.0.1:8080.") from None
            except (socket.timeout, TimeoutError):
                self.close()
                raise ServiceError(f"{method} {self.url}{path} got no answer within "
                                   f"{self.timeout:g} s") from None
            except OSError as error:
                self.close()
                raise ServiceError(f"cannot reach the shadelab service at {self.url} "
                                   f"({error})") from None
            if status in (429, 503):
                if attempt < self.retries:
                    attempt += 1
                    wait = retry_after_seconds(retry_after, default=2.0 ** attempt,
                                               cap=self.max_wait)
                    self.log(f"grade.py: {method} {path} answered {status}; retry "
                             f"{attempt}/{self.retries} in {wait:g} s")
                    self.sleep(wait)
                    continue
                raise ServiceError(
                    f"the service at {self.url} is overloaded: {method} {path} still "
                    f"answered {status} after {self.retries} retries. Try again later, "
                    f"or allow more with --retries.")
            return status, self._parse(raw, path, strict=200 <= status < 300)

    # Pipelined batches stay well inside the sockets' buffers, so that neither side can block
    # writing while the other is writing too.
    MAX_PIPELINED_BYTES = 256 * 1024

    def call_many(self, calls):
        """[(status, parsed JSON body or None)] of [(method, path, body)], in order: pipelined
        on this thread's kept-alive connection (HTTP/1.1) when it can be, else one by one. An
        answer the batch did not get (a connection closed, a 429 or 503) is asked again through
        call(), with its retries; the service's operations here have no side effects."""
        encoded = []
        for method, path, body in calls:
            data = None
            headers = {"Accept": "application/json"}
            if body is not None:
                data = json.dumps(body, separators=(",", ":")).encode("utf-8")
                headers["Content-Type"] = "application/json"
            encoded.append((method, self._base + path, data, headers))
        if len(calls) < 2 or sum(len(e[2] or b"") for e in encoded) > self.MAX_PIPELINED_BYTES:
            return [self.call(*c) for c in calls]
        answers = []
        try:
            conn = self._connection()
            if not conn.pipelines:
                return [self.call(*c) for c in calls]
            for response in conn.request_many(encoded):
                if response.status in (429, 503):
                    self.close()
                    break
                path = encoded[len(answers)][1]
                answers.append((response.status, self._parse(
                    response.body, path, strict=200 <= response.status < 300)))
                if response.will_close:
                    self.close()
                    break
        except (OSError, http.client.HTTPException):
            self.close()  # what is missing is asked again below, on a fresh connection
        return answers + [self.call(*c) for c in calls[len(answers):]]

    def _parse(self, raw, path, strict=True):
        try:
            return json.loads(raw.decode("utf-8")) if raw else None
        except (UnicodeDecodeError, json.JSONDecodeError):
            if strict:
                raise ServiceError(f"{self.url}{path} did not answer JSON") from None
            return None
