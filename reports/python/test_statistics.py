"""The report's statistics against independent implementations, on the same data.

A small sweep (scripts/quick.toml with 20 trials a cell) is run, reported and compared by the
`lockbox` binary; its trials.csv is then read with pandas and every number of `lockbox compare
--csv`, `report/summary.csv`, `report/comparison.csv` and `report/profiles.csv` recomputed:

- Wilson intervals, McNemar's exact test and the sign test against `scipy.stats.binomtest`;
  the Wilcoxon signed-rank test against `scipy.stats.wilcoxon` (exact without ties, the normal
  approximation past 50 differences) or, with tied differences, against an exact
  sign-flipping `scipy.stats.permutation_test`; Student-t intervals against `scipy.stats.t`;
  Holm's correction against the definition written out here;
- the IQM of normalised scores and the probability of improvement against `rliable.metrics`
  (rliable's bootstrap module does not import beside pandas 3 — its `arch` dependency fails —
  so the stratified bootstrap intervals and the performance profiles are checked against a
  reference implementation written below, with numpy's generator: the same estimator, other
  random draws, so the intervals agree to a tolerance and the point values exactly).

Run by .ci/run: `LOCKBOX=target/release/lockbox python -m pytest reports/python`.
"""

import math
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from rliable import metrics as rly
from scipy import stats

REPO = Path(__file__).resolve().parents[2]
LOCKBOX = os.environ.get("LOCKBOX", str(REPO / "target" / "release" / "lockbox"))

# Pairs of strategies compared: close ones, far ones, and one that often does not open the box.
PAIRS = [("maxce", "expert"), ("random", "maxce"), ("minent", "maxce2")]
METRICS = ["kl_truth", "correct", "classified", "entropy"]
STEPS = 30


def lockbox(*args):
    done = subprocess.run([LOCKBOX, *args], cwd=REPO, capture_output=True, text=True)
    assert done.returncode == 0, f"lockbox {' '.join(args)}:\n{done.stderr}"
    return done.stdout


@pytest.fixture(scope="session")
def made(tmp_path_factory):
    """The sweep's folder (with its report) and every comparison CSV, by (a, b, scope)."""
    root = tmp_path_factory.mktemp("statistics")
    text = (REPO / "scripts" / "quick.toml").read_text().replace('"../', f'"{REPO}/')
    text = re.sub(r"(?m)^trials = .*$", "trials = 20", text)
    (root / "sweep.toml").write_text(text)
    results = root / "results"
    lockbox("sweep", str(root / "sweep.toml"), "--out", str(results))
    lockbox("report", str(results))
    compared = {}
    for a, b in PAIRS:
        for scope in [None, "robot"]:
            path = root / f"{a}-{b}-{scope or 'all'}.csv"
            extra = ["--lockbox", scope] if scope else []
            lockbox("compare", str(results), a, b, "--metric", ",".join(METRICS), "--csv", str(path), *extra)
            compared[(a, b, scope)] = pd.read_csv(path)
    return {"results": results, "compared": compared}


def trials(made):
    return pd.read_csv(made["results"] / "trials.csv")


def steps_of(frame):
    """Steps to open, +inf for a trial that did not open the box."""
    return frame["steps_to_open"].where(frame["solved"], math.inf).astype(float)


def paired(table, prior, a, b, lockbox_name=None):
    """The trials of a and b on the same lockbox, prior and index, in a's order."""
    t = table[table["prior"] == prior]
    if lockbox_name:
        t = t[t["lockbox"] == lockbox_name]
    left = t[t["strategy"] == a].set_index(["lockbox", "trial"])
    right = t[t["strategy"] == b].set_index(["lockbox", "trial"])
    return left.add_suffix("_a").join(right.add_suffix("_b"), how="inner")


def close(ours, theirs, rel=1e-9, abs_=1e-12):
    if math.isinf(theirs) or math.isinf(ours):
        return ours == theirs
    return ours == pytest.approx(theirs, rel=rel, abs=abs_)


