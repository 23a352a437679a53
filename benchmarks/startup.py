"""Start-up cost: whole-process wall time of ``run``, ``check`` and ``render`` against the
time Python takes to import shapemotion's compiled dependencies alone.

Run: python benchmarks/startup.py [--scenario scenarios/three-pose-post.toml] [--repeats 7]
     [--frames 120] [--top 12]

Each command is a fresh ``python -m shapemotion ...`` process (what a user pays per call),
timed with ``time.perf_counter`` around ``subprocess.run``; the baseline,
``python -c "import numpy, pymunk, shapely"``, is timed in the same loop, interleaved, so
that a loaded machine slows both alike. Medians are printed, with the ratio of each
command to the baseline. Targets: ``run`` within 2x and ``check`` within 1.5x.

Then one ``python -X importtime`` run per command: its total import time and the heaviest
packages, each with the time spent in its own modules (self times summed by top-level
package name, so that scipy's figure is scipy's wherever it was first imported from).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BASELINE = ["-c", "import numpy, pymunk, shapely"]
TARGETS = {"run": 2.0, "check": 1.5}


def commands(scenario: str, out: str, frames: int) -> dict[str, list[str]]:
    """The argument lists (after ``python``) of each timed command."""
    gif = os.path.join(out, "a.gif")
    return {
        "baseline": BASELINE,
        "run": ["-m", "shapemotion", "run", scenario, "--format", "none", "--out", out],
        "check": ["-m", "shapemotion", "check", scenario],
        "render": ["-m", "shapemotion", "render", scenario, "-o", gif, "--frames", str(frames)],
    }


def wall_time(args: list[str]) -> float:
    """Seconds of one whole process; a failing command is an error, not a time."""
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(args)} exited {done.returncode}: {done.stderr.strip()}")
    return elapsed


def import_totals(args: list[str]) -> tuple[float, list[tuple[float, str]]]:
    """Total import seconds of one process, and the seconds spent in each package's own
    modules (self times summed by top-level name, so they add up to the total)."""
    done = subprocess.run(
        [sys.executable, "-X", "importtime", *args], cwd=ROOT, capture_output=True, text=True
    )
    per_package: dict[str, float] = {}
    for line in done.stderr.splitlines():
        fields = line.removeprefix("import time:").split("|")
        if len(fields) != 3 or not fields[0].strip().isdigit():
            continue  # the header line
        top = fields[2].strip().split(".")[0]
        per_package[top] = per_package.get(top, 0.0) + int(fields[0]) * 1e-6
    total = sum(per_package.values())
    return total, sorted(((t, n) for n, t in per_package.items()), reverse=True)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="scenarios/three-pose-post.toml")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--frames", type=int, default=120)
    ap.add_argument("--top", type=int, default=12)
    opt = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as out:
        cmds = commands(opt.scenario, out, opt.frames)
        for args in cmds.values():  # warm the file cache and the .pyc files
            wall_time(args)
        times: dict[str, list[float]] = {name: [] for name in cmds}
        for _ in range(opt.repeats):
            for name, args in cmds.items():
                times[name].append(wall_time(args))
        medians = {name: statistics.median(ts) for name, ts in times.items()}
        base = medians["baseline"]
        print(f"whole-process wall time, median of {opt.repeats} ({opt.scenario})")
        for name, m in medians.items():
            target = f"  (target <= {TARGETS[name]:g}x)" if name in TARGETS else ""
            print(f"  {name:9s} {m:7.3f} s  {m / base:5.2f}x baseline{target}")
        for name in ("baseline", "run", "check", "render"):
            total, ranked = import_totals(cmds[name])
            heaviest = ", ".join(f"{n} {t:.3f}" for t, n in ranked[: opt.top])
            print(f"importtime {name}: {total:.3f} s total; {heaviest}")


if __name__ == "__main__":
    main()
