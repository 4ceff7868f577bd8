#!/usr/bin/python3
"""Draws the CSVs of rbplan-experiments (docs/RESULTS.md).

    /usr/bin/python3 docs/plot_results.py [--results=docs/results]

Writes ess.png, reward_vs_iterations.png, reward_vs_time.png, nees.png,
table1.md and, when their CSVs exist, equal_time_maps.png, speedup_curves.png,
root_q.png and maps.md (the map-family tables) and sar_belief.png,
sar_planning.png and sar_dimensions.png (search and rescue,
docs/SEARCH_AND_RESCUE.md) beside the CSVs. Needs only Debian's python3-matplotlib.
"""
import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

COLORS = {"rb-pomcpow q=3": "tab:blue", "pomcpow": "tab:orange",
          "pomcpow-rb-sampled": "tab:green"}


def read(results, name):
    with open(os.path.join(results, name), newline="") as f:
        return list(csv.DictReader(f))


def f(row, key):
    return float(row[key])


def save(fig, results, name):
    fig.tight_layout()
    # Modest DPI keeps every PNG well under 200 KB.
    fig.savefig(os.path.join(results, name), dpi=110)
    plt.close(fig)


def plot_ess(results):
    rows = read(results, "ess.csv")
    steps = [f(r, "step") for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(steps, [f(r, "rbpf100_ess") for r in rows], color="tab:blue", alpha=0.25, lw=1)
    ax.plot(steps, [f(r, "sirpf1000_ess") for r in rows], color="tab:orange", alpha=0.25, lw=1)
    ax.plot(steps, [f(r, "rbpf100_ess_ma5") for r in rows], color="tab:blue", lw=2,
            label="RBPF, 100 particles (moving average, 5 steps)")
    ax.plot(steps, [f(r, "sirpf1000_ess_ma5") for r in rows], color="tab:orange", lw=2,
            label="SIRPF, 1000 particles (moving average, 5 steps)")
    ax.axhline(0.5, color="red", ls="--", lw=1.5, label="resampling threshold 0.5")
    ax.set_xlabel("step")
    ax.set_ylabel("normalized ESS (before resampling)")
    ax.set_ylim(0, 1)
    runs = [f(r, "runs") for r in rows]
    ax.set_title("Normalized ESS, mean over the %d episodes still running "
                 "(faint: unsmoothed)" % int(runs[0]), fontsize=10)
    twin = ax.twinx()
    twin.plot(steps, runs, color="gray", ls=":", lw=1)
    twin.set_ylabel("episodes still running (dotted)", color="gray")
    twin.set_ylim(0, max(runs) * 1.05)
    ax.legend(loc="upper right", fontsize=8)
    save(fig, results, "ess.png")


def plot_reward_vs_iterations(results):
    rows = read(results, "reward_vs_iterations.csv")
    bound = f(rows[0], "upper_bound")
    fig, (by_q, left, right) = plt.subplots(1, 3, figsize=(15, 4.2),
                                            gridspec_kw={"width_ratios": [0.8, 1, 1]})
    rb = [r for r in rows if r["planner"].startswith("rb-pomcpow")]
    rb50 = [r for r in rb if r["iterations"] == "50"]
    rb3 = [r for r in rb if r["planner"] == "rb-pomcpow q=3"]
    # The paper's RB-POMCPOW arm: the sparse-grid level at 50 iterations.
    levels = [int(r["planner"].split("=")[-1]) for r in rb50]
    by_q.errorbar(levels, [f(r, "mean_return") for r in rb50],
                  yerr=[f(r, "se_return") for r in rb50], marker="s", capsize=3,
                  color="tab:purple", label="mean discounted return")
    by_q.axhline(bound, color="black", ls="--", lw=1, label="theoretical upper bound")
    by_q.set_xticks(levels)
    by_q.set_xlabel("Smolyak level q (Simulate); mean in Rollout")
    by_q.set_ylabel("mean discounted return (± s.e.)")
    by_q.set_title("RB-POMCPOW, 50 iterations", fontsize=10)
    by_q.grid(alpha=0.3)
    twin = by_q.twinx()
    twin.plot(levels, [f(r, "mean_plan_ms") for r in rb50], color="gray", ls=":", marker=".")
    twin.set_ylabel("ms per plan (dotted)", color="gray")
    twin.set_ylim(bottom=0)
    by_q.legend(fontsize=7, loc="center right")
    for planner, label in (("pomcpow", "POMCPOW, SIRPF 1000"),
                           ("pomcpow-rb-sampled", "POMCPOW, RBPF-100 sampled states")):
        pts = [r for r in rows if r["planner"] == planner]
        for ax, x in ((left, "iterations"), (right, "mean_plan_ms")):
            ax.errorbar([f(r, x) for r in pts], [f(r, "mean_return") for r in pts],
                        yerr=[f(r, "se_return") for r in pts], marker="o", capsize=3,
                        color=COLORS[planner], label=label)
    for ax, x in ((left, "iterations"), (right, "mean_plan_ms")):
        ax.errorbar([f(r, x) for r in rb3], [f(r, "mean_return") for r in rb3],
                    yerr=[f(r, "se_return") for r in rb3], marker="^", ls="--", capsize=3,
                    color=COLORS["rb-pomcpow q=3"], label="RB-POMCPOW q=3, 50/200/1000 it.")
        ax.axhline(bound, color="black", ls="--", lw=1, label="theoretical upper bound")
        ax.set_xscale("log")
        ax.set_ylabel("mean discounted return (± s.e.)")
        ax.grid(alpha=0.3)
    if rb50:
        right.errorbar([f(r, "mean_plan_ms") for r in rb50], [f(r, "mean_return") for r in rb50],
                       fmt="s", color="tab:purple", ms=4, label="RB-POMCPOW q=1..5, 50 it.")
    left.set_xlabel("tree iterations per plan")
    right.set_xlabel("mean planning time per step (ms, loaded 2-core machine)")
    left.set_title("Cumulative reward against iterations (%s episodes)" % rows[0]["episodes"],
                   fontsize=10)
    right.set_title("The same points against planning time", fontsize=10)
    left.legend(fontsize=7, loc="lower right")
    right.legend(fontsize=7, loc="lower right")
    save(fig, results, "reward_vs_iterations.png")


def plot_reward_vs_time(results):
    rows = read(results, "reward_vs_time.csv")
    bound = f(read(results, "reward_vs_iterations.csv")[0], "upper_bound")
    fig, ax = plt.subplots(figsize=(7, 4.2))
    labels = {"rb-pomcpow q=3": "RB-POMCPOW q=3, RBPF 100", "pomcpow": "POMCPOW, SIRPF 1000",
              "pomcpow-rb-sampled": "POMCPOW, RBPF-100 sampled states"}
    for planner, label in labels.items():
        pts = [r for r in rows if r["planner"] == planner]
        ax.errorbar([f(r, "budget_ms") for r in pts], [f(r, "mean_return") for r in pts],
                    yerr=[f(r, "se_return") for r in pts], marker="o", capsize=3,
                    color=COLORS[planner], label=label)
        for r in pts:
            ax.annotate("%d it" % round(f(r, "mean_iterations")),
                        (f(r, "budget_ms"), f(r, "mean_return")), textcoords="offset points",
                        xytext=(4, -10), fontsize=6, color=COLORS[planner])
    ax.axhline(bound, color="black", ls="--", lw=1, label="theoretical upper bound")
    ax.set_xscale("log")
    ax.set_xticks([5, 10, 20, 50])
    ax.set_xticklabels(["5", "10", "20", "50"])
    ax.set_xlabel("wall-clock budget per plan (ms); labels: mean iterations per plan")
    ax.set_ylabel("mean discounted return (± s.e.)")
    ax.set_title("Equal-time comparison (%s episodes)" % rows[0]["episodes"], fontsize=10)
    ax.grid(alpha=0.3)
    ax.set_xlim(4, 70)  # room for the iteration labels at 50 ms
    # The band between the curves and the upper bound is empty: the legend goes there.
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(0.01, 0.93))
    save(fig, results, "reward_vs_time.png")


