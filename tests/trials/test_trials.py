"""trials end to end: rows, the summary recomputed from them, `run` on written scenes,
a real Dask cluster, and a real SIGTERM followed by --resume."""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import jsonschema
import numpy as np
import pyarrow.parquet as pq
import pytest

from test_executors import dask_cluster  # noqa: F401 - the fixture, reused

HERE = Path(__file__).resolve().parent
SMALL = HERE / "small-family.toml"
RTOL = "0.1"  # a coarse swept-area bracket keeps the rows fast; the same for `run`


def _cli(*args, timeout=900) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "shapemotion", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def _family(tmp_path, scenes: int, seed: int = 11) -> Path:
    text = SMALL.read_text(encoding="utf-8").replace("scenes = 300", f"scenes = {scenes}")
    p = tmp_path / "family.toml"
    p.write_text(text.replace("seed = 11", f"seed = {seed}"), encoding="utf-8")
    return p


def _rows(path: Path) -> list[dict]:
    rows = pq.read_table(path).to_pylist()
    return sorted(rows, key=lambda r: (r["scene"], r["setting"]))


def _wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The Wilson score interval, written out (Wilson 1927)."""
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


def _mcnemar_exact(b: int, c: int) -> float:
    """Two-sided exact McNemar: twice the smaller binomial tail at p = 1/2, at most 1."""
    n = b + c
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(min(b, c) + 1)) / 2**n
    return min(1.0, 2 * tail)


@pytest.fixture(scope="module")
def three_hundred(tmp_path_factory):
    """The 300-scene family with 2 settings, run once on 2 workers."""
    out = tmp_path_factory.mktemp("trials300")
    res = _cli("trials", SMALL, "--out", out, "--workers", "2", "--swept-rtol", RTOL)
    assert res.returncode == 0, res.stderr
    return out


@pytest.mark.slow
def test_300_scenes_give_600_rows_and_a_summary_that_the_rows_reproduce(three_hundred):
    rows = _rows(three_hundred / "trials.parquet")
    assert len(rows) == 600
    assert {(r["scene"], r["setting"]) for r in rows} == {
        (k, j) for k in range(300) for j in (0, 1)
    }
    summary = json.loads((three_hundred / "summary.json").read_text())
    by = {j: {r["scene"]: r for r in rows if r["setting"] == j} for j in (0, 1)}
    for j, st in enumerate(summary["settings"]):
        ok = [r for r in by[j].values() if r["status"] == "ok"]
        hits = sum(r["collided"] for r in ok)
        assert st["runs"] == len(ok) and st["collided"] == hits
        assert st["collision_rate"] == pytest.approx(hits / len(ok), rel=1e-12)
        lo, hi = _wilson(hits, len(ok))
        assert st["collision_rate_ci95"] == pytest.approx([lo, hi], rel=1e-9)
        clr = np.array([r["clearance"] for r in ok])
        assert st["clearance_quartiles"] == pytest.approx(np.quantile(clr, [0.25, 0.5, 0.75]))
        sw = np.array([r["swept_area"] for r in ok])
        assert st["swept_area_mean"] == pytest.approx(sw.mean(), rel=1e-12)
    pair = summary["paired"][0]
    both = [k for k in range(300) if by[0][k]["status"] == by[1][k]["status"] == "ok"]
    b = sum(by[0][k]["collided"] and not by[1][k]["collided"] for k in both)
    c = sum(by[1][k]["collided"] and not by[0][k]["collided"] for k in both)
    assert (pair["only_baseline_collided"], pair["only_setting_collided"]) == (b, c)
    assert pair["mcnemar_p"] == pytest.approx(_mcnemar_exact(b, c), rel=1e-9)
    d = np.array([by[1][k]["clearance"] - by[0][k]["clearance"] for k in both])
    assert pair["clearance_difference_mean"] == pytest.approx(d.mean(), rel=1e-12, abs=1e-15)
    lo, hi = pair["clearance_difference_ci95"]
    assert lo <= d.mean() <= hi and hi - lo < 6 * d.std(ddof=1) / math.sqrt(len(d))
    assert (three_hundred / "summary.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _report_numbers(report: dict) -> dict:
    m = report["movers"][0]
    lo, hi = m["swept_area_bounds"]
    return {
        "collided": m["collision"]["collided"],
        "first_contact_s": m["collision"]["first_contact_s"],
        "clearance": m["clearance"]["min"],
        "swept_area": m["swept_area"],
        "swept_area_lower": lo,
        "swept_area_upper": hi,
        "path_length": m["path_length"],
        "object_norm_length": m["object_norm_length"],
        "peak_speed": m["peak_speed"]["value"],
        "e": m["motion"]["e"],
    }


@pytest.mark.slow
def test_three_rows_equal_run_on_the_scenes_that_scene_writes(three_hundred, tmp_path):
    rows = {(r["scene"], r["setting"]): r for r in _rows(three_hundred / "trials.parquet")}
    for k, j, how in ((0, 0, "setting"), (117, 1, "override"), (299, 1, "setting")):
        f = tmp_path / f"scene{k}.toml"
        extra = ("--setting", j) if how == "setting" else ()
        res = _cli("trials", SMALL, "--scene", k, *extra, "-o", f)
        assert res.returncode == 0, res.stderr
        assert "[family]" not in f.read_text()
        out = tmp_path / f"run{k}"
        flags = ("--e", "1") if how == "override" else ()
        res = _cli("run", f, "--out", out, "--swept-rtol", RTOL, *flags)
        assert res.returncode == 0, res.stderr
        got = _report_numbers(json.loads((out / "report.json").read_text()))
        row = rows[(k, j)]
        assert row["status"] == "ok"
        for key, value in got.items():
            assert row[key] == value, (k, j, key)  # the same conversion: equal to the digit


def test_a_cluster_gives_the_rows_of_a_local_run(dask_cluster, tmp_path):  # noqa: F811
    fam = _family(tmp_path, 6)
    local, remote = tmp_path / "local", tmp_path / "remote"
    res = _cli("trials", fam, "--out", local, "--workers", "1", "--swept-rtol", RTOL)
    assert res.returncode == 0, res.stderr
    res = _cli("trials", fam, "--out", remote, "--dask", dask_cluster, "--swept-rtol", RTOL)
    assert res.returncode == 0, res.stderr
    assert _rows(remote / "trials.parquet") == _rows(local / "trials.parquet")
    assert len(_rows(local / "trials.parquet")) == 12
    summary = json.loads((remote / "summary.json").read_text())
    assert summary["settings"] == json.loads((local / "summary.json").read_text())["settings"]
    schema = json.loads((HERE.parents[1] / "docs" / "trials.schema.json").read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    jsonschema.validate(summary, schema)


def test_sigterm_keeps_every_finished_row_and_resume_completes_them(tmp_path):
    fam = _family(tmp_path, 10)
    ref, out = tmp_path / "ref", tmp_path / "out"
    res = _cli("trials", fam, "--out", ref, "--workers", "1", "--swept-rtol", RTOL)
    assert res.returncode == 0, res.stderr
    reference = _rows(ref / "trials.parquet")
    args = ["trials", fam, "--out", out, "--workers", "2", "--batch", "2", "--swept-rtol", RTOL]
    proc = subprocess.Popen(
        [sys.executable, "-m", "shapemotion", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    partial = out / "trials.parquet.partial"
    deadline = time.monotonic() + 300
    try:
        # a row group is on disk once the partial file is past its header
        while not (partial.exists() and partial.stat().st_size > 1000):
            assert proc.poll() is None, "finished before the signal: make the work longer"
            assert time.monotonic() < deadline
            time.sleep(0.05)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143, err
    assert "Traceback" not in err and "--resume" in err
    kept = _rows(out / "trials.parquet")
    assert 2 <= len(kept) < len(reference) and len(kept) % 2 == 0
    ref_by = {(r["scene"], r["setting"]): r for r in reference}
    assert all(r == ref_by[(r["scene"], r["setting"])] for r in kept)
    assert not (out / "summary.json").exists()
    res = _cli("trials", fam, "--out", out, "--workers", "2", "--resume", "--swept-rtol", RTOL)
    assert res.returncode == 0, res.stderr
    assert _rows(out / "trials.parquet") == reference
    # a changed family is refused, in one line, and the file is left as it was
    before = (out / "trials.parquet").read_bytes()
    changed = _family(tmp_path, 10, seed=12)
    res = _cli("trials", changed, "--out", out, "--resume", "--swept-rtol", RTOL)
    assert res.returncode == 2 and "different family" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    assert (out / "trials.parquet").read_bytes() == before
