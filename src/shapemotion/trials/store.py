"""``trials.parquet``: rows streamed in row groups, the family's fingerprint, resuming.

The rows are written into ``trials.parquet.partial`` beside the target, one row group
per batch of scenes, and the file is closed and renamed to ``trials.parquet`` when the
run ends: done, stopped by Ctrl-C or SIGTERM, or failed (every path goes through
``close``). A resume copies the finished row groups, one at a time, into the new
partial file and continues, so memory stays flat in the number of rows. A SIGKILL or a
power cut leaves the last closed ``trials.parquet`` as it was.

The file's schema metadata ``shapemotion.trials`` holds the family's fingerprint (a
hash of the scenario as written, the family and the run options), the number of
scenes and the settings' labels; ``--resume`` refuses a file whose fingerprint differs.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from pathlib import Path

import numpy as np

from shapemotion.errors import UsageError
from shapemotion.trials.rows import NUMBERS, TrialPlan, row_columns

__all__ = ["META_KEY", "RowWriter", "arrow_schema", "done_scenes", "fingerprint", "read_meta"]

META_KEY = b"shapemotion.trials"


def fingerprint(plan: TrialPlan) -> str:
    """A hash of what decides the rows: the scenario as written, the family, the options."""
    from shapemotion.scenario.write import scenario_to_toml

    text = "\n".join((scenario_to_toml(plan.base), repr(plan.family), repr(float(plan.swept_rtol))))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def arrow_schema(plan: TrialPlan, version: str):
    """The pyarrow schema of the rows, with the family's fingerprint in its metadata."""
    import pyarrow as pa

    types = {
        "scene": pa.int64(),
        "setting": pa.int32(),
        "e": pa.float64(),
        "weights": pa.list_(pa.float64()),
        "frame": pa.string(),
        "motion": pa.string(),
        "collided": pa.bool_(),
        "status": pa.string(),
    } | dict.fromkeys(NUMBERS, pa.float64())
    meta = {
        "fingerprint": fingerprint(plan),
        "scenes": plan.family.scenes,
        "settings": [s.label for s in plan.family.settings],
        "version": version,
    }
    fields = [pa.field(c, types[c]) for c in row_columns(plan.family)]
    return pa.schema(fields, metadata={META_KEY: json.dumps(meta).encode("utf-8")})


def read_meta(path: Path) -> dict:
    """The ``shapemotion.trials`` metadata of a rows file (an error if it has none)."""
    import pyarrow.parquet as pq

    try:
        meta = pq.read_schema(path).metadata or {}
    except (OSError, ValueError) as exc:  # pyarrow's ArrowInvalid is a ValueError
        raise UsageError(f"--resume: cannot read {path}: {' '.join(str(exc).split())}") from None
    if META_KEY not in meta:
        raise UsageError(f"--resume: {path} was not written by shapemotion trials")
    return json.loads(meta[META_KEY])


def done_scenes(path: Path, plan: TrialPlan) -> np.ndarray:
    """Which scenes ``path`` holds every row of (a boolean mask), checking the fingerprint.

    Reads the ``scene`` column one row group at a time.
    """
    import pyarrow.parquet as pq

    meta = read_meta(path)
    if meta.get("fingerprint") != fingerprint(plan):
        raise UsageError(
            f"--resume: {path} was made from a different family, scenario or --swept-rtol; "
            "run without --resume to start again, or use another --out"
        )
    counts = np.zeros(plan.family.scenes, dtype=np.int64)
    pf = pq.ParquetFile(path)
    for i in range(pf.num_row_groups):
        scenes = pf.read_row_group(i, columns=["scene"]).column(0).to_numpy()
        counts += np.bincount(scenes, minlength=plan.family.scenes)
    return counts == len(plan.family.settings)


class RowWriter:
    """Row groups into ``DIR/trials.parquet.partial``, renamed to ``trials.parquet`` on close."""

    def __init__(self, path: Path, schema, *, keep_from: Path | None = None):
        import pyarrow.parquet as pq

        self.path = Path(path)
        self.partial = self.path.with_name(self.path.name + ".partial")
        self.schema = schema
        self.rows = 0
        self._writer = pq.ParquetWriter(self.partial, schema)
        if keep_from is not None:
            self._copy(keep_from)

    def _copy(self, old: Path) -> None:
        import pyarrow.parquet as pq

        pf = pq.ParquetFile(old)
        for i in range(pf.num_row_groups):
            group = pf.read_row_group(i).replace_schema_metadata(self.schema.metadata)
            self._writer.write_table(group.cast(self.schema))
            self.rows += group.num_rows

    def write(self, rows: list[dict]) -> None:
        """One row group, sorted by scene and setting."""
        import pyarrow as pa

        if not rows:
            return
        rows = sorted(rows, key=lambda r: (r["scene"], r["setting"]))
        self._writer.write_table(pa.Table.from_pylist(rows, schema=self.schema))
        self.rows += len(rows)

    def close(self) -> None:
        """Close the file and put it in place (idempotent)."""
        if self._writer is None:
            return
        self._writer.close()
        self._writer = None
        os.replace(self.partial, self.path)

    def abandon(self) -> None:
        """Close and delete the partial file (an error before any row was written)."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        with contextlib.suppress(OSError):
            self.partial.unlink()