def plot_nees(results):
    rows = read(results, "nees.csv")
    steps = [f(r, "step") for r in rows]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for ax, key, title in ((axes[0], "position", "RBPF position NEES (2 dof)"),
                           (axes[1], "nis", "RBPF NIS (8 dof)")):
        mean_key = "position_nees" if key == "position" else "nis"
        ax.plot(steps, [f(r, mean_key) for r in rows], marker=".", label="mean over runs")
        ax.plot(steps, [f(r, mean_key + "_median") for r in rows], ls=":",
                label="median over runs")
        ax.fill_between(steps, [f(r, key + "_lower") for r in rows],
                        [f(r, key + "_upper") for r in rows], color="gray", alpha=0.3,
                        label="95% χ² bounds for the mean")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("step")
        ax.legend(fontsize=7)
    ax = axes[2]
    # Medians: a few steps whose heading particles have collapsed have a
    # near-singular covariance and NEES values of 1e20 and more, which would
    # swamp any mean (docs/RESULTS.md).
    ax.plot(steps, [f(r, "state_nees_median") for r in rows], color="tab:blue",
            label="RBPF full state (3 dof)")
    ax.plot(steps, [f(r, "sirpf_position_nees_median") for r in rows], color="tab:orange",
            label="SIRPF position (2 dof)")
    ax.axhline(2.366, color="tab:blue", ls="--", lw=1, label="χ²(3) median 2.37")
    ax.axhline(1.386, color="tab:orange", ls="--", lw=1, label="χ²(2) median 1.39")
    ax.set_title("Full-state and SIRPF NEES: median over runs", fontsize=10)
    ax.set_xlabel("step")
    ax.legend(fontsize=7)
    runs = [int(f(r, "runs")) for r in rows]
    fig.suptitle("Consistency over %d runs (fewer at later steps: %d at the last)"
                 % (runs[0], runs[-1]), fontsize=10)
    save(fig, results, "nees.png")


