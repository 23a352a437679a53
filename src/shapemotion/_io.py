"""Output sets written all or nothing.

Every command renders all of its outputs in memory first and then calls
:func:`write_outputs` once. The files are written into a staging folder beside their
targets (same file system, so the final step is a rename), checked, and only then
published: each old file is moved aside, the new one renamed into place, and the old
ones deleted at the end. If any step fails, what was published is undone and the old
files are put back, so either the whole new set is there or the old set is untouched.
The publishing renames take microseconds; only a power cut or SIGKILL inside them can
leave a mixed set (a rename is atomic, a set of renames is not).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

from shapemotion.errors import OutputError

__all__ = ["atomic_write", "check_out_dir", "check_out_file", "write_outputs"]

_STAGING_PREFIX = ".shapemotion-staging-"


def atomic_write(path, data: bytes | str) -> Path:
    """Write one file all or nothing: ``write_outputs({path: data})``."""
    return write_outputs({path: data})[0]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _why(exc: OSError) -> str:
    return exc.strerror or str(exc)


def _stage(folder: Path, items: list[tuple[Path, bytes]], mode: int) -> Path:
    """Write ``items`` into a new staging folder inside ``folder``; return it."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=_STAGING_PREFIX, dir=folder))
    except OSError as exc:
        raise OutputError(f"cannot write {items[0][0]}: {_why(exc)}") from exc
    for target, raw in items:
        if raw is None:
            continue  # a file the set removes: nothing to stage
        tmp = staging / target.name
        try:
            with open(tmp, "wb") as fh:
                fh.write(raw)
                fh.flush()
                os.fsync(fh.fileno())
            # a plain open() would give 0o666 & ~umask; mkdtemp's folder is private
            os.chmod(tmp, mode)
        except OSError as exc:
            shutil.rmtree(staging, ignore_errors=True)
            raise OutputError(f"cannot write {target}: {_why(exc)}") from exc
    return staging


def _check_target(target: Path) -> None:
    if target.is_dir() and not target.is_symlink():
        raise OutputError(f"cannot write {target}: it is a directory")


def write_outputs(outputs: dict) -> list[Path]:
    """Publish ``{path: bytes | str | None}`` as one set: all new files, or none.

    A ``None`` value removes that file as part of the set (an old output the new set has no
    place for, such as the previous run's ``best.toml`` when no candidate is feasible); if
    the set fails, it is put back like every other old file. The returned paths are those
    written.

    Raises
    ------
    OutputError
        Naming the first path that could not be written; no new file is left and
        every old file is as it was.
    """
    items = [
        (Path(p), None if d is None else d.encode("utf-8") if isinstance(d, str) else bytes(d))
        for p, d in outputs.items()
    ]
    for target, _ in items:
        _check_target(target)
    mode = 0o666 & ~_umask()
    folders: dict[Path, list[tuple[Path, bytes]]] = {}
    for target, raw in items:
        folders.setdefault(target.parent, []).append((target, raw))
    stagings: list[Path] = []
    published: list[tuple[Path, Path | None]] = []  # (target, where its old file went)
    try:
        for folder, group in folders.items():
            stagings.append(_stage(folder, group, mode))
        for staging, group in zip(stagings, folders.values(), strict=True):
            for target, raw in group:
                published.append(_publish(staging, target, remove=raw is None))
    except BaseException:
        _undo(published)
        for staging in stagings:
            shutil.rmtree(staging, ignore_errors=True)
        raise
    for staging in stagings:
        shutil.rmtree(staging, ignore_errors=True)  # holds the old files, now replaced
    return [t for t, raw in items if raw is not None]


def _publish(staging: Path, target: Path, remove: bool = False) -> tuple[Path, Path | None]:
    """Move the old ``target`` aside into ``staging``, rename the new one into place (with
    ``remove``, leave none)."""
    old = None
    try:
        if target.exists() or target.is_symlink():
            old = staging / f".old.{target.name}"
            os.replace(target, old)
        if remove:
            return target, old
        try:
            os.replace(staging / target.name, target)
        except BaseException:
            if old is not None:
                os.replace(old, target)
            raise
    except OSError as exc:
        raise OutputError(f"cannot write {target}: {_why(exc)}") from exc
    return target, old


def _undo(published: list[tuple[Path, Path | None]]) -> None:
    """Take back what was published, newest first, and restore the old files."""
    for target, old in reversed(published):
        with contextlib.suppress(OSError):
            if old is not None:
                os.replace(old, target)
            else:
                target.unlink()


def _writable_ancestor(path: Path, what: str) -> None:
    """The nearest existing ancestor must be a directory we can write into."""
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise OutputError(f"{what}: {parent} is not a directory, so {path} cannot be made")
            if not os.access(parent, os.W_OK | os.X_OK):
                raise OutputError(f"{what}: cannot write into {parent}")
            return


def check_out_dir(out, what: str = "out") -> Path:
    """Refuse, before any work, an output directory that cannot be made or written."""
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise OutputError(f"{what}: {path} exists and is not a directory")
    if path.is_dir():
        if not os.access(path, os.W_OK | os.X_OK):
            raise OutputError(f"{what}: cannot write into {path}")
    else:
        _writable_ancestor(path, what)
    return path


def check_out_file(out, what: str = "output") -> Path:
    """Refuse, before any work, an output file that is a directory or cannot be written."""
    path = Path(out)
    if path.is_dir():
        raise OutputError(f"{what}: {path} is a directory")
    _writable_ancestor(path.absolute(), what)
    return path
