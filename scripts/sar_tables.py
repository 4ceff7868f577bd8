#!/usr/bin/env python3
"""Markdown tables of the search-and-rescue experiments, from their CSVs.

docs/SEARCH_AND_RESCUE.md's Planning and Dimension sweep tables are this
script's output for the CSVs in docs/results (rbplan-experiments
--only=sar_planning / sar_dimensions), so that a rerun can refresh them
without copying numbers by hand:

  python3 scripts/sar_tables.py belief docs/results
  python3 scripts/sar_tables.py planning docs/results
  python3 scripts/sar_tables.py dimensions docs/results
"""

import csv
import os
import sys


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def budget_label(kind, value):
    v = float(value)
    return f"{v:g} it" if kind == "iterations" else f"{v:g} ms"


def short_arm(arm):
    return (arm.replace(" fastslam2-50", "").replace("gauss-hermite", "gh")
            .replace("smolyak", "smolyak"))


def planning(results):
    rows = read(os.path.join(results, "sar_planning.csv"))
    paired = read(os.path.join(results, "sar_planning_paired.csv"))
    pooled = [r for r in rows if r["map"].startswith("held-out")]
    budgets = []
    for r in pooled:
        b = (r["budget_kind"], r["budget"])
        if b not in budgets:
            budgets.append(b)
    arms = []
    for r in pooled:
        if r["arm"] not in arms:
            arms.append(r["arm"])
    header = "| arm | " + " | ".join(budget_label(*b) for b in budgets) + " |"
    rule = "|---|" + "---|" * len(budgets)
    by = {(r["arm"], r["budget_kind"], r["budget"]): r for r in pooled}
    print("Returns, pooled over both held-out maps (episodes a point in the CSV):\n")
    print(header)
    print(rule)
    for arm in arms:
        cells = []
        for b in budgets:
            r = by.get((arm, *b))
            cells.append(f"{float(r['return']):.1f} ± {float(r['return_se']):.1f}" if r else "-")
        print(f"| {short_arm(arm)} | " + " | ".join(cells) + " |")
    print("\nPaired differences, each arm minus RB-POMCPOW gh(3) at the same budget:\n")
    pby = {(r["arm"], r["budget_kind"], r["budget"]): r for r in paired
           if r["map"].startswith("held-out")}
    print(header)
    print(rule)
    for arm in arms:
        if (arm, *budgets[0]) not in pby:
            continue
        cells = []
        for b in budgets:
            r = pby.get((arm, *b))
            cells.append(f"{float(r['return_diff']):+.1f} ± {float(r['return_diff_se']):.1f}"
                         if r else "-")
        print(f"| {short_arm(arm)} | " + " | ".join(cells) + " |")
    for r in paired:
        if r["budget_kind"] == "anchor":
            print(f"\nAnchor ({r['map']}): {r['arm']} minus {r['reference']}: "
                  f"{float(r['return_diff']):+.1f} ± {float(r['return_diff_se']):.1f} "
                  f"({r['episodes']} pairs), victims found {float(r['found_diff']):+.2f} ± "
                  f"{float(r['found_diff_se']):.2f}")
    print("\nWhat the arms did and what a step cost, pooled:\n")
    print("| arm | budget | victims found (of) | all found | steps | scans | plan ms | "
          "update ms | step ms | iterations/plan |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for b in budgets:
        if b[0] == "iterations" and float(b[1]) != 400:
            continue
        for arm in arms:
            r = by.get((arm, *b))
            if r is None or (arm.startswith("greedy") and b != budgets[0]):
                continue
            print(f"| {short_arm(arm)} | {budget_label(*b)} | {float(r['found']):.2f} "
                  f"({float(r['victims']):.2f}) | {100 * float(r['all_found']):.0f} % | "
                  f"{float(r['steps']):.1f} | {float(r['scans']):.1f} | "
                  f"{float(r['plan_ms']):.3f} | {float(r['update_ms']):.3f} | "
                  f"{float(r['step_ms']):.3f} | {float(r['iterations_per_plan']):.0f} |")


def belief(results):
    rows = read(os.path.join(results, "sar_belief.csv"))
    names = {"fastslam2": "FastSLAM 2.0", "fastslam1": "FastSLAM 1.0", "sir": "joint SIR"}
    print("| filter | particles | position RMSE (m) | heading RMSE (rad) | landmark RMSE (m) | "
          "update (ms) | collapsed steps | recoveries an episode |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        if not r["map"].startswith("held-out"):
            continue
        print(f"| {names.get(r['filter'], r['filter'])} | {int(r['particles']):,} | "
              f"{float(r['position_rmse']):.3f} ± {float(r['position_rmse_se']):.3f} | "
              f"{float(r['heading_rmse']):.4f} ± {float(r['heading_rmse_se']):.4f} | "
              f"{float(r['landmark_rmse']):.3f} ± {float(r['landmark_rmse_se']):.3f} | "
              f"{float(r['update_ms']):.4f} | {100 * float(r['collapsed_step_share']):.1f} % | "
              f"{float(r['recoveries_per_episode']):.2f} |")
    print("\nPer map (landmark and position RMSE, m):\n")
    maps = []
    for r in rows:
        if not r["map"].startswith("held-out") and r["map"] not in maps:
            maps.append(r["map"])
    print("| filter | particles | " + " | ".join(f"{m} landmarks | {m} position" for m in maps)
          + " |")
    print("|---|---|" + "---|---|" * len(maps))
    by = {(r["map"], r["filter"], r["particles"]): r for r in rows}
    for r in rows:
        if r["map"] != maps[0]:
            continue
        cells = []
        for m in maps:
            q = by[(m, r["filter"], r["particles"])]
            cells.append(f"{float(q['landmark_rmse']):.3f} ± {float(q['landmark_rmse_se']):.3f}")
            cells.append(f"{float(q['position_rmse']):.3f} ± {float(q['position_rmse_se']):.3f}")
        print(f"| {names.get(r['filter'], r['filter'])} | {int(r['particles']):,} | "
              + " | ".join(cells) + " |")
    paired = read(os.path.join(results, "sar_belief_paired.csv"))
    print("\nPaired by seed (mean ± s.e. of the per-episode differences):\n")
    print("| map | pair | episodes | position RMSE | heading RMSE | landmark RMSE |")
    print("|---|---|---|---|---|---|")
    for r in paired:
        print(f"| {r['map']} | {r['a']} − {r['b']} | {r['episodes']} | "
              f"{float(r['position_rmse_diff']):+.3f} ± {float(r['position_rmse_diff_se']):.3f} m | "
              f"{float(r['heading_rmse_diff']):+.3f} ± {float(r['heading_rmse_diff_se']):.3f} rad | "
              f"{float(r['landmark_rmse_diff']):+.3f} ± {float(r['landmark_rmse_diff_se']):.3f} m |")


def dimensions(results):
    rows = read(os.path.join(results, "sar_dimensions.csv"))
    pooled = {}
    per_map = []
    for r in rows:
        key = (int(r["landmarks"]), r["comparison"])
        if r["map"].startswith("held-out"):
            pooled[key] = r
        elif r["comparison"] == "equal_total":
            per_map.append(r)
    print("| N | RB update ms | SIR update ms | SIR plan budget (equal total) | "
          "RB − SIR, equal total | RB − SIR, equal plan | victims found RB − SIR "
          "(equal total) | RB return | SIR return (equal total / equal plan) | "
          "RB / SIR step ms | RB / SIR iterations a plan |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for n in sorted({k[0] for k in pooled}):
        t = pooled[(n, "equal_total")]
        p = pooled[(n, "equal_plan")]
        print(f"| {n} | {float(t['rb_update_ms_calibrated']):.3f} | "
              f"{float(t['sir_update_ms_calibrated']):.3f} | "
              f"{float(t['sir_plan_ms_budget']):.2f} ms | "
              f"{float(t['return_diff']):+.1f} ± {float(t['return_diff_se']):.1f} | "
              f"{float(p['return_diff']):+.1f} ± {float(p['return_diff_se']):.1f} | "
              f"{float(t['found_diff']):+.2f} ± {float(t['found_diff_se']):.2f} | "
              f"{float(t['rb_return']):.1f} | {float(t['sir_return']):.1f} / "
              f"{float(p['sir_return']):.1f} | {float(t['rb_step_ms']):.2f} / "
              f"{float(t['sir_step_ms']):.2f} | {float(t['rb_iterations_per_plan']):.0f} / "
              f"{float(t['sir_iterations_per_plan']):.0f} |")
    print("\nPer map, equal total time:\n")
    print("| N | map | pairs | RB − SIR | victims found, RB − SIR |")
    print("|---|---|---|---|---|")
    for r in sorted(per_map, key=lambda r: (int(r["landmarks"]), r["map"])):
        print(f"| {r['landmarks']} | `{r['map']}` | {r['episodes']} | "
              f"{float(r['return_diff']):+.1f} ± {float(r['return_diff_se']):.1f} | "
              f"{float(r['found_diff']):+.2f} ± {float(r['found_diff_se']):.2f} |")


if __name__ == "__main__":
    tables = {"belief": belief, "planning": planning, "dimensions": dimensions}
    if len(sys.argv) != 3 or sys.argv[1] not in tables:
        sys.exit("usage: sar_tables.py belief|planning|dimensions RESULTS_DIR")
    tables[sys.argv[1]](sys.argv[2])