def wilson(k, n):
    ci = stats.binomtest(int(k), int(n)).proportion_ci(0.95, method="wilson")
    return ci.low, ci.high


def t_interval(values):
    values = np.asarray(values, float)
    mean = values.mean()
    half = stats.t.ppf(0.975, len(values) - 1) * values.std(ddof=1) / math.sqrt(len(values))
    return mean, mean - half, mean + half


def same_band(mean, low, high, values):
    """The report's Student-t band against scipy's: its quantile is a table to 30 degrees of
    freedom and the Cornish–Fisher expansion beyond, within 1e-5 (reports/README.md)."""
    theirs, lo, hi = t_interval(values)
    half = (hi - lo) / 2
    return (close(mean, theirs, rel=1e-12) and abs((high - low) / 2 - half) <= 1e-5 * half
            and close((high + low) / 2, theirs, rel=1e-9, abs_=1e-12))


def holm(p):
    """Holm's step-down adjustment, from its definition."""
    order = np.argsort(p, kind="stable")
    adjusted, running = np.empty(len(p)), 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(p) - rank) * p[i]))
        adjusted[i] = running
    return adjusted


def signed_rank_p(d):
    """The two-sided signed-rank p-value of non-zero differences `d`, by scipy."""
    n = len(d)
    ties = len(np.unique(np.abs(d))) < n
    if n > 50:
        return stats.wilcoxon(d, method="asymptotic", correction=False).pvalue, 1e-9, "normal"
    if not ties:
        return stats.wilcoxon(d, method="exact").pvalue, 1e-9, "exact"
    ranks = stats.rankdata(np.abs(d))

    def w_plus(x, axis=-1):
        return np.sum(np.where(x > 0, ranks, 0.0), axis=axis)

    exact = 2**n <= 100_000
    test = stats.permutation_test(
        (d,), w_plus, permutation_type="samples", vectorized=True,
        n_resamples=np.inf if exact else 100_000, rng=np.random.default_rng(7),
    )
    # An exact enumeration agrees to rounding; a sampled one to its Monte Carlo error.
    return test.pvalue, 1e-9 if exact else 0.02, "ties"


def test_the_summary_tables_intervals_are_wilsons_and_students(made):
    summary = pd.read_csv(made["results"] / "report" / "summary.csv")
    table = trials(made)
    for _, row in summary.iterrows():
        lo, hi = wilson(row["solved"], row["trials"])
        assert close(row["success_rate_low"], lo) and close(row["success_rate_high"], hi)
        cell = table[(table["prior"] == row["prior"]) & (table["strategy"] == row["strategy"])]
        for column in ["final_correct", "final_classified"]:
            assert same_band(row[column], row[f"{column}_low"], row[f"{column}_high"], cell[column])
        assert row["median_steps_to_open"] == np.median(steps_of(cell))
        assert row["median_steps_to_open_low"] <= row["median_steps_to_open"] <= row["median_steps_to_open_high"]


