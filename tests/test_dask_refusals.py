"""--dask at something that is not a Dask scheduler: one line, exit 2, nothing written, in time.

Every listener is real, on 127.0.0.1, started by the test; the CLI runs as a subprocess.
"""

from __future__ import annotations

import contextlib
import http.server
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from shapemotion import executors

pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "three-pose-post.toml"
# the CLI's own start (imports) on a loaded machine, on top of the connect timeout
MARGIN_S = 10.0
CLI = (sys.executable, "-m", "shapemotion")


def _compare(address: str, out: Path) -> tuple[subprocess.CompletedProcess, float]:
    t0 = time.monotonic()
    r = subprocess.run(
        [*CLI, "compare", str(SCENARIO), "--e", "0.5", "--out", str(out), "--dask", address],
        capture_output=True,
        text=True,
        timeout=120,
    )
    return r, time.monotonic() - t0


def _one_error_line(r: subprocess.CompletedProcess) -> str:
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("error: --dask: "), r.stderr
    assert "Traceback" not in r.stderr and "internal error" not in r.stderr
    return lines[0]


@contextlib.contextmanager
def _listener(on_accept):
    """A TCP listener on 127.0.0.1 that runs ``on_accept(conn)`` per connection."""
    server = socket.create_server(("127.0.0.1", 0))
    server.settimeout(0.2)
    stop = threading.Event()
    held = []

    def serve():
        while not stop.is_set():
            try:
                conn, _ = server.accept()
            except TimeoutError:
                continue
            held.append(conn)
            on_accept(conn)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        yield f"tcp://127.0.0.1:{server.getsockname()[1]}"
    finally:
        stop.set()
        thread.join(5)
        for conn in held:
            conn.close()
        server.close()


BANNER = b"SSH-2.0-OpenSSH_9.6p1 Ubuntu-3ubuntu13\r\n"


def test_a_banner_server_is_refused_with_its_banner(tmp_path):
    # its first 8 bytes read as a Dask length would ask for exabytes
    with _listener(lambda conn: conn.sendall(BANNER)) as address:
        r, elapsed = _compare(address, tmp_path / "out")
    line = _one_error_line(r)
    assert f"{address!r} is not a Dask scheduler" in line
    assert "SSH-2.0-OpenSSH_9.6p1" in line
    assert elapsed < executors.CONNECT_TIMEOUT_S + MARGIN_S
    assert not (tmp_path / "out").exists()


def test_a_silent_listener_is_refused_within_the_timeout(tmp_path):
    with _listener(lambda conn: None) as address:  # accepts, holds, never answers
        r, elapsed = _compare(address, tmp_path / "out")
    line = _one_error_line(r)
    assert f"{address!r} is not a Dask scheduler" in line
    assert f"sent nothing within {executors.CONNECT_TIMEOUT_S} s" in line
    assert executors.CONNECT_TIMEOUT_S - 0.5 <= elapsed < executors.CONNECT_TIMEOUT_S + MARGIN_S
    assert not (tmp_path / "out").exists()


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # no request log on the test's stderr
        pass


def test_an_http_server_is_refused_within_the_timeout(tmp_path):
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _Quiet)
    httpd.daemon_threads = True
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    address = f"tcp://127.0.0.1:{httpd.server_address[1]}"
    try:
        r, elapsed = _compare(address, tmp_path / "out")
    finally:
        httpd.shutdown()
        httpd.server_close()
    line = _one_error_line(r)
    assert f"{address!r} is not a Dask scheduler" in line  # HTTP waits for a request
    assert elapsed < executors.CONNECT_TIMEOUT_S + MARGIN_S
    assert not (tmp_path / "out").exists()


def _closed_port() -> int:
    with socket.create_server(("127.0.0.1", 0)) as s:
        return s.getsockname()[1]


def test_a_closed_port_is_refused_at_once(tmp_path):
    address = f"tcp://127.0.0.1:{_closed_port()}"
    r, elapsed = _compare(address, tmp_path / "out")
    line = _one_error_line(r)
    assert f"cannot connect to {address!r}" in line and "nothing listens there" in line
    assert elapsed < MARGIN_S  # a refusal needs no timeout
    assert not (tmp_path / "out").exists()


def test_an_impossible_port_is_refused_at_once(tmp_path):
    r, elapsed = _compare("tcp://127.0.0.1:99999", tmp_path / "out")
    line = _one_error_line(r)
    assert "not a usable scheduler address: 'tcp://127.0.0.1:99999'" in line
    assert "99999" in line.split(":", 3)[-1]
    assert elapsed < MARGIN_S
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("sent", "why"),
    [
        (b"", "closed it without a word"),
        (b"HTTP/1.1 400 Bad Request\r\n\r\n", "'HTTP/1.1 400 Bad Request'"),
        (bytes(range(7, 40)), "binary data"),
        # a Dask-like length but a frame count of 2**32: not Dask's framing
        ((24).to_bytes(8, "little") + (1 << 32).to_bytes(8, "little"), "frame count"),
    ],
)
def test_what_a_peer_sends_first_decides_and_is_named(sent, why):
    def answer(conn):
        conn.sendall(sent)
        conn.close()

    with _listener(answer) as address:
        t0 = time.monotonic()
        with pytest.raises(executors.InputError) as info:
            executors._connect(pytest.importorskip("distributed"), address)
    msg = str(info.value)
    assert msg.startswith(f"dask: {address!r} is not a Dask scheduler: ") and why in msg
    assert "\n" not in msg
    assert time.monotonic() - t0 < 2.0  # a closed or answering peer needs no timeout
