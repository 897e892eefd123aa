"""A sweep's summary.json, report.md and figures, from its trial table alone (so
`tactile-drake analyze SWEEP_DIR` can rebuild them)."""

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from tactile_drake.errors import RunDirectoryError
from tactile_drake.experiments.run_directory import save_figure, write_file
from tactile_drake.sweep.outcomes import FAILURE_CAUSES
from tactile_drake.sweep.stats import (binned_success, mcnemar_exact,
                                       paired_difference_interval, wilson_interval)

OBJECT_COLUMN = "param.scene.object"
HEIGHT_COLUMN = "param.scene.place_surface_height_mm"
TRUE_FORCE_COLUMNS = ("metric.peak_total_normal_force_N[0]",
                      "metric.peak_total_normal_force_N[1]")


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