def test_paired_tests_match_scipy(made):
    table = trials(made)
    checked = {"mcnemar_exact": 0, "sign": 0, "wilcoxon_exact": 0, "wilcoxon_normal": 0,
               "exact": 0, "normal": 0, "ties": 0}
    for (a, b, scope), frame in made["compared"].items():
        for prior, rows in frame.groupby("prior", sort=False):
            pairs = paired(table, prior, a, b, scope)
            by = rows.set_index("measure")
            assert (by["pairs"] == len(pairs)).all()

            # Success: the discordant pairs and McNemar's exact test.
            s = by.loc["success_rate"]
            only_a = int((pairs["solved_a"] & ~pairs["solved_b"]).sum())
            only_b = int((pairs["solved_b"] & ~pairs["solved_a"]).sum())
            assert (s["positive"], s["negative"]) == (only_a, only_b)
            expected = stats.binomtest(only_a, only_a + only_b, 0.5).pvalue if only_a + only_b else 1.0
            assert close(s["p"], expected)
            lo, hi = wilson(pairs["solved_a"].sum(), len(pairs))
            assert close(s["a_low"], lo) and close(s["a_high"], hi)
            assert close(s["difference"], pairs["solved_a"].mean() - pairs["solved_b"].mean())
            checked["mcnemar_exact"] += 1

            # Steps to open: the sign test on a − b, unsolved as +inf and two unsolved tied.
            st = by.loc["steps_to_open"]
            sa = pairs["steps_to_open_a"].where(pairs["solved_a"], math.inf).astype(float)
            sb = pairs["steps_to_open_b"].where(pairs["solved_b"], math.inf).astype(float)
            more, fewer = int((sa > sb).sum()), int((sa < sb).sum())
            assert (st["positive"], st["negative"]) == (more, fewer)
            expected = stats.binomtest(more, more + fewer, 0.5).pvalue if more + fewer else 1.0
            assert close(st["p"], expected)
            assert st["a_value"] == np.median(sa) and st["b_value"] == np.median(sb)
            checked["sign"] += 1

            # Final metrics: Student t on the differences, Wilcoxon on the non-zero ones.
            for metric in METRICS:
                m = by.loc[f"final_{metric}"]
                d = (pairs[f"final_{metric}_a"] - pairs[f"final_{metric}_b"]).to_numpy(float)
                d = d[np.isfinite(d)]
                assert m["left_out"] == len(pairs) - len(d)
                if len(d) > 1 and d.std() > 0:
                    assert same_band(m["difference"], m["difference_low"], m["difference_high"], d)
                nonzero = d[d != 0]
                if len(nonzero) == 0:
                    assert m["p"] == 1.0
                    continue
                ranks = stats.rankdata(np.abs(nonzero))
                assert close(m["statistic"], ranks[nonzero > 0].sum(), rel=1e-12)
                expected, tolerance, kind = signed_rank_p(nonzero)
                checked[kind] += 1
                within = pytest.approx(expected, rel=1e-9, abs=1e-15) if tolerance < 1e-6 else pytest.approx(expected, abs=tolerance)
                assert m["p"] == within, (a, b, scope, prior, metric, len(nonzero))
                assert m["test"] == ("wilcoxon_normal" if len(nonzero) > 50 else "wilcoxon_exact")
                checked[m["test"]] += 1

            # Holm over the prior's tests, in the order printed.
            tested = rows[rows["p"].notna()]
            assert np.allclose(tested["p_holm"], holm(tested["p"].to_numpy()), rtol=1e-12, atol=0)
    assert all(checked.values()), checked


def scores_matrix(table, prior, strategy, value):
    """runs × lockboxes of `value(trials)`, lockboxes in trials.csv order (rliable's shape)."""
    boxes = list(dict.fromkeys(table["lockbox"]))
    cells = [value(table[(table["prior"] == prior) & (table["strategy"] == strategy) & (table["lockbox"] == box)])
             for box in boxes]
    return np.column_stack(cells)


def normalised(table, prior):
    """A trial's normalised score: the oracle's median steps on its box over its own (0 unsolved)."""
    reference = {
        box: np.median(steps_of(group))
        for box, group in table[(table["prior"] == prior) & (table["strategy"] == "oracle")].groupby("lockbox")
    }

    def score(frame):
        s = steps_of(frame).to_numpy()
        r = reference[frame["lockbox"].iloc[0]]
        return np.where(np.isfinite(s), r / s, 0.0)

    return score


def stratified(matrices, statistic, rng, reps=2000):
    """The 95% percentile interval of `statistic` over resamples of each column (a lockbox's
    trials) within itself, each matrix on its own draws (rliable's stratified bootstrap)."""
    values = []
    for _ in range(reps):
        drawn = [m[rng.integers(0, m.shape[0], size=m.shape), np.arange(m.shape[1])] for m in matrices]
        values.append(statistic(*drawn))
    return np.percentile(values, [2.5, 97.5])


