"""executors: order of results, workers, a real Dask cluster in other processes, bad
addresses, and SIGTERM through the CLI (issue 12 items 1-3).

The cluster tests start ``dask scheduler`` and ``dask worker`` as their own processes,
as Dask users run them (a cluster inside the test process would hide a missing
default client: issue 12 item 1), and run the CLI as a subprocess against them.
"""

from __future__ import annotations

import contextlib
import json
import math
import multiprocessing
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

import shapemotion.errors
from shapemotion import executors, study
from shapemotion.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
THREE_POSE_POST = ROOT / "scenarios" / "three-pose-post.toml"
TWO_POSTS = ROOT / "scenarios" / "two-posts.toml"


def _cli(*args, **kw) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "shapemotion", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=kw.pop("timeout", 300),
        **kw,
    )


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _descendants(pid: int) -> set[int]:
    """Every live descendant of ``pid``, from the parent ids in /proc/*/stat."""
    parent = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            with contextlib.suppress(OSError, IndexError, ValueError):
                # the comm field may hold spaces: the ppid is the 2nd field after ")"
                parent[int(d.name)] = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
    out, todo = set(), [pid]
    while todo:
        p = todo.pop()
        kids = {c for c, pp in parent.items() if pp == p}
        todo += list(kids - out)
        out |= kids
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=15)


# ---------------------------------------------------------------------------- in process


def test_executor_map_keeps_order():
    items = list(range(40))
    with executors.executor_map(workers=2) as pmap:
        assert pmap(math.factorial, items) == [math.factorial(i) for i in items]
        assert pmap(math.sqrt, []) == []
    with executors.executor_map(workers=1) as smap:
        assert smap(abs, [-1, 2, -3]) == [1, 2, 3]
        assert executors.is_serial(smap)
    assert multiprocessing.active_children() == []


def _shared_plus(shared, item):
    return shared + item


def test_run_unordered_gives_every_index_once():
    for workers in (1, 2):
        got = dict(executors.run_unordered(_shared_plus, [1, 2, 3, 4], shared=10, workers=workers))
        assert got == {0: 11, 1: 12, 2: 13, 3: 14}
    assert list(executors.run_unordered(_shared_plus, [], shared=0, workers=2)) == []
    assert multiprocessing.active_children() == []


def test_bad_executor_arguments(monkeypatch):
    with pytest.raises(ValueError, match="workers: must be an integer >= 1, got 0"):
        executors.check_workers(0)
    with pytest.raises(ValueError, match="workers: must be an integer >= 1, got True"):
        executors.check_workers(True)
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(executors.MissingExtraError, match=r"shapemotion\[dask\]") as info:
        list(executors.run_unordered(_shared_plus, [1], dask="tcp://127.0.0.1:1"))
    assert isinstance(info.value, ValueError)  # the CLI reports it in one line, exit 2
    with (
        pytest.raises(ValueError, match=r"shapemotion\[dask\]"),
        executors.executor_map(dask="tcp://127.0.0.1:1"),
    ):
        pass


def test_stop_signals_turn_sigterm_into_an_interrupt():
    with executors.stop_signals() as guard:
        with pytest.raises(KeyboardInterrupt) as info:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5)  # the handler runs before this ends
        assert isinstance(info.value, executors.Terminated)
        assert executors.signal_of(info.value) == signal.SIGTERM == guard.signum
    assert signal.getsignal(signal.SIGTERM) == signal.SIG_DFL
    with executors.stop_signals() as guard, guard.deferred():
        os.kill(os.getpid(), signal.SIGTERM)  # recorded, not raised, while deferred
        time.sleep(0.1)
    assert guard.signum == signal.SIGTERM
    assert executors.signal_of(KeyboardInterrupt()) == signal.SIGINT


# ------------------------------------------------------------------- a real Dask cluster