def write_table1(results):
    rows = read(results, "table1.csv")
    by = {(r["filter"], r["particles"]): r for r in rows}
    lines = ["| particles | RBPF median (ms) | RBPF mean (ms) | RBPF paper (ms) "
             "| SIRPF median (ms) | SIRPF mean (ms) | SIRPF paper (ms) |",
             "|---|---|---|---|---|---|---|"]
    for n in sorted({int(r["particles"]) for r in rows}):
        rb, sir = by[("rbpf", str(n))], by[("sirpf", str(n))]
        lines.append("| {:,} | {:.4g} | {:.4g} | {} | {:.4g} | {:.4g} | {} |".format(
            n, f(rb, "median_ms"), f(rb, "mean_ms"), rb["paper_ms"], f(sir, "median_ms"),
            f(sir, "mean_ms"), sir["paper_ms"]))
    lines.append("")
    lines.append("Per step over %s recorded updates per cell." % rows[0]["updates"])
    with open(os.path.join(results, "table1.md"), "w") as out:
        out.write("\n".join(lines) + "\n")


EQUAL_TIME_COLORS = ("tab:blue", "tab:green", "tab:orange", "tab:red")


def arms_of(rows):
    arms = []
    for r in rows:
        if r["planner"] not in arms:
            arms.append(r["planner"])
    return arms


