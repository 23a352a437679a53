"""Whether what listens at a TCP address greets as a Dask scheduler does.

A scheduler writes its handshake as soon as it accepts a connection, so its first bytes
are read on a raw socket, every read bounded by one deadline, before anything is sent:
a banner (an SSH server), an HTTP server or a silent listener is told apart without
feeding its bytes to Dask's own reader, which would take a banner's first 8 bytes for a
message length of exabytes, or wait on a silent peer past any timeout.
"""

from __future__ import annotations

import socket
import struct
import time

from shapemotion.errors import InputError

__all__ = ["greeting_fault"]


def _one_line(exc) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


#: A scheduler's first message (its handshake) is a few hundred bytes; a greeting
#: that announces more than this is not one, and is never read.
_MAX_GREETING = 1 << 20


def _recv_upto(sock, n: int, deadline: float) -> tuple[bytes, str]:
    """Up to ``n`` bytes, stopping at the deadline or when the peer closes.

    Returns the bytes and why reading stopped: ``"ok"``, ``"closed"`` or ``"timeout"``.
    """
    buf = bytearray()
    while len(buf) < n:
        left = deadline - time.monotonic()
        if left <= 0:
            return bytes(buf), "timeout"
        sock.settimeout(left)
        try:
            chunk = sock.recv(min(n - len(buf), 65536))
        except TimeoutError:
            return bytes(buf), "timeout"
        if not chunk:
            return bytes(buf), "closed"
        buf += chunk
    return bytes(buf), "ok"


def _quoted(data: bytes) -> str:
    r"""What a peer sent, for one line: its first line if it is text, else its first bytes.

    >>> _quoted(b"SSH-2.0-OpenSSH_9.6\r\nmore")
    "'SSH-2.0-OpenSSH_9.6'"
    >>> _quoted(bytes([0, 255, 7]))
    '3 bytes of binary data (00ff07)'
    """
    line = data.split(b"\n", 1)[0].rstrip(b"\r")
    text = line.decode("ascii", "replace")
    if line and text.isprintable():
        return repr(text if len(text) <= 60 else text[:57] + "...")
    return f"{len(data)} bytes of binary data ({data[:16].hex()}{'...' if len(data) > 16 else ''})"


def _framing_fault(head: bytes) -> str | None:
    """Why 16 bytes cannot begin a Dask message over TCP, or None when they can.

    Dask's TCP framing (``distributed.comm.tcp``): a little-endian uint64 with the
    byte count that follows, then the frame count and each frame's length, uint64s.
    """
    total, n_frames = struct.unpack("<QQ", head)
    if not 1 <= n_frames <= 64:
        return f"a frame count of {n_frames}"
    if not 8 + 8 * n_frames <= total <= _MAX_GREETING:
        return f"a message length of {total} bytes"
    return None


def greeting_fault(
    address: str, host: str, port: int, deadline: float, timeout_s: float
) -> str | None:
    """None when what listens at ``host:port`` greets as a Dask scheduler does, else why not.

    A scheduler writes its handshake as soon as it accepts a connection, so the
    greeting is read before anything is sent, every read bounded by the deadline:
    a banner or an HTTP server is told apart without feeding its bytes to Dask's
    reader (which would take a banner's first 8 bytes for a length of exabytes).
    """
    try:
        sock = socket.create_connection((host, port), timeout=max(deadline - time.monotonic(), 0))
    except ConnectionRefusedError:
        raise InputError(
            f"dask: cannot connect to {address!r} within {timeout_s} s: "
            "nothing listens there (connection refused)"
        ) from None
    except TimeoutError:
        raise InputError(
            f"dask: cannot connect to {address!r} within {timeout_s} s: nothing answered"
        ) from None
    except OSError as exc:
        raise InputError(
            f"dask: cannot connect to {address!r} within {timeout_s} s: {_one_line(exc)}"
        ) from None
    with sock:
        head, why = _recv_upto(sock, 16, deadline)
        if not head:
            if why == "closed":
                return "it accepted the connection and closed it without a word"
            return (
                f"it accepted the connection but sent nothing within {timeout_s} s "
                "(a Dask scheduler greets at once)"
            )
        fault = _framing_fault(head) if len(head) == 16 else "a message cut short"
        if fault is None:
            total = struct.unpack("<Q", head[:8])[0]
            rest, why = _recv_upto(sock, total - 8, deadline)
            if len(rest) == total - 8:
                return None
            fault = "a message cut short"
        more, _ = _recv_upto(sock, 64, min(deadline, time.monotonic() + 0.2))
        return f"it answered {_quoted(head + more)}, not Dask's framing ({fault})"