@pytest.fixture(scope="module")
def dask_cluster():
    """``dask scheduler`` and ``dask worker --nworkers 2`` as separate processes."""
    distributed = pytest.importorskip("distributed")
    dask_cmd = Path(sys.executable).with_name("dask")
    base = [str(dask_cmd)] if dask_cmd.exists() else [sys.executable, "-m", "dask"]
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = open(os.devnull, "w")  # noqa: SIM115 - closed below
    procs = [
        subprocess.Popen(
            [*base, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
            stdout=logs,
            stderr=logs,
        )
    ]
    try:
        procs.append(
            subprocess.Popen(
                [*base, "worker", address, "--nworkers", "2", "--nthreads", "1", "--no-dashboard"],
                stdout=logs,
                stderr=logs,
            )
        )
        deadline = time.monotonic() + 90
        while True:
            with (
                contextlib.suppress(OSError, TimeoutError),
                distributed.Client(address, set_as_default=False, timeout="5s") as c,
            ):
                if len(c.scheduler_info()["workers"]) == 2:
                    break
            if time.monotonic() > deadline or any(p.poll() is not None for p in procs):
                pytest.fail("the Dask scheduler and workers did not come up")
            time.sleep(0.5)
        yield address
    finally:
        for p in reversed(procs):  # by PID: workers first, then the scheduler
            _stop(p)
        logs.close()


@pytest.mark.slow
def test_cli_compare_on_a_real_cluster_equals_a_local_run(dask_cluster, tmp_path):
    grid = ["--e", "0.1,0.5,1", "--weights", "1,1,1;1,3,1"]
    r = _cli("compare", THREE_POSE_POST, *grid, "--out", tmp_path / "dask", "--dask", dask_cluster)
    assert r.returncode == 0, r.stderr
    assert "No clients found" not in r.stderr
    local = _cli("compare", THREE_POSE_POST, *grid, "--out", tmp_path / "local", "--workers", "1")
    assert local.returncode == 0, local.stderr
    rows = study.rows_from_csv((tmp_path / "dask" / "compare.csv").read_text())
    assert len(rows) == 6
    assert rows == study.rows_from_csv((tmp_path / "local" / "compare.csv").read_text())
    # ...and equal to this process's run of the same grid.
    sc = load_scenario(THREE_POSE_POST)
    points = study.grid_points(sc, e=(0.1, 0.5, 1.0), weights=((1, 1, 1), (1, 3, 1)))
    assert rows == study.run_study(sc, points, workers=1, progress=False).rows


@pytest.mark.slow
def test_cli_optimize_on_a_real_cluster_equals_a_local_run(dask_cluster, tmp_path):
    common = ["--budget", "12", "--seed", "3", "--objective", "path_length"]
    r = _cli("optimize", TWO_POSTS, *common, "--out", tmp_path / "dask", "--dask", dask_cluster)
    assert r.returncode in (0, 1), r.stderr  # 1: nothing feasible within the budget
    local = _cli("optimize", TWO_POSTS, *common, "--out", tmp_path / "local")
    assert local.returncode == r.returncode, local.stderr
    a = json.loads((tmp_path / "dask" / "optimize.json").read_text())
    b = json.loads((tmp_path / "local" / "optimize.json").read_text())
    assert a["evaluations"] == 12 and a["history"] == b["history"]
    assert a["best"] == b["best"]


@pytest.mark.parametrize("address", ["not an address", "foo://127.0.0.1:1", "tcp://host-only"])
def test_a_malformed_address_fails_at_once_in_one_line(tmp_path, address):
    t0 = time.monotonic()
    r = _cli("compare", THREE_POSE_POST, "--e", "0.5", "--out", tmp_path, "--dask", address)
    elapsed = time.monotonic() - t0
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: --dask: "), r.stderr
    assert repr(address) in lines[0]
    assert "Traceback" not in r.stderr and "Exception ignored" not in r.stderr
    assert elapsed < 15  # no 20 s wait in Client.__del__
    assert not (tmp_path / "compare.csv").exists()


@pytest.mark.slow
def test_an_unreachable_address_fails_within_the_connect_timeout(tmp_path):
    address = f"tcp://127.0.0.1:{_free_port()}"  # nothing listens there
    t0 = time.monotonic()
    r = _cli("optimize", TWO_POSTS, "--budget", "3", "--out", tmp_path, "--dask", address)
    elapsed = time.monotonic() - t0
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(
        f"error: --dask: cannot connect to {address!r} within 10 s"
    ), r.stderr
    assert "Exception ignored" not in r.stderr
    assert elapsed < executors.CONNECT_TIMEOUT_S + 10


# ------------------------------------------------------------------------------- SIGTERM


def _cpu_seconds(pids) -> float:
    """User + system CPU time of ``pids`` (fields 14 and 15 of /proc/PID/stat)."""
    total = 0
    for pid in pids:
        with contextlib.suppress(OSError, IndexError, ValueError):
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
            total += int(fields[11]) + int(fields[12])
    return total / os.sysconf("SC_CLK_TCK")


def _terminate_when_working(args, settle: float):
    """Start the CLI, wait until its two workers have done ``settle`` CPU seconds of
    work between them (so some of it has finished, however loaded the machine), and
    send SIGTERM.

    Returns (exit code, stderr, the worker PIDs seen before the kill).
    """
    proc = subprocess.Popen(
        [sys.executable, "-m", "shapemotion", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 120
        kids: set[int] = set()
        while len(kids) < 2:
            assert proc.poll() is None, proc.communicate()[1]
            assert time.monotonic() < deadline, "the workers never started"
            time.sleep(0.1)
            kids = _descendants(proc.pid)
        while _cpu_seconds(kids) < settle:
            assert proc.poll() is None, "finished before the signal: make the work longer"
            assert time.monotonic() < deadline, "the workers never got to work"
            time.sleep(0.1)
            kids |= _descendants(proc.pid)
        assert proc.poll() is None, "finished before the signal: make the work longer"
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        _stop(proc)
    return proc.returncode, err, kids


@pytest.mark.slow
def test_sigterm_to_compare_keeps_finished_rows_and_stops_the_workers(tmp_path):
    # 40 e x the file's 3 weight sets = 120 points, ~0.3 s each
    e = ",".join(f"{k / 40:g}" for k in range(1, 41))
    code, err, kids = _terminate_when_working(
        ["compare", THREE_POSE_POST, "--e", e, "--out", tmp_path, "--workers", "2"], 3.0
    )
    assert kids and not any(_alive(p) for p in kids)  # no process outlives the command
    assert "Traceback" not in err
    rows = study.rows_from_csv((tmp_path / "compare.csv").read_text())
    assert 0 < len(rows) < 120
    data = json.loads((tmp_path / "compare.json").read_text())
    assert data["interrupted"] is True and data["expected_rows"] == 120
    # The finished rows are rows of the full study: equal to this process's runs.
    sc = load_scenario(THREE_POSE_POST)
    for row in rows[:4]:
        point = study.grid_points(sc, e=(row["e"],), weights=(row["weights"],))[0]
        assert study.run_point(sc, point) == [row]
    assert code == 128 + signal.SIGTERM == 143


@pytest.mark.slow
def test_sigterm_to_optimize_keeps_the_best_so_far_and_stops_the_workers(tmp_path):
    code, err, kids = _terminate_when_working(
        ["optimize", TWO_POSTS, "--budget", "400", "--out", tmp_path, "--workers", "2"], 4.0
    )
    assert kids and not any(_alive(p) for p in kids)
    assert "Traceback" not in err
    rep = json.loads((tmp_path / "optimize.json").read_text())
    assert rep["interrupted"] is True and 1 <= rep["evaluations"] < 400
    assert len(rep["history"]) == rep["evaluations"]
    assert code == 143


def _square(_shared, x):
    return x * x


@pytest.mark.parametrize("workers", [1, 2])
def test_run_unordered_keeps_at_most_window_items_unfinished(workers):
    # items are read lazily: when a result comes back, at most `window` more than the
    # results seen so far have been taken from the iterable
    pulled = []

    def items():
        for k in range(40):
            pulled.append(k)
            yield k

    results = {}
    jobs = executors.run_unordered(_square, items(), workers=workers, window=3)
    for seen, (i, value) in enumerate(jobs, start=1):
        assert len(pulled) <= seen - 1 + 3, (len(pulled), seen)
        results[i] = value
    assert results == {k: k * k for k in range(40)}


@pytest.mark.parametrize("window", [0, -1, 1.5, True])
def test_run_unordered_refuses_a_bad_window(window):
    with pytest.raises(shapemotion.errors.InputError, match="window: must be an integer >= 1"):
        list(executors.run_unordered(_square, [1, 2], window=window))