def plot_equal_time_maps(results):
    """One panel per map: return against the total step time (belief update +
    plan) for every arm; then equal_time_pooled.png, the reference minus each
    arm pooled over the held-out and the tuning maps (seed-clustered s.e.)
    against the plan budget."""
    rows = read(results, "equal_time_maps.csv")
    maps = []
    for r in rows:
        if r["map"] not in maps:
            maps.append(r["map"])
    arms = arms_of(rows)
    cols = 4
    nrows = (len(maps) + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(3.2 * cols, 2.8 * nrows), squeeze=False)
    for i, name in enumerate(maps):
        ax = axes[i // cols][i % cols]
        for arm, color in zip(arms, EQUAL_TIME_COLORS):
            pts = sorted((f(r, "mean_step_ms"), f(r, "mean_return"), f(r, "se_return"))
                         for r in rows if r["map"] == name and r["planner"] == arm)
            ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts],
                        color=color, marker="o", ms=2.5, capsize=1.5, lw=1, label=arm)
        tuning = any(r["tuning_map"] == "1" for r in rows if r["map"] == name)
        ax.set_xscale("log")
        ax.set_title("%s (%s)" % (name, "tuning" if tuning else "held out"), fontsize=8)
        ax.set_xlabel("step time: update + plan (ms)", fontsize=7)
        ax.set_ylabel("discounted return", fontsize=7)
        ax.tick_params(labelsize=7)
        if i == 0:
            ax.legend(fontsize=6)
    for j in range(len(maps), nrows * cols):
        axes[j // cols][j % cols].axis("off")
    save(fig, results, "equal_time_maps.png")

    pooled_path = os.path.join(results, "equal_time_pooled.csv")
    if not os.path.exists(pooled_path):
        return
    pooled = read(results, "equal_time_pooled.csv")
    sets = [s for s in ("held-out", "tuning") if any(r["maps"] == s for r in pooled)]
    fig, axes = plt.subplots(1, len(sets), figsize=(6 * len(sets), 4), squeeze=False)
    for ax, which in zip(axes[0], sets):
        chosen = [r for r in pooled if r["maps"] == which]
        for arm, color in zip(arms_of(chosen), EQUAL_TIME_COLORS[1:]):
            pts = sorted((f(r, "budget_ms"), f(r, "rb_minus_arm"), f(r, "se_rb_minus_arm"))
                         for r in chosen if r["planner"] == arm)
            ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts],
                        color=color, marker="o", ms=3, capsize=2, label="minus " + arm)
        ax.axhline(0.0, color="gray", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel("plan budget (ms)")
        ax.set_ylabel("%s minus arm (return, ± s.e. over seeds)" % chosen[0]["reference"])
        ax.set_title("pooled over the %s maps" % which)
        ax.legend(fontsize=7)
    save(fig, results, "equal_time_pooled.png")


def plot_speedup_curves(results):
    rows = read(results, "speedup_curves.csv")
    fig, ax = plt.subplots(figsize=(7, 4))
    for planner, color in (("rb-pomcpow", "tab:blue"), ("pomcpow", "tab:orange")):
        pts = sorted((f(r, "mean_plan_ms"), f(r, "mean_return"), f(r, "se_return"),
                      int(f(r, "iterations"))) for r in rows if r["planner"] == planner)
        ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts],
                    color=color, marker="o", ms=3, capsize=2, label=planner)
        for p in pts:
            ax.annotate(str(p[3]), (p[0], p[1]), fontsize=6, xytext=(2, -8),
                        textcoords="offset points")
    ax.set_xscale("log")
    ax.set_xlabel("time per plan (ms), labels: iterations")
    ax.set_ylabel("discounted return (canonical map)")
    ax.legend(fontsize=8)
    save(fig, results, "speedup_curves.png")


def plot_root_q(results):
    """Root Q (mean ± spread over plan seeds) against each truth, one panel
    per continuation that defines the truth."""
    rows = read(results, "root_q_actions.csv")
    truths = []
    for r in rows:
        if r["truth"] not in truths:
            truths.append(r["truth"])
    fig, axes = plt.subplots(1, len(truths), figsize=(6 * len(truths), 4.5), squeeze=False)
    for ax, truth in zip(axes[0], truths):
        chosen = [r for r in rows if r["truth"] == truth]
        for i, planner in enumerate(arms_of(chosen)):
            pts = [(f(r, "true_q"), f(r, "true_q_se"), f(r, "mean_q"), f(r, "spread_q"))
                   for r in chosen if r["planner"] == planner and f(r, "visited_share") > 0]
            ax.errorbar([p[0] for p in pts], [p[2] for p in pts], xerr=[p[1] for p in pts],
                        yerr=[p[3] for p in pts], marker="os^v<>dP*X"[i % 10], ls="none", ms=4,
                        capsize=2, label=planner)
        lo = min(min(f(r, "true_q"), f(r, "mean_q")) for r in chosen)
        hi = max(max(f(r, "true_q"), f(r, "mean_q")) for r in chosen)
        ax.plot([lo, hi], [lo, hi], color="gray", ls="--", lw=1)
        ax.set_xlabel("true action value (± s.e.), continuation: %s" % truth)
        ax.set_ylabel("root Q (mean ± spread over plan seeds)")
        ax.legend(fontsize=6, ncol=2)
    save(fig, results, "root_q.png")