def test_aggregates_match_rliable(made):
    table = trials(made)
    comparison = pd.read_csv(made["results"] / "report" / "comparison.csv")
    rng = np.random.default_rng(1)
    strategies = [s for s in dict.fromkeys(table["strategy"]) if s != "oracle"]
    checked = 0
    for prior in dict.fromkeys(table["prior"]):
        score = normalised(table, prior)
        # Lower steps are better; rliable wants higher scores, so −steps, unsolved below all.
        minus_steps = lambda f: -steps_of(f).replace(math.inf, STEPS + 1).to_numpy()
        for x in strategies:
            iqm = comparison[(comparison["prior"] == prior) & (comparison["statistic"] == "iqm_normalised_score")
                             & (comparison["strategy"] == x)].iloc[0]
            matrix = scores_matrix(table, prior, x, score)
            assert close(iqm["value"], rly.aggregate_iqm(matrix), rel=1e-12)
            lo, hi = stratified([matrix], rly.aggregate_iqm, rng, reps=400)
            assert abs(iqm["low"] - lo) < 0.04 and abs(iqm["high"] - hi) < 0.04, (prior, x, iqm, lo, hi)
            for y in strategies[strategies.index(x) + 1:]:
                poi = comparison[(comparison["prior"] == prior) & (comparison["statistic"] == "probability_of_improvement")
                                 & (comparison["strategy"] == x) & (comparison["other"] == y)].iloc[0]
                mx, my = scores_matrix(table, prior, x, minus_steps), scores_matrix(table, prior, y, minus_steps)
                assert close(poi["value"], rly.probability_of_improvement(mx, my), rel=1e-12)
                checked += 1
                # The intervals of the pairs with expert (rliable's Mann–Whitney per box is
                # slow in a loop of resamples: a few pairs keep the test cheap).
                if "expert" in (x, y):
                    lo, hi = stratified([mx, my], rly.probability_of_improvement, rng, reps=300)
                    assert abs(poi["low"] - lo) < 0.05 and abs(poi["high"] - hi) < 0.05, (prior, x, y, poi, lo, hi)
    assert checked == 2 * 15


def test_performance_profiles_are_fractions_of_trials_per_box(made):
    table = trials(made)
    profiles = pd.read_csv(made["results"] / "report" / "profiles.csv")
    for (prior, measure, strategy), rows in profiles.groupby(["prior", "measure", "strategy"], sort=False):
        cell = table[(table["prior"] == prior) & (table["strategy"] == strategy)]
        value = steps_of(cell) if measure == "steps_to_open" else cell["final_kl_truth"].astype(float)
        # The mean over lockboxes of each box's fraction of trials at most x.
        frame = pd.DataFrame({"box": cell["lockbox"].to_numpy(), "v": value.to_numpy()})
        for _, row in rows.iterrows():
            expected = frame.groupby("box", sort=False)["v"].apply(lambda v: (v <= row["threshold"]).mean()).mean()
            assert close(row["fraction"], expected, rel=1e-12)
            assert 0 <= row["low"] <= row["high"] <= 1
    # With as many trials on every box, the mean of the boxes' fractions is rliable's pooled
    # fraction of runs whose score (−steps) exceeds τ = −x − ½.
    steps_rows = profiles[(profiles["measure"] == "steps_to_open") & (profiles["strategy"] == "maxce")
                          & (profiles["prior"] == "uniform")]
    matrix = scores_matrix(table, "uniform", "maxce", lambda f: -steps_of(f).replace(math.inf, STEPS + 1).to_numpy())
    for _, row in steps_rows.iterrows():
        tau = -row["threshold"] - 0.5
        assert close(row["fraction"], (matrix > tau).mean(), rel=1e-12)
