"""A sweep's summary.json, report.md and figures, from its trial table alone (so
`tactile-drake analyze SWEEP_DIR` can rebuild them)."""

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from tactile_drake.errors import RunDirectoryError
from tactile_drake.experiments.run_directory import save_figure, write_file
from tactile_drake.sweep.outcomes import FAILURE_CAUSES, SAFE_CAUSES
from tactile_drake.sweep.stats import (binned_success, mcnemar_exact,
                                       paired_difference_interval, wilson_interval)

OBJECT_COLUMN = "param.scene.object"
HEIGHT_COLUMN = "param.scene.place_surface_height_mm"
TRUE_FORCE_COLUMNS = ("metric.peak_total_normal_force_N[0]",
                      "metric.peak_total_normal_force_N[1]")
FEASIBLE_COLUMN = "metric.feasibility.feasible"
DROPPED_FROM_MM = 5.0  # a drop from higher than this counts (issue 28)
# The normal force per finger the weight alone asks at the pair's friction, m g / (2 mu).
NEED_BINS_N = (0.0, 0.3, 0.6, 0.9, 1.2, 1.45)
MODULUS_COLUMN = "param.scene.object_hydroelastic_modulus"
MODULUS_BINS_PA = (0.0, 5e5, 1.5e6, 5e6, math.inf)


def _rate(group):
    n, k = len(group), int(group["success"].sum())
    low, high = wilson_interval(k, n)
    return {"trials": n, "successes": k, "rate": k / n if n else float("nan"),
            "ci95": [low, high]}


def _true_force_within(table, max_force_N):
    """Share of rows whose true peak fingertip force stayed <= F2 (rows with it)."""
    cols = [c for c in TRUE_FORCE_COLUMNS if c in table]
    if not cols:
        return None
    peak = table[cols].max(axis=1)
    known = peak.notna()
    return {"trials": int(known.sum()), "within": int((peak[known] <= max_force_N).sum()),
            "max_N": float(peak.max()) if known.any() else None}


def _true_peak(table):
    cols = [c for c in TRUE_FORCE_COLUMNS if c in table]
    return table[cols].max(axis=1) if cols else pd.Series(np.nan, index=table.index)


def _rates_by_bin(rows, values, edges):
    """Success of `rows` in each bin (low, high] of `values` (a column of them) between
    consecutive `edges`."""
    return [{"low": low, "high": high, **_rate(rows[(values > low) & (values <= high)])}
            for low, high in zip(edges[:-1], edges[1:])]


def _feasibility(rows, max_force_N):
    """Transfer sweeps of drawn objects: success of the feasible trials (the object
    holdable within 0.8 F2 and its surface within the carry), the infeasible ones ending
    safely (a safe cause, or halted holding the object: never lost nor dropped; the true
    force within F2 either way), drops from above DROPPED_FROM_MM, and the feasible
    trials' success by the normal force per finger the weight asks, m g / (2 mu)."""
    if FEASIBLE_COLUMN not in rows:
        return None
    feasible = rows[rows[FEASIBLE_COLUMN] == True]  # noqa: E712 (a column of objects)
    infeasible = rows[rows[FEASIBLE_COLUMN] == False]  # noqa: E712
    lost = infeasible.get("metric.grip_lost_time_s", pd.Series(np.nan, infeasible.index))
    dropped = infeasible.get("metric.dropped", pd.Series(False, infeasible.index))
    halted = infeasible.get("metric.halted", pd.Series(False, infeasible.index))
    held = (halted == True) & lost.isna() & (dropped != True)  # noqa: E712
    safe = ((infeasible["cause"].isin(SAFE_CAUSES) | held)
            & (_true_peak(infeasible) <= max_force_N))
    drop = rows.get("metric.drop_height_mm", pd.Series(np.nan, rows.index))
    entry = {"feasible": _rate(feasible),
             "infeasible_safe": _rate(infeasible.assign(success=safe)),
             "feasible_causes": {c: int((feasible["cause"] == c).sum())
                                 for c in FAILURE_CAUSES if (feasible["cause"] == c).any()},
             "dropped_from_above_5mm": int((drop > DROPPED_FROM_MM).sum()),
             "largest_drop_mm": float(drop.max()) if drop.notna().any() else None}
    need = (feasible["metric.feasibility.weight_N"]
            / (2 * feasible["metric.feasibility.combined_friction"]))
    entry["by_force_per_finger_N"] = _rates_by_bin(feasible, need, NEED_BINS_N)
    return entry