def write_map_tables(results):
    """maps.md: the equal-time paired differences (reference minus each arm,
    map × budget), the pooled ones, the step times, the speed-up rows, the
    root-Q summary and the preset comparison, as Markdown."""
    out = []
    rows = read(results, "equal_time_maps.csv")
    budgets = sorted({f(r, "budget_ms") for r in rows})
    maps = []
    for r in rows:
        if r["map"] not in maps:
            maps.append(r["map"])
    arms = arms_of(rows)
    reference = arms[0]
    for arm in arms[1:]:
        out.append("<!-- %s minus %s, per map (return difference ± s.e.; goal rates %s / arm) -->"
                   % (reference, arm, reference))
        out.append("| map | set | " + " | ".join("%g ms" % b for b in budgets) + " |")
        out.append("|---|---|" + "---|" * len(budgets))
        for name in maps:
            cells = []
            for b in budgets:
                pick = lambda planner: [r for r in rows if r["map"] == name  # noqa: E731
                                        and f(r, "budget_ms") == b and r["planner"] == planner]
                a, ref = pick(arm), pick(reference)
                if not a or not ref:
                    cells.append("")
                    continue
                cells.append("%+.2f ± %.2f" % (-f(a[0], "diff_vs_reference"), f(a[0], "se_diff")))
            tuning = rows[[r["map"] for r in rows].index(name)]["tuning_map"] == "1"
            out.append("| %s | %s | %s |" % (name, "tuning" if tuning else "held out",
                                             " | ".join(cells)))
        out.append("")
    pooled_path = os.path.join(results, "equal_time_pooled.csv")
    if os.path.exists(pooled_path):
        pooled = read(results, "equal_time_pooled.csv")
        for which in ("held-out", "tuning"):
            chosen = [r for r in pooled if r["maps"] == which]
            if not chosen:
                continue
            pooled_arms = arms_of(chosen)
            out.append("<!-- pooled over the %s maps: %s minus each arm, seed-clustered s.e. "
                       "(step ms: arm / reference) -->" % (which, reference))
            out.append("| budget | " + " | ".join(pooled_arms) + " |")
            out.append("|---|" + "---|" * len(pooled_arms))
            for b in budgets:
                cells = []
                for arm in pooled_arms:
                    r = [x for x in chosen if x["planner"] == arm and f(x, "budget_ms") == b]
                    cells.append("%+.2f ± %.2f (%.3f / %.3f)" % (
                        f(r[0], "rb_minus_arm"), f(r[0], "se_rb_minus_arm"),
                        f(r[0], "arm_step_ms"), f(r[0], "reference_step_ms")) if r else "")
                out.append("| %g ms | %s |" % (b, " | ".join(cells)))
            out.append("")
    out.append("| budget | " + " | ".join("%s: plan + update ms, iterations" % a for a in arms)
               + " |")
    out.append("|---|" + "---|" * len(arms))
    for b in budgets:
        cells = []
        for arm in arms:
            rs = [r for r in rows if f(r, "budget_ms") == b and r["planner"] == arm]
            mean = lambda k: sum(f(r, k) for r in rs) / len(rs)  # noqa: E731
            cells.append("%.3f + %.3f, %.0f" % (mean("mean_plan_ms"), mean("mean_update_ms"),
                                                mean("mean_iterations")))
        out.append("| %g ms | %s |" % (b, " | ".join(cells)))
    for name, title in (("speedup_equal_reward.csv", "speed-up"),
                        ("root_q_summary.csv", "root Q"), ("presets_maps.csv", "presets")):
        path = os.path.join(results, name)
        if not os.path.exists(path):
            continue
        data = read(results, name)
        out.append("")
        out.append("<!-- %s -->" % title)
        keys = list(data[0].keys())
        out.append("| " + " | ".join(keys) + " |")
        out.append("|" + "---|" * len(keys))
        for r in data:
            cells = []
            for k in keys:
                try:
                    cells.append("%.3g" % float(r[k]))
                except ValueError:
                    cells.append(r[k])
            out.append("| " + " | ".join(cells) + " |")
    with open(os.path.join(results, "maps.md"), "w") as fh:
        fh.write("\n".join(out) + "\n")


SAR_FILTERS = (("fastslam2", "FastSLAM 2.0", "tab:blue"), ("fastslam1", "FastSLAM 1.0", "tab:green"),
               ("sir", "joint SIR", "tab:orange"))


