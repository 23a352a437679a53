"""Atomic output: every file is written to a temporary sibling, then renamed.

A crash or Ctrl-C therefore leaves either the old file or the new one, never half
of one. ``write_outputs`` renders everything in memory before the first rename.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["atomic_write", "check_out_dir", "check_out_file", "write_outputs"]


def atomic_write(path, data: bytes | str) -> Path:
    """Write ``data`` to ``path`` atomically (same-directory temp file + os.replace)."""
    path = Path(path)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OSError(f"cannot write {path}: {exc.strerror or exc}") from exc
    try:
        # mkstemp makes the file 0600; give it the mode a plain open() would.
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise OSError(f"cannot write {path}: {exc.strerror or exc}") from exc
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


def _writable_ancestor(path: Path, what: str) -> None:
    """The nearest existing ancestor must be a directory we can write into."""
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise ValueError(f"{what}: {parent} is not a directory, so {path} cannot be "
                                 "made")
            if not os.access(parent, os.W_OK | os.X_OK):
                raise ValueError(f"{what}: cannot write into {parent}")
            return


def check_out_dir(out, what: str = "--out") -> Path:
    """Refuse, before any work, an output directory that cannot be made or written."""
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{what}: {path} exists and is not a directory")
    if path.is_dir():
        if not os.access(path, os.W_OK | os.X_OK):
            raise ValueError(f"{what}: cannot write into {path}")
    else:
        _writable_ancestor(path, what)
    return path


def check_out_file(out, what: str = "-o") -> Path:
    """Refuse, before any work, an output file that is a directory or cannot be written."""
    path = Path(out)
    if path.is_dir():
        raise ValueError(f"{what}: {path} is a directory")
    _writable_ancestor(path.absolute(), what)
    return path
