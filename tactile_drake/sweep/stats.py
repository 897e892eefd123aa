"""Intervals and tests for success rates (scipy.stats): Wilson intervals, the exact
McNemar test and a bootstrap interval for paired differences, success per parameter bin."""

import numpy as np
from scipy import stats

CONFIDENCE = 0.95


def wilson_interval(successes, trials, confidence=CONFIDENCE):
    """(low, high) Wilson score interval of a success rate; (nan, nan) for no trials."""
    if trials == 0:
        return (float("nan"), float("nan"))
    ci = stats.binomtest(int(successes), int(trials)).proportion_ci(
        confidence_level=confidence, method="wilson")
    return (float(ci.low), float(ci.high))


def mcnemar_exact(a, b):
    """Paired comparison of two variants' outcomes on the same trials (bool arrays):
    dict with the discordant counts (a only, b only) and the exact two-sided McNemar
    p-value (a binomial test on the discordant pairs)."""
    a, b = np.asarray(a, bool), np.asarray(b, bool)
    a_only, b_only = int(np.sum(a & ~b)), int(np.sum(~a & b))
    n = a_only + b_only
    p = 1.0 if n == 0 else float(stats.binomtest(a_only, n, 0.5).pvalue)
    return {"a_only": a_only, "b_only": b_only, "p_value": p}


def paired_difference_interval(a, b, confidence=CONFIDENCE, seed=0):
    """(mean(a - b), low, high): the success-rate difference of paired outcomes with a
    percentile bootstrap interval over trials (seeded, so reports are reproducible)."""
    d = np.asarray(a, float) - np.asarray(b, float)
    if d.size == 0:
        return (float("nan"),) * 3
    if np.all(d == d[0]):
        return (float(d[0]),) * 3
    res = stats.bootstrap((d,), np.mean, confidence_level=confidence, method="percentile",
                          random_state=np.random.default_rng(seed), n_resamples=4999)
    return (float(d.mean()), float(res.confidence_interval.low),
            float(res.confidence_interval.high))


def binned_success(values, success, bins=5):
    """Success per bin of a numeric parameter: list of dicts (low, high, n, successes,
    rate, ci_low, ci_high) over `bins` equal-width bins of the values' range."""
    values, success = np.asarray(values, float), np.asarray(success, bool)
    if values.size == 0:
        return []
    lo, hi = float(values.min()), float(values.max())
    edges = np.linspace(lo, hi, bins + 1) if hi > lo else np.array([lo, hi])
    index = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, len(edges) - 2)
    rows = []
    for k in range(len(edges) - 1):
        in_bin = index == k
        n, s = int(in_bin.sum()), int(success[in_bin].sum())
        low, high = wilson_interval(s, n)
        rows.append({"low": float(edges[k]), "high": float(edges[k + 1]), "n": n,
                     "successes": s, "rate": s / n if n else float("nan"),
                     "ci_low": low, "ci_high": high})
    return rows