def plot_sar_belief(results):
    """RMSE and update time against particles, pooled over the held-out maps."""
    rows = [r for r in read(results, "sar_belief.csv") if r["map"].startswith("held-out")]
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    panels = (("position_rmse", "pose position RMSE (m)"),
              ("landmark_rmse", "RMSE of the landmarks read (m)"),
              ("update_ms", "update time per step (ms)"))
    for ax, (key, label) in zip(axes, panels):
        for kind, name, color in SAR_FILTERS:
            sel = sorted((r for r in rows if r["filter"] == kind), key=lambda r: f(r, "particles"))
            if not sel:
                continue
            ax.errorbar([f(r, "particles") for r in sel], [f(r, key) for r in sel],
                        yerr=[f(r, key + "_se") for r in sel], color=color, marker="o",
                        capsize=3, label=name)
        ax.set_xscale("log")
        if key == "update_ms":
            ax.set_yscale("log")
        ax.set_xlabel("particles")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    episodes = int(f(rows[0], "episodes")) if rows else 0
    fig.suptitle("Search and rescue, N = 8, held-out maps pooled (%d episodes; bars: 1 s.e.)"
                 % episodes, fontsize=10)
    save(fig, results, "sar_belief.png")


def plot_sar_planning(results):
    """Return against the per-step budget (iterations; wall clock) for every arm, pooled held-out."""
    rows = [r for r in read(results, "sar_planning.csv") if r["map"].startswith("held-out")]
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.5))
    arms = []
    for r in rows:
        if r["arm"] not in arms:
            arms.append(r["arm"])
    # Points of an arm played with fewer episodes (the secondary arms at the
    # 100 ms budget, --heavy_episodes) are left out: a handful of pairs.
    most = max(f(r, "episodes") for r in rows)
    for ax, kind, label in ((axes[0], "iterations", "iterations per step"),
                            (axes[1], "ms", "total step time, plan + update (ms)")):
        for arm in arms:
            sel = sorted((r for r in rows if r["arm"] == arm and r["budget_kind"] == kind
                          and f(r, "episodes") >= most / 2),
                         key=lambda r: f(r, "budget"))
            if not sel:
                continue
            xs = [f(r, "budget") if kind == "iterations" else f(r, "step_ms") for r in sel]
            style = "--" if arm.startswith("greedy") else "-"
            ax.errorbar(xs, [f(r, "return") for r in sel], yerr=[f(r, "return_se") for r in sel],
                        marker="o", linestyle=style, capsize=3, label=arm)
        ax.set_xscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("discounted return")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("Search and rescue, N = 8, held-out maps pooled (%d paired seeds a point; bars: "
                 "1 s.e.)" % most, fontsize=10)
    save(fig, results, "sar_planning.png")


def plot_sar_dimensions(results):
    """RB-POMCPOW minus POMCPOW (SIR) against N, pooled held-out maps of each N."""
    rows = [r for r in read(results, "sar_dimensions.csv") if r["map"].startswith("held-out")]
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for comparison, color in (("equal_total", "tab:blue"), ("equal_plan", "tab:orange")):
        sel = sorted((r for r in rows if r["comparison"] == comparison),
                     key=lambda r: f(r, "landmarks"))
        ax.errorbar([f(r, "landmarks") for r in sel], [f(r, "return_diff") for r in sel],
                    yerr=[2 * f(r, "return_diff_se") for r in sel], marker="o", capsize=3,
                    color=color, label=comparison.replace("_", " ") + " time")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlabel("landmarks N")
    ax.set_ylabel("RB-POMCPOW minus POMCPOW (SIR), return")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Dimension sweep, held-out maps (bars: 2 paired s.e.)", fontsize=10)
    save(fig, results, "sar_dimensions.png")


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--results", default=os.path.join(os.path.dirname(__file__), "results"))
    args = parser.parse_args()
    write_table1(args.results)
    plot_ess(args.results)
    plot_reward_vs_iterations(args.results)
    plot_reward_vs_time(args.results)
    plot_nees(args.results)
    # The map-family experiments (issue 10), when their CSVs are there.
    for name, plot in (("equal_time_maps.csv", plot_equal_time_maps),
                       ("speedup_curves.csv", plot_speedup_curves),
                       ("root_q_actions.csv", plot_root_q),
                       ("sar_belief.csv", plot_sar_belief),
                       ("sar_planning.csv", plot_sar_planning),
                       ("sar_dimensions.csv", plot_sar_dimensions)):
        if os.path.exists(os.path.join(args.results, name)):
            plot(args.results)
    if os.path.exists(os.path.join(args.results, "equal_time_maps.csv")):
        write_map_tables(args.results)


if __name__ == "__main__":
    main()
