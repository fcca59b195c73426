#!/usr/bin/python3
"""Recount the committed clogging study with whole avalanches (issue 23), without simulating.

The runs of data/clogging/ (build 788e810) counted an avalanche from the end of the 0.1 s
transient after each unclogging; their per-avalanche records (clogging.extra.avalanches) hold
`size` (grains after the transient) and `transient_grains` (grains in it). Whole counting
(measure/clogging.hpp since issue 23): size = size + transient_grains, every grain from the
unclogging to the next clog. No record has both zero (an unclogging after which no grain left
is a retry and has no record), so no avalanche is dropped or added; the count n is unchanged.

Per run the statistics are recomputed as measure/avalanche_stats.cpp and study/clog_study.cpp
do (Student-t 95 % CI of <s>, survival P(S >= s), geometric tail from the median size,
clogs per grain with the Garwood interval), and per study folder, engine and mixture the two
laws of <s>(D/d) (power-law divergence: grid + golden section over R_c; exp(a R^2)). --check
recomputes the committed clogging_study.json from the old sizes first and fails if any number
differs by more than 1e-8 relative (the Python is the C++'s arithmetic; boost's and scipy's
Student-t quantiles agree to about 2e-9; the power law, whose minimum over R_c is flat, to
1e-5, its A to 1e-4).

  /usr/bin/python3 data/clogging/recount_avalanches.py [--check] [--write OUT] [--in-place] [STUDY ...]

--in-place (recount_in_place.sh) rewrites the committed runs themselves, once: whole sizes,
their statistics and a "recounted" provenance key; afterwards the "old" column is computed
from the records (size - transient_grains) and --check compares the whole sizes with the
clogging_study.json that hopper clog-study regenerated from them.

prints the old/new table (Markdown). --write OUT writes OUT/<study>/clogging_study.json (the
study's schema, sizes recounted, "stopped_at" the runs' own) and OUT/<study>/<run>/results.json
(the run's results with clogging's sizes and statistics recounted, without the fields
measurement, whose fields.bin is not committed) for `hopper compare`.
"""
import argparse
import copy
import json
import math
import os
import sys

import numpy as np
from scipy import stats

HERE = os.path.dirname(os.path.abspath(__file__))
STUDIES = ["box2d_xb0", "dem_xb0", "box2d_xb0_long", "box2d_xb0.5", "dem_xb0.5", "protocol_kick", "fill_100mm"]


PROVENANCE = {"by": "data/clogging/recount_avalanches.py", "from_build": "788e810",
              "why": "issue 23: whole avalanches (size = grains after the transient + transient_grains)",
              "kept": "each avalanche's start_s, duration_s, mass_kg and flow_rate_mS_per_s and the duration "
                      "statistics (mean_duration_s, clog_rate_per_s) are the old count's: build 788e810 did not "
                      "record the transient's exit times or mass"}


def whole_sizes(clogging, recounted=False):
    """The complete avalanches' sizes, whole (transient included), in record order. A file
    recounted in place (its "recounted" key) already holds whole sizes."""
    out = []
    for a in clogging["extra"]["avalanches"]:
        if not a["complete"]:
            continue
        s = a["size"] if recounted else a["size"] + a["transient_grains"]
        if s <= 0:
            sys.exit("a complete avalanche with no grain at all: the run's retry logic was not the assumed one")
        out.append(s)
    return out


def old_sizes(clogging, recounted=False):
    """The old count (grains after the transient; size 0 when all fell in it), record order."""
    if not recounted:
        return clogging["extra"]["avalanche_sizes"]
    return [a["size"] - a["transient_grains"] for a in clogging["extra"]["avalanches"] if a["complete"]]


def garwood(k, conf=0.95):
    a = 1 - conf
    lo = 0.0 if k == 0 else stats.chi2.ppf(a / 2, 2 * k) / 2
    return lo, stats.chi2.ppf(1 - a / 2, 2 * k + 2) / 2


