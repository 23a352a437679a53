"""Atomic output: every file is written to a temporary sibling, then renamed.

A crash or Ctrl-C therefore leaves either the old file or the new one, never half
of one. ``write_outputs`` renders everything in memory before the first rename.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["atomic_write", "write_outputs"]


def atomic_write(path, data: bytes | str) -> Path:
    """Write ``data`` to ``path`` atomically (same-directory temp file + os.replace)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        # mkstemp makes the file 0600; give it the mode a plain open() would.
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_outputs(outputs: dict) -> list[Path]:
    """Write ``{path: data}`` atomically, file by file, after all data exists."""
    return [atomic_write(p, d) for p, d in outputs.items()]


def check_out_dir(out, what: str = "--out") -> Path:
    """Refuse an output directory that is an existing file."""
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{what}: {path} exists and is not a directory")
    return path