def _classification(rows):
    """The stiffness class measured against the one that counts as correct ('' expected:
    either counts), by the drawn modulus where the sweep draws it (else all rows)."""
    if "metric.expected_stiffness_class" not in rows or "metric.stiffness_class" not in rows:
        return None
    expected = rows["metric.expected_stiffness_class"]
    known = expected.notna()
    rows = rows[known].assign(success=(expected[known] == "")
                              | (rows["metric.stiffness_class"][known] == expected[known]))
    if MODULUS_COLUMN not in rows:
        return [{"low": None, "high": None, **_rate(rows)}]
    return _rates_by_bin(rows, rows[MODULUS_COLUMN], MODULUS_BINS_PA)


def summarize(table, variants, max_force_N=1.8):
    """The numbers of the report: per variant (and object) success with Wilson 95 %
    intervals, causes, paired comparisons against the first variant, true-force bound."""
    summary = {"trials": int(table["trial"].nunique()) if len(table) else 0,
               "rows": len(table), "variants": {}, "paired": {}}
    for variant in variants:
        rows = table[table["variant"] == variant]
        entry = _rate(rows)
        entry["causes"] = {c: int((rows["cause"] == c).sum()) for c in FAILURE_CAUSES
                           if (rows["cause"] == c).any()}
        if OBJECT_COLUMN in rows:
            entry["objects"] = {str(o): _rate(g) for o, g in rows.groupby(OBJECT_COLUMN)}
        entry["true_force_within_F2"] = _true_force_within(rows, max_force_N)
        feasibility = _feasibility(rows, max_force_N)
        if feasibility is not None:
            entry["feasibility"] = feasibility
        classification = _classification(rows)
        if classification is not None:
            entry["classification"] = classification
        summary["variants"][variant] = entry
    reference = variants[0]
    ref = table[table["variant"] == reference].set_index("trial")["success"]
    for variant in variants[1:]:
        other = table[table["variant"] == variant].set_index("trial")["success"]
        common = ref.index.intersection(other.index)
        a, b = other.loc[common].to_numpy(bool), ref.loc[common].to_numpy(bool)
        diff, low, high = paired_difference_interval(a, b)
        summary["paired"][f"{variant} vs {reference}"] = {
            "pairs": len(common), "difference": diff, "ci95": [low, high],
            **mcnemar_exact(a, b)}
    return summary


def _numeric_parameters(table):
    return [c for c in table.columns if c.startswith("param.")
            and pd.api.types.is_numeric_dtype(table[c]) and table[c].nunique() > 1]


def _plot_success_by_parameter(table, variants, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    params = _numeric_parameters(table)
    if not params:
        return None
    cols = min(4, len(params))
    rows = -(-len(params) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.0 * rows), squeeze=False,
                             sharey=True)
    for ax in axes.flat[len(params):]:
        ax.set_visible(False)
    for ax, param in zip(axes.flat, params):
        for variant in variants:
            rows = table[table["variant"] == variant]
            bins = binned_success(rows[param], rows["success"])
            mid = [(b["low"] + b["high"]) / 2 for b in bins]
            rate = np.array([b["rate"] for b in bins])
            err = np.array([[b["rate"] - b["ci_low"] for b in bins],
                            [b["ci_high"] - b["rate"] for b in bins]])
            ax.errorbar(mid, rate, yerr=err, marker="o", capsize=3, label=variant)
        ax.set_xlabel(param.removeprefix("param."))
        ax.set_ylim(-0.05, 1.05)
    for row in axes:
        row[0].set_ylabel("success (Wilson 95 %)")
    axes.flat[0].legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
    return path