def summarize(sizes, conf=0.95):
    """measure/avalanche_stats summarize_avalanches + the tail of Clogging::write; None below 2."""
    n = len(sizes)
    if n < 2 or sum(sizes) == 0:
        return None
    x = np.array(sizes, float)
    mean = x.sum() / n
    sd = math.sqrt(((x - mean) ** 2).sum() / (n - 1))
    half = stats.t.isf((1 - conf) / 2, n - 1) * sd / math.sqrt(n)
    # measure/avalanche_stats: the interval is cut at the smallest possible size (1 grain
    # whole, 0 in the old count), the relative error keeps the t half-width.
    floor = 0 if min(sizes) == 0 else 1
    lo, hi = garwood(n, conf)
    total = float(sum(sizes))
    srt = sorted(sizes)
    surv = []
    for i, v in enumerate(srt):
        if i == 0 or v != srt[i - 1]:
            surv.append((v, (n - i) / n))
    out = {"mean_size": mean, "size_sd": sd, "mean_size_ci_lower": max(mean - half, floor),
           "mean_size_ci_upper": mean + half, "mean_size_ci_clamped": 1 if mean - half < floor else 0,
           "mean_size_rel_error": half / mean, "clog_probability_per_grain": n / total,
           "clog_probability_per_grain_lower": lo / total, "clog_probability_per_grain_upper": hi / total,
           "survival": {"size": [s for s, _ in surv], "probability": [p for _, p in surv]}}
    s0 = srt[(n - 1) // 2]
    tail = [v for v in sizes if v >= s0]
    excess = sum(v - s0 for v in tail)
    if len(tail) >= 2 and excess > 0:
        m = excess / len(tail)
        scale = 1 / math.log1p(1 / m)
        out.update(tail_start=s0, tail_count=len(tail), tail_scale=scale,
                   tail_scale_err=scale * scale / math.sqrt(len(tail) * m * (m + 1)))
    return out


def clog_setting(res, key):
    """A [clog] value of the run's resolved scene."""
    section = ""
    for line in res["scene"]["resolved_toml"].splitlines():
        if line.startswith("["):
            section = line.strip()
        elif section == "[clog]" and line.split("=")[0].strip() == key:
            return float(line.split("=")[1])
    return 0.0


def stop_at(sizes, res):
    """Where Clogging::stop_reached would have stopped on these sizes: the first n with
    n >= clog.avalanches or (n >= 10 and the 95 % half-width <= clog.target_rel_error <s>)."""
    n_max, target = clog_setting(res, "avalanches"), clog_setting(res, "target_rel_error")
    for n in range(1, len(sizes) + 1):
        if n_max > 0 and n >= n_max:
            return n
        st = summarize(sizes[:n]) if target > 0 and n >= 10 else None
        if st and st["mean_size_rel_error"] <= target:
            return n
    return None


def fit_linear(x, y, sigma):
    w = 1 / sigma
    xw, yw = x * w[:, None], y * w
    beta = np.linalg.lstsq(xw, yw, rcond=None)[0]
    return beta, np.linalg.inv(xw.T @ xw), float(((yw - xw @ beta) ** 2).sum())


def chi2_sf(c, ndf):
    return float("nan") if ndf <= 0 else float(stats.chi2.sf(c, ndf))


def fit_laws(pts):
    """measure/avalanche_stats fit_power_law_divergence and fit_exponential_growth."""
    r = np.array([p[0] for p in pts]); s = np.array([p[1] for p in pts]); e = np.array([p[2] for p in pts])
    ln_s, sig = np.log(s), e / s
    n = len(pts)
    ex_b, ex_cov, ex_chi2 = fit_linear(np.column_stack([np.ones(n), r * r]), ln_s, sig)
    ex = {"b": math.exp(ex_b[0]), "b_err": math.exp(ex_b[0]) * math.sqrt(ex_cov[0, 0]), "a": ex_b[1],
          "a_err": math.sqrt(ex_cov[1, 1]), "chi2": ex_chi2, "ndf": n - 2, "p_value": chi2_sf(ex_chi2, n - 2)}
    r_min, r_max = r.min(), r.max()
    span = r_max - r_min if r_max > r_min else max(abs(r_max), 1.0)
    at = lambda rc: fit_linear(np.column_stack([np.ones(n), -np.log(rc - r)]), ln_s, sig)
    prof = lambda u: at(r_max + span * 10 ** u)[2]
    u_lo, u_hi, grid = -6.0, 4.0, 201
    vals = [prof(u_lo + (u_hi - u_lo) * i / (grid - 1)) for i in range(grid)]
    best = min(range(grid), key=lambda i: (vals[i], i))
    du = (u_hi - u_lo) / (grid - 1)
    lo, hi = u_lo + du * max(best - 1, 0), u_lo + du * min(best + 1, grid - 1)
    g = (math.sqrt(5) - 1) / 2
    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1, f2 = prof(x1), prof(x2)
    it = 0
    while it < 200 and hi - lo > 1e-13:
        if f1 < f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - g * (hi - lo); f1 = prof(x1)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + g * (hi - lo); f2 = prof(x2)
        it += 1
    rc = r_max + span * 10 ** ((lo + hi) / 2)
    beta, _, chi2 = at(rc)
    gap = rc - r
    jac = np.column_stack([1 / sig, -beta[1] / gap / sig, -np.log(gap) / sig])
    jtj = jac.T @ jac
    d = 1 / np.sqrt(np.diag(jtj))
    cov = np.diag(d) @ np.linalg.inv(np.diag(d) @ jtj @ np.diag(d)) @ np.diag(d)
    a = math.exp(beta[0])
    pl = {"a": a, "a_err": a * math.sqrt(cov[0, 0]), "r_c": rc, "r_c_err": math.sqrt(cov[1, 1]), "gamma": beta[1],
          "gamma_err": math.sqrt(cov[2, 2]), "chi2": chi2, "ndf": n - 3, "p_value": chi2_sf(chi2, n - 3),
          "r_c_at_bound": best == 0 or best == grid - 1}
    return pl, ex


def finite(v):
    return v if v is not None and math.isfinite(v) else None


def study_rows(study, sizes_of):
    """The rows and fits of clogging_study.json for one study folder with sizes_of(run results)."""
    old = json.load(open(os.path.join(HERE, study, "clogging_study.json")))
    rows, groups = [], {}
    for o in old["rows"]:
        res = json.load(open(os.path.join(HERE, study, o["name"], "results.json")))
        sizes = sizes_of(res["measurements"]["clogging"], "recounted" in res)
        st = summarize(sizes) or {}
        n = len(sizes)
        row = dict(o)
        row["avalanche_sizes"] = sizes
        row["mean_size"] = finite(st.get("mean_size"))
        row["mean_size_ci"] = [finite(st.get("mean_size_ci_lower")), finite(st.get("mean_size_ci_upper"))]
        row["mean_size_stderr"] = finite(st["size_sd"] / math.sqrt(n)) if st else None
        row["rel_error"] = finite(st.get("mean_size_rel_error"))
        row["tail_scale"], row["tail_scale_err"] = finite(st.get("tail_scale")), finite(st.get("tail_scale_err"))
        row["clog_probability_per_grain"] = finite(st.get("clog_probability_per_grain"))
        row["clog_probability_ci"] = [finite(st.get("clog_probability_per_grain_lower")),
                                      finite(st.get("clog_probability_per_grain_upper"))]
        rows.append((row, st, res))
        if n >= 2 and st and st["mean_size"] > 0 and st["size_sd"] > 0:
            groups.setdefault((o["engine"], o["big_mass_fraction"]), []).append(
                (o["d_over_dm"], st["mean_size"], st["size_sd"] / math.sqrt(n)))
    fits = []
    for (engine, xb), pts in sorted(groups.items()):
        fj = {"engine": engine, "big_mass_fraction": xb, "points": len(pts)}
        if len(pts) >= 3:
            fj["power_law"], fj["exponential"] = fit_laws(pts)
        fits.append(fj)
    return rows, fits


def close(a, b, rel=1e-8, absolute=0.0):
    nan = lambda v: v is None or (isinstance(v, float) and math.isnan(v))
    if nan(a) or nan(b):
        return nan(a) and nan(b)
    if isinstance(a, bool) or isinstance(b, bool) or isinstance(a, str):
        return a == b
    if isinstance(a, list):
        return len(a) == len(b) and all(close(x, y, rel, absolute) for x, y in zip(a, b))
    return abs(a - b) <= max(rel * max(abs(a), abs(b)), absolute)


def recounted(study):
    """Every run of the study recounted in place."""
    j = json.load(open(os.path.join(HERE, study, "clogging_study.json")))
    return all("recounted" in json.load(open(os.path.join(HERE, study, r["name"], "results.json"))) for r in j["rows"])


def check(study):
    """The sizes the runs hold must give the committed clogging_study.json, written by the
    C++ (hopper clog-study): the Python is the C++. Before the recount these are the old
    sizes; after --in-place and run_study.sh's regeneration, the whole ones."""
    old = json.load(open(os.path.join(HERE, study, "clogging_study.json")))
    rows, fits = study_rows(study, lambda m, rec: m["extra"]["avalanche_sizes"])
    bad = []
    keys = ["mean_size", "mean_size_ci", "mean_size_stderr", "rel_error", "tail_scale", "tail_scale_err",
            "clog_probability_per_grain", "clog_probability_ci"]
    for (row, _, _), o in zip(rows, old["rows"]):
        bad += [f"{study}/{o['name']}.{k}: {row[k]} != {o[k]}" for k in keys if not close(row[k], o[k])]
    for f, o in zip(fits, old["fits"]):
        for law in ("power_law", "exponential"):
            for k, v in o.get(law, {}).items():
                # The golden section over R_c stops on a flat chi2 (rounding decides the last
                # digits): the power law to 1e-5, its A (1e14-1e23 where R_c runs far out) to
                # 1e-4; chi2 of an exact 3-point fit is rounding (1e-27).
                tol = 1e-8 if law != "power_law" else 1e-4 if k in ("a", "a_err") else 1e-5
                if not close(f[law][k], v, tol, 1e-12 if k == "chi2" else 0.0):
                    bad.append(f"{study} {o['engine']} xb {o['big_mass_fraction']} {law}.{k}: {f[law][k]} != {v}")
    return bad


def dump(obj, path):
    """As the C++ writes our JSON: sorted keys, one-space indent (nlohmann's dump(1))."""
    with open(path + ".tmp", "w") as f:
        f.write(json.dumps(obj, indent=1, sort_keys=True) + "\n")
    os.replace(path + ".tmp", path)


def recount_clogging(r, row, st):
    """results r with clogging's sizes and statistics whole (once: a recounted file is kept)."""
    m = r["measurements"]["clogging"]
    m["extra"]["avalanche_sizes"] = row["avalanche_sizes"]
    for av in m["extra"]["avalanches"]:
        av["size"] += av["transient_grains"]
    if st:
        m["extra"]["survival"] = st["survival"]
        m["values"].update({k: v for k, v in st.items() if k != "survival"})


def recount_in_place(study, rows):
    """Rewrites the committed runs of data/clogging/<study>/ with whole sizes and the
    "recounted" provenance; the fields measurement stays (its fields.bin is not committed:
    compare_engines.sh drops it). A run already recounted is left as it is. The study's
    clogging_study.json/.md are the C++'s: run_study.sh with O= a copy regenerates them
    (recount_in_place.sh), and a second --in-place adds the provenance to the json."""
    for row, st, res in rows:
        f = os.path.join(HERE, study, row["name"], "results.json")
        if "recounted" not in res:
            r = copy.deepcopy(res)
            recount_clogging(r, row, st)
            r["recounted"] = dict(PROVENANCE)
            dump(r, f)
    f = os.path.join(HERE, study, "clogging_study.json")
    j = json.load(open(f))
    if "recounted" not in j and all("recounted" in res for _, _, res in rows):
        j.pop("recount", None)
        if all(r["avalanche_sizes"] == row["avalanche_sizes"] for r, (row, _, _) in zip(j["rows"], rows)):
            j["recounted"] = dict(PROVENANCE, how="regenerated by hopper clog-study from the recounted runs")
            dump(j, f)


def fmt_ci(st):
    return f"{st['mean_size']:.1f} [{st['mean_size_ci_lower']:.1f}, {st['mean_size_ci_upper']:.1f}]"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("studies", nargs="*", default=STUDIES)
    ap.add_argument("--check", action="store_true", help="first reproduce the committed numbers from the old sizes")
    ap.add_argument("--write", metavar="OUT", help="write the recounted study files and results under OUT")
    ap.add_argument("--in-place", action="store_true",
                    help="rewrite the committed runs with whole sizes and a \"recounted\" provenance (once)")
    a = ap.parse_args()
    if a.check:
        bad = [b for s in a.studies for b in check(s)]
        if bad:
            print("\n".join(bad[:20]), file=sys.stderr)
            sys.exit(f"--check: {len(bad)} numbers differ from the committed clogging_study.json")
        which = "whole (recounted)" if all(recounted(s) for s in a.studies) else "old"
        print(f"--check: the runs' {which} sizes reproduce every <s>, CI, tail, p_clog and fit of {len(a.studies)} "
              "committed clogging_study.json (1e-8 relative; the power law 1e-5, its A 1e-4)\n")
    print("| study | run | D/d | n | <s> old [95 % CI] | <s> whole [95 % CI] | change | size-0 (old) | "
          "rel. half-width old / whole | stopped at / whole stop at n | tail s_tail old / whole | p_clog old / whole |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    all_fits = {}
    for study in a.studies:
        old_rows, old_fits = study_rows(study, old_sizes)
        rows, fits = study_rows(study, whole_sizes)
        all_fits[study] = (old_fits, fits)
        for (row, st, res), (_, so, _) in zip(rows, old_rows):
            n = len(row["avalanche_sizes"])
            if not st:
                print(f"| {study} | {row['name']} | {row['d_over_dm']:g} | {n} | - | - | - | - | - | "
                      f"{row['stopped_at']} / - | - | - |")
                continue
            zeros = sum(1 for s in old_sizes(res["measurements"]["clogging"], "recounted" in res) if s == 0)
            tail = lambda d: f"{d['tail_scale']:.1f}" if "tail_scale" in d else "-"
            print(f"| {study} | {row['name']} | {row['d_over_dm']:g} | {n} | {fmt_ci(so)} | {fmt_ci(st)} | "
                  f"{100 * (st['mean_size'] / so['mean_size'] - 1):+.0f} % | {zeros} | "
                  f"{100 * so['mean_size_rel_error']:.0f} / {100 * st['mean_size_rel_error']:.0f} % | "
                  f"{row['stopped_at']} / {stop_at(row['avalanche_sizes'], res) or '-'} | {tail(so)} / {tail(st)} | {so['clog_probability_per_grain']:.3g} / "
                  f"{st['clog_probability_per_grain']:.3g} |")
        if a.in_place:
            recount_in_place(study, rows)
        if a.write:
            d = os.path.join(a.write, study)
            os.makedirs(d, exist_ok=True)
            for row, st, res in rows:
                r = copy.deepcopy(res)
                r["measurements"].pop("fields", None)  # its fields.bin is not committed; not a clogging number
                if "recounted" not in r:
                    recount_clogging(r, row, st)
                os.makedirs(os.path.join(d, row["name"]), exist_ok=True)
                json.dump(r, open(os.path.join(d, row["name"], "results.json"), "w"), indent=1)
            out = {"rows": [r for r, _, _ in rows], "fits": fits,
                   "recount": "sizes recounted whole (issue 23) by data/clogging/recount_avalanches.py; "
                              "stopped_at is the run's own (evaluated on the old sizes)"}
            json.dump(out, open(os.path.join(d, "clogging_study.json"), "w"), indent=1)
    print("\n| study | engine | X_B | points | power law R_c, gamma, chi2/ndf (p): old -> whole | "
          "exp(a R^2) a, chi2/ndf (p): old -> whole |")
    print("| --- | --- | --- | --- | --- | --- |")
    for study, (of, nf) in all_fits.items():
        for o, f in zip(of, nf):
            if "power_law" not in f:
                continue
            pl = lambda p: (f"{p['r_c']:.2f} +- {p['r_c_err']:.2f}, {p['gamma']:.2f} +- {p['gamma_err']:.2f}, "
                            f"{p['chi2']:.2f}/{p['ndf']} ({p['p_value']:.2g})" + (" at bound" if p["r_c_at_bound"] else ""))
            ex = lambda e: f"{e['a']:.3f} +- {e['a_err']:.3f}, {e['chi2']:.2f}/{e['ndf']} ({e['p_value']:.2g})"
            print(f"| {study} | {f['engine']} | {f['big_mass_fraction']:g} | {f['points']} | "
                  f"{pl(o['power_law'])} -> {pl(f['power_law'])} | {ex(o['exponential'])} -> {ex(f['exponential'])} |")


if __name__ == "__main__":
    main()
