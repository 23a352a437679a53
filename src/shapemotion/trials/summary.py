"""``summary.json`` and ``summary.md``: rates, intervals and paired tests from the rows.

Per setting: the collision rate with its Wilson 95 % interval
(``scipy.stats.binomtest(...).proportion_ci(method="wilson")``), the clearance
quartiles and the mean swept area with its Student-t 95 % interval. Per setting against
the first (the baseline), over the scenes where both ran: the discordant pairs, the
exact two-sided McNemar p (``scipy.stats.binomtest`` of one discordant count among both
at p = 1/2; 1 when there are none), and the mean paired differences (setting − baseline)
of clearance and swept area with percentile-bootstrap 95 % intervals
(``scipy.stats.bootstrap``, seeded from the family's seed, so the summary is
reproducible). Rows whose ``status`` is not ``ok`` count as ``failed`` and take no part.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np

from shapemotion.report import fmt_number, json_float

__all__ = ["BOOTSTRAP_RESAMPLES", "read_columns", "summarize", "summary_markdown"]

#: Bootstrap resamples for up to 10⁴ pairs; above, fewer (at least 999) so that one
#: interval costs about 10⁸ sample draws.
BOOTSTRAP_RESAMPLES = 9_999


def read_columns(path: Path, scenes: int, settings: int) -> dict[str, np.ndarray]:
    """``collided`` (-1: failed or missing), ``clearance`` and ``swept_area`` (NaN: none)
    as ``(settings, scenes)`` arrays, read one row group at a time."""
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    collided = np.full((settings, scenes), -1, dtype=np.int8)
    clearance = np.full((settings, scenes), np.nan)
    swept = np.full((settings, scenes), np.nan)
    pf = pq.ParquetFile(path)
    cols = ["scene", "setting", "collided", "clearance", "swept_area", "status"]
    for i in range(pf.num_row_groups):
        t = pf.read_row_group(i, columns=cols)
        ok = pc.equal(t["status"], "ok").to_numpy(zero_copy_only=False)
        k = t["scene"].to_numpy()[ok]
        j = t["setting"].to_numpy()[ok]
        collided[j, k] = t["collided"].to_numpy(zero_copy_only=False)[ok].astype(np.int8)
        for name, dest in (("clearance", clearance), ("swept_area", swept)):
            dest[j, k] = t[name].to_numpy(zero_copy_only=False).astype(np.float64)[ok]
    return {"collided": collided, "clearance": clearance, "swept_area": swept}


def _wilson(k: int, n: int):
    from scipy.stats import binomtest

    if n == 0:
        return None
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    return [json_float(ci.low), json_float(ci.high)]


def _mean_t(x: np.ndarray):
    from scipy import stats

    if len(x) == 0:
        return None, None
    mean = float(np.mean(x))
    if len(x) < 2:
        return mean, None
    half = float(stats.t.ppf(0.975, len(x) - 1) * np.std(x, ddof=1) / math.sqrt(len(x)))
    return mean, [json_float(mean - half), json_float(mean + half)]


def _quartiles(x: np.ndarray):
    if len(x) == 0:
        return None
    return [json_float(q) for q in np.percentile(x, [25, 50, 75])]


def _bootstrap(d: np.ndarray, seed: int, j: int):
    """The mean of ``d`` and its percentile-bootstrap 95 % interval (None below 2 values)."""
    from scipy import stats

    if len(d) == 0:
        return None, None
    mean = float(np.mean(d))
    if len(d) < 2:
        return mean, None
    if np.all(d == d[0]):  # every resample has this mean
        return mean, [json_float(mean), json_float(mean)]
    resamples = max(999, min(BOOTSTRAP_RESAMPLES, 10**8 // len(d)))
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), int(j)]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = stats.bootstrap(
            (d,),
            np.mean,
            n_resamples=resamples,
            confidence_level=0.95,
            method="percentile",
            # resamples per vectorised call: about 10⁶ values (8 MB) at a time
            batch=max(1, 10**6 // len(d)),
            rng=rng,
        )
    ci = res.confidence_interval
    return mean, [json_float(ci.low), json_float(ci.high)]


def _setting_stats(j: int, label: str, cols: dict) -> dict:
    c = cols["collided"][j]
    ran = c >= 0
    runs, hits = int(ran.sum()), int((c == 1).sum())
    clr = cols["clearance"][j][ran & np.isfinite(cols["clearance"][j])]
    sw = cols["swept_area"][j][ran & np.isfinite(cols["swept_area"][j])]
    mean, ci = _mean_t(sw)
    return {
        "setting": label,
        "runs": runs,
        "failed": int(c.size - runs),
        "collided": hits,
        "collision_rate": json_float(hits / runs) if runs else None,
        "collision_rate_ci95": _wilson(hits, runs),
        "clearance_quartiles": _quartiles(clr),
        "swept_area_mean": json_float(mean),
        "swept_area_mean_ci95": ci,
    }


def _paired(j: int, labels, cols: dict, seed: int) -> dict:
    from scipy.stats import binomtest

    c0, cj = cols["collided"][0], cols["collided"][j]
    both = (c0 >= 0) & (cj >= 0)
    only_base = int((both & (c0 == 1) & (cj == 0)).sum())
    only_set = int((both & (c0 == 0) & (cj == 1)).sum())
    discordant = only_base + only_set
    p = binomtest(only_base, discordant, 0.5).pvalue if discordant else 1.0
    out = {
        "baseline": labels[0],
        "setting": labels[j],
        "pairs": int(both.sum()),
        "only_baseline_collided": only_base,
        "only_setting_collided": only_set,
        "both_collided": int((both & (c0 == 1) & (cj == 1)).sum()),
        "mcnemar_p": json_float(min(1.0, p)),
    }
    for name, key in (
        ("clearance", "clearance_difference"),
        ("swept_area", "swept_area_difference"),
    ):
        d = cols[name][j] - cols[name][0]
        d = d[both & np.isfinite(d)]
        # one bootstrap stream per setting and measure: (seed, setting, 0 or 1)
        mean, ci = _bootstrap(d, seed, 2 * j + (name == "swept_area"))
        out[f"{key}_mean"] = json_float(mean)
        out[f"{key}_ci95"] = ci
    return out


def summarize(path: Path, plan, cols: dict | None = None) -> dict:
    """The summary dict of a complete ``trials.parquet`` (keys in docs/report.md)."""
    from shapemotion._version import __version__

    fam = plan.family
    labels = [s.label for s in fam.settings]
    if cols is None:
        cols = read_columns(path, fam.scenes, len(labels))
    return {
        "scenario": plan.base.name,
        "source": plan.base.source,
        "version": __version__,
        "scenes": fam.scenes,
        "seed": fam.seed,
        "mover": plan.base.movers[fam.mover].name,
        "rows": int(cols["collided"].size),
        "settings": [_setting_stats(j, lab, cols) for j, lab in enumerate(labels)],
        "paired": [_paired(j, labels, cols, fam.seed) for j in range(1, len(labels))],
    }


def _ci(ci) -> str:
    return "—" if ci is None else f"[{fmt_number(ci[0], 4)}, {fmt_number(ci[1], 4)}]"


def summary_markdown(summary: dict) -> str:
    """``summary.md``: the settings table and the paired table."""
    s = summary
    lines = [
        f"# Trials: {s['scenario']}",
        "",
        f"{s['scenes']} scenes (seed {s['seed']}) × {len(s['settings'])} settings of mover "
        f"`{s['mover']}`: {s['rows']} rows.",
        "",
        "| setting | runs | failed | collided | rate | 95 % (Wilson) | clearance quartiles "
        "| mean swept area | 95 % (t) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in s["settings"]:
        q = r["clearance_quartiles"]
        qs = "—" if q is None else ", ".join(fmt_number(v, 4) for v in q)
        lines.append(
            f"| {r['setting']} | {r['runs']} | {r['failed']} | {r['collided']} | "
            f"{fmt_number(r['collision_rate'], 4)} | {_ci(r['collision_rate_ci95'])} | {qs} | "
            f"{fmt_number(r['swept_area_mean'], 6)} | {_ci(r['swept_area_mean_ci95'])} |"
        )
    if s["paired"]:
        lines += [
            "",
            f"Paired against **{s['paired'][0]['baseline']}** (setting − baseline, same scenes):",
            "",
            "| setting | pairs | only baseline collided | only setting collided | McNemar p "
            "| Δ clearance | 95 % (bootstrap) | Δ swept area | 95 % (bootstrap) |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for p in s["paired"]:
            lines.append(
                f"| {p['setting']} | {p['pairs']} | {p['only_baseline_collided']} | "
                f"{p['only_setting_collided']} | {fmt_number(p['mcnemar_p'], 4)} | "
                f"{fmt_number(p['clearance_difference_mean'], 4)} | "
                f"{_ci(p['clearance_difference_ci95'])} | "
                f"{fmt_number(p['swept_area_difference_mean'], 4)} | "
                f"{_ci(p['swept_area_difference_ci95'])} |"
            )
    return "\n".join(lines) + "\n"