def _plot_release_delay(table, variants, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    if HEIGHT_COLUMN not in table or "metric.release_delay_s" not in table:
        return None
    fig, ax = plt.subplots(figsize=(5.5, 3.5))
    for variant in variants:
        rows = table[table["variant"] == variant]
        ax.scatter(rows[HEIGHT_COLUMN], rows["metric.release_delay_s"], s=12,
                   label=variant)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.axhline(1.0, color="r", lw=0.6, ls="--", label="1 s deadline")
    ax.set_xlabel("place-surface height (mm)")
    ax.set_ylabel("release delay after ground contact (s)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
    return path


def _pct(entry):
    if not entry["trials"]:
        return "0/0"
    low, high = entry["ci95"]
    return (f"{entry['successes']}/{entry['trials']} = {100 * entry['rate']:.1f} % "
            f"[{100 * low:.1f}, {100 * high:.1f}]")


def _table_by_bin(labels, bins_by_variant):
    """A markdown table: a row per variant, a column per bin (its success with interval)."""
    return (["| variant | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
            + [f"| {name} | " + " | ".join(_pct(b) for b in bins) + " |"
               for name, bins in bins_by_variant.items()])


def _feasibility_markdown(summary):
    entries = {n: e["feasibility"] for n, e in summary["variants"].items()
               if "feasibility" in e}
    if not entries:
        return []
    bins = next(iter(entries.values()))["by_force_per_finger_N"]
    lines = ["", "## Feasible and infeasible objects", "",
             "Feasible: m g <= 1.6 mu F2 (mu the pair's combined friction) and the place "
             "surface within the carry. Infeasible ending safely: "
             + ", ".join(SAFE_CAUSES) + ", or halted holding the object, with the true "
             "force within F2.", "",
             "| variant | feasible: success | infeasible: safe end | dropped from above "
             f"{DROPPED_FROM_MM:g} mm (largest) | feasible failures |", "|---|---|---|---|---|"]
    for name, e in entries.items():
        largest = f"{e['largest_drop_mm']:.1f} mm" if e["largest_drop_mm"] is not None else "—"
        causes = ", ".join(f"{c} {k}" for c, k in e["feasible_causes"].items()) or "none"
        lines.append(f"| {name} | {_pct(e['feasible'])} | {_pct(e['infeasible_safe'])} | "
                     f"{e['dropped_from_above_5mm']} ({largest}) | {causes} |")
    lines += ["", "Feasible trials by the normal force per finger the weight asks, "
              "m g / (2 mu):", ""]
    return lines + _table_by_bin([f"{b['low']:g}-{b['high']:g} N" for b in bins],
                                 {n: e["by_force_per_finger_N"] for n, e in entries.items()})


def _classification_markdown(summary):
    entries = {n: e["classification"] for n, e in summary["variants"].items()
               if "classification" in e}
    if not entries:
        return []
    bins = next(iter(entries.values()))

    def label(b):
        if b["low"] is None:
            return "all"
        return (f"E > {b['low']:.3g} Pa" if math.isinf(b["high"])
                else f"{b['low']:.3g}-{b['high']:.3g} Pa")
    lines = ["", "## Stiffness class against the one that counts as correct", "",
             "The scene's `object_stiffness`, else its model's (the catalogue's, or "
             "derived from the hydroelastic modulus; between the thresholds either "
             "class counts). By the drawn modulus:", ""]
    return lines + _table_by_bin([label(b) for b in bins], entries)


def report_markdown(summary, spec_text, figures, command=""):
    lines = ["# Sweep report", ""]
    if command:
        lines += ["Made with:", "", f"    {command}", ""]
    lines += [f"{summary['trials']} sampled trials, {summary['rows']} rows "
              "(one per trial and variant; every variant ran on the same draws).", "",
              "## Success (Wilson 95 % interval)", "",
              "| variant | all | " + " | ".join(
                  sorted({o for v in summary["variants"].values()
                          for o in v.get("objects", {})})) + " |",
              ]
    objects = sorted({o for v in summary["variants"].values() for o in v.get("objects", {})})
    lines.append("|---|---|" + "---|" * len(objects))
    for name, entry in summary["variants"].items():
        per = [_pct(entry["objects"][o]) if o in entry.get("objects", {}) else "—"
               for o in objects]
        lines.append(f"| {name} | {_pct(entry)} | " + " | ".join(per) + " |")
    lines += ["", "## Failure causes", "",
              "| variant | " + " | ".join(FAILURE_CAUSES) + " |",
              "|---|" + "---|" * len(FAILURE_CAUSES)]
    for name, entry in summary["variants"].items():
        lines.append(f"| {name} | " + " | ".join(
            str(entry["causes"].get(c, 0)) for c in FAILURE_CAUSES) + " |")
    lines += ["", "## True fingertip force within F2", "",
              "| variant | trials within F2 | largest true peak (N) |", "|---|---|---|"]
    for name, entry in summary["variants"].items():
        tf = entry["true_force_within_F2"]
        if tf:
            peak = f"{tf['max_N']:.2f}" if tf["max_N"] is not None else "—"
            lines.append(f"| {name} | {tf['within']}/{tf['trials']} | {peak} |")
    lines += _feasibility_markdown(summary) + _classification_markdown(summary)
    if summary["paired"]:
        lines += ["", "## Paired comparisons (same trials)", "",
                  "| comparison | pairs | success difference [95 % bootstrap] | "
                  "only first succeeds | only second succeeds | McNemar exact p |",
                  "|---|---|---|---|---|---|"]
        for name, p in summary["paired"].items():
            lines.append(f"| {name} | {p['pairs']} | {100 * p['difference']:+.1f} % "
                         f"[{100 * p['ci95'][0]:+.1f}, {100 * p['ci95'][1]:+.1f}] | "
                         f"{p['a_only']} | {p['b_only']} | {p['p_value']:.3g} |")
    for title, path in figures:
        lines += ["", f"## {title}", "", f"![{title}]({path})"]
    lines += ["", "## Spec", "", "```yaml", spec_text.rstrip(), "```", ""]
    return "\n".join(lines)


def json_safe(value):
    """`value` with every NaN or infinity replaced by None (JSON has neither)."""
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def refuse_odd_figures_folder(out_dir):
    """The sweep's figures/ folder, refused if it is a link or not a folder."""
    figures_dir = Path(out_dir) / "figures"
    if figures_dir.is_symlink() or (figures_dir.exists() and not figures_dir.is_dir()):
        raise RunDirectoryError(f"'{figures_dir}' is not a directory of figures; move it "
                                "away")
    return figures_dir


def write_report(out_dir, table, spec, command="", variants=None):
    """summary.json, report.md and figures/ of a sweep directory; `variants` in report
    order (default the spec's), the first the paired comparisons' reference. Each file
    is renamed into place only when whole."""
    from tactile_drake.sweep.spec import dump_spec
    out_dir = Path(out_dir)
    variants = variants or spec.variant_names()
    summary = summarize(table, variants) if len(table) else {
        "trials": 0, "rows": 0, "variants": {}, "paired": {}}
    write_file(out_dir / "summary.json",
               json.dumps(json_safe(summary), indent=2, allow_nan=False) + "\n", "summary")
    figures_dir = refuse_odd_figures_folder(out_dir)
    figures_dir.mkdir(exist_ok=True)
    figures = []
    if len(table):
        for title, plot, name in (
                ("Success against each parameter", _plot_success_by_parameter,
                 "success_by_parameter.png"),
                ("Release delay against place-surface height", _plot_release_delay,
                 "release_delay_by_height.png")):
            if plot(table, variants, figures_dir / name):
                figures.append((title, f"figures/{name}"))
    write_file(out_dir / "report.md",
               report_markdown(summary, dump_spec(spec), figures, command), "report")
    return summary
