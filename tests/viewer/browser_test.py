#!/usr/bin/python3
"""The episode viewer in a real browser (headless Chromium, docs/VIEWER.md).

    browser_test.py --rbplan-sim PATH --rbplan PATH --rbplan-episode PATH
                    --server HOST:PORT --out DIR

Against a running server (tests/clients/with_server.py starts one):

1. rbplan-sim plays two short episodes (unary mode, trees at step 1) and
   writes the viewer page and the steps and episodes CSVs. The page is opened
   in Chromium; any console error or uncaught exception fails the test. The
   test steps through episode 0 with the arrow keys and checks, frame by
   frame, what is drawn against the CSVs the same run wrote: the number of
   steps, the step label, the action taken and the action chosen next, the
   robot's drawn position (the map's coordinates are the world's), the
   belief mean's drawn position, one Q/N bar per root action with the chosen
   one marked, the particles drawn, and on the last frame the outcome. It
   opens the tree of step 1's plan node by node, switches to episode 1, and
   saves a screenshot.
2. The rbplan CLI's `plan --tree_depth --html` page against the same plan's
   JSON (--output=json): root visits, the tree's node count, the bars.
3. rbplan-episode --html (in process): steps and outcome against its
   summary line.

Prints "N passed, 0 failed" last (the launcher's --expect).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys
import traceback
from typing import Callable, Dict, List

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools",
                                "viewer"))
from chromium_cdp import Chromium, Page  # noqa: E402

TOLERANCE = 1e-6  # the page's JSON has 9 significant digits, the CSV 17


def run(args: List[str], timeout: float = 120) -> str:
    print("+", " ".join(args), flush=True)
    done = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
    if done.returncode != 0:
        raise AssertionError(f"{args[0]} exited {done.returncode}: {done.stderr[-2000:]}")
    return done.stdout


def read_csv(path: str) -> List[Dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def text(page: Page, element_id: str) -> str:
    return page.evaluate(f"document.getElementById({json.dumps(element_id)}).textContent")


def attr(page: Page, selector: str, name: str) -> str:
    return page.evaluate(
        f"(document.querySelector({json.dumps(selector)}) || {{getAttribute: () => null}})"
        f".getAttribute({json.dumps(name)})")


def close(a: float, b: float, what: str) -> None:
    if not math.isclose(a, b, rel_tol=TOLERANCE, abs_tol=TOLERANCE):
        raise AssertionError(f"{what}: drawn {a}, the CSV says {b}")


def check(condition: bool, message: str) -> None:
    if not condition:
        raise AssertionError(message)


def no_errors(page: Page) -> None:
    check(not page.errors, f"the page logged errors: {page.errors}")


def bars(page: Page) -> List[Dict[str, str]]:
    return page.evaluate(
        "Array.from(document.querySelectorAll('#bars .bar-row')).map(r => ({name: "
        "r.getAttribute('data-action'), q: r.getAttribute('data-q'), visits: "
        "r.getAttribute('data-visits'), chosen: r.classList.contains('chosen')}))")


def sim_page(args: argparse.Namespace, browser: Chromium) -> None:
    out = args.out
    html, steps_csv, episodes_csv = (os.path.join(out, n) for n in
                                     ("sim.html", "steps.csv", "episodes.csv"))
    run([args.rbplan_sim, f"--server={args.server}", "--episodes=2", "--iterations=30",
         "--mode=unary", "--tree_depth=2", "--tree_steps=1", "--progress=false",
         "--deadline=20s", f"--html={html}", f"--steps_csv={steps_csv}",
         f"--episodes_csv={episodes_csv}"])
    with open(html, encoding="utf-8") as f:
        source = f.read()
    # Self-contained: nothing to fetch (no src=/href= to the network, no CDN).
    check(not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", source),
          "the page refers to a network resource")
    steps = read_csv(steps_csv)
    episodes = read_csv(episodes_csv)
    check(len(episodes) == 2, f"expected 2 episodes in the CSV, got {len(episodes)}")

    page = browser.open_page("file://" + os.path.abspath(html), width=1400, height=1000)
    no_errors(page)
    options = page.evaluate("Array.from(document.querySelectorAll('#episode-select option'))"
                            ".map(o => o.textContent)")
    check(len(options) == 2, f"episode selector has {len(options)} entries, expected 2")

    ep0 = [s for s in steps if s["episode"] == "0"]
    n = int(episodes[0]["steps"])
    check(len(ep0) == n, f"CSV: {len(ep0)} step rows for {n} steps")
    check(attr(page, "#slider", "max") == str(n), f"slider max {attr(page, '#slider', 'max')} != {n}")
    check(text(page, "step-label") == f"Step 0 / {n}", f"label {text(page, 'step-label')!r}")
    close(float(attr(page, "#true-pos", "cx")), float(episodes[0]["start_x"]), "start x")
    close(float(attr(page, "#true-pos", "cy")), float(episodes[0]["start_y"]), "start y")
    check(text(page, "next-action") == ep0[0]["action_name"],
          f"frame 0 chose {text(page, 'next-action')!r}, step 1 took {ep0[0]['action_name']!r}")
    # Frame 0's plan is step 1's, the one trees were asked for.
    check(page.evaluate("!document.getElementById('tree-section').hidden"),
          "the tree of step 1's plan is not shown")
    nodes_before = page.evaluate("document.querySelectorAll('#tree .tree-node').length")
    check(nodes_before > 1, f"tree shows {nodes_before} nodes")
    root_visits = int(attr(page, "#tree > .tree-node", "data-visits"))
    check(root_visits >= 30, f"root N = {root_visits}, but the plan ran 30 iterations")
    # Open the most visited action node and its first observation branch.
    page.evaluate("document.querySelector('#tree > .tree-node > .children > .tree-node > .row')"
                  ".click()")
    nodes_after = page.evaluate("document.querySelectorAll('#tree .tree-node').length")
    check(nodes_after > nodes_before, f"expanding a node showed no children ({nodes_after})")

    for k in range(1, n + 1):
        page.press("ArrowRight")
        row = ep0[k - 1]
        check(text(page, "step-label") == f"Step {k} / {n}",
              f"after {k} presses the label is {text(page, 'step-label')!r}")
        check(text(page, "action-taken") == row["action_name"],
              f"step {k}: drawn action {text(page, 'action-taken')!r}, CSV {row['action_name']!r}")
        close(float(attr(page, "#true-pos", "cx")), float(row["true_x"]), f"step {k} true x")
        close(float(attr(page, "#true-pos", "cy")), float(row["true_y"]), f"step {k} true y")
        close(float(attr(page, "#belief-mean", "cx")), float(row["mean_x"]), f"step {k} mean x")
        close(float(attr(page, "#belief-mean", "cy")), float(row["mean_y"]), f"step {k} mean y")
        drawn = page.evaluate("document.querySelectorAll('#particles .particle').length")
        check(drawn == 100, f"step {k}: {drawn} particles drawn, the belief has 100")
        if k < n:
            chosen = ep0[k]["action_name"]
            check(text(page, "next-action") == chosen,
                  f"frame {k} chose {text(page, 'next-action')!r}, step {k + 1} took {chosen!r}")
            rows = bars(page)
            check(len(rows) == 6, f"step {k}: {len(rows)} bars, the scenario has 6 actions")
            marked = [r["name"] for r in rows if r["chosen"]]
            check(marked == [chosen], f"step {k}: bars mark {marked}, chosen {chosen!r}")
            check(sum(int(r["visits"]) for r in rows) >= 30, f"step {k}: visits sum below 30")
            check(page.evaluate("document.getElementById('tree-section').hidden"),
                  f"step {k + 1}'s plan asked for no tree, yet one is shown")
    outcome = text(page, "outcome")
    check(outcome.startswith(f"{episodes[0]['outcome']} after {n} steps"),
          f"last frame's outcome {outcome!r}, CSV {episodes[0]['outcome']!r} after {n}")
    check(text(page, "next-action").startswith("\u2014"), "the last frame shows a plan")
    page.press("ArrowRight")
    check(text(page, "step-label") == f"Step {n} / {n}", "stepping past the end moved")
    page.press("ArrowLeft")
    check(text(page, "step-label") == f"Step {n - 1} / {n}", "ArrowLeft did not step back")
    page.press("Home")
    check(text(page, "step-label") == f"Step 0 / {n}", "Home did not go to the start")

    # The second episode, through the selector.
    page.evaluate("(() => { const s = document.getElementById('episode-select'); s.value = '1';"
                  " s.dispatchEvent(new Event('change')); })()")
    n1 = int(episodes[1]["steps"])
    check(text(page, "step-label") == f"Step 0 / {n1}", f"episode 1: {text(page, 'step-label')!r}")
    page.press("End")
    check(text(page, "outcome").startswith(f"{episodes[1]['outcome']} after {n1} steps"),
          f"episode 1's outcome {text(page, 'outcome')!r}")
    page.press("Home")
    page.press("ArrowRight")
    page.press("ArrowRight")
    png = page.screenshot()
    check(png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10000, "the screenshot is not a PNG")
    with open(os.path.join(out, "viewer.png"), "wb") as f:
        f.write(png)
    no_errors(page)


def cli_page(args: argparse.Namespace, browser: Chromium) -> None:
    session = json.loads(run([args.rbplan, f"--server={args.server}", "--output=json",
                              "--seed=7", "create"]))["name"]
    html = os.path.join(args.out, "plan.html")
    plan = json.loads(run([args.rbplan, f"--server={args.server}", "--output=json",
                           "--iterations=40", "--tree_depth=3", f"--html={html}", "plan",
                           session]))
    run([args.rbplan, f"--server={args.server}", "delete", session])
    tree = plan["statistics"]["trees"][0]["nodes"]
    page = browser.open_page("file://" + os.path.abspath(html))
    no_errors(page)
    check(text(page, "step-label") == "Step 0 / 0", f"label {text(page, 'step-label')!r}")
    check(text(page, "next-action") == plan["actionName"],
          f"page chose {text(page, 'next-action')!r}, the JSON {plan['actionName']!r}")
    check(len(bars(page)) == len(plan["statistics"]["actions"]), "bars != root actions")
    check(int(attr(page, "#tree > .tree-node", "data-visits")) == int(tree[0]["visits"]),
          "root N differs from the JSON's")
    # Open every node: the page then shows the whole dumped tree.
    for _ in range(10):
        closed = page.evaluate(
            "(() => { const c = document.querySelectorAll('#tree .tree-node.collapsed > .row');"
            " c.forEach(r => r.click()); return c.length; })()")
        if not closed:
            break
    shown = page.evaluate("document.querySelectorAll('#tree .tree-node').length")
    check(shown == len(tree), f"fully expanded the page shows {shown} nodes, the JSON has "
          f"{len(tree)}")
    no_errors(page)


def episode_page(args: argparse.Namespace, browser: Chromium) -> None:
    html = os.path.join(args.out, "episode.html")
    summary = run([args.rbplan_episode, "--seed=3", "--iterations=20", "--quiet",
                   "--tree_depth=1", f"--html={html}"])
    match = re.search(r"outcome=(\w+) steps=(\d+)", summary)
    check(match is not None, f"no summary line in {summary!r}")
    outcome, n = match.group(1), int(match.group(2))
    page = browser.open_page("file://" + os.path.abspath(html))
    no_errors(page)
    check(text(page, "step-label") == f"Step 0 / {n}", f"label {text(page, 'step-label')!r}")
    page.press("End")
    check(text(page, "outcome").startswith(f"{outcome} after {n} steps"),
          f"outcome {text(page, 'outcome')!r}, the summary says {outcome} after {n}")
    page.press("Home")
    check(page.evaluate("!document.getElementById('tree-section').hidden"), "no tree at step 1")
    no_errors(page)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rbplan-sim", required=True)
    parser.add_argument("--rbplan", required=True)
    parser.add_argument("--rbplan-episode", required=True)
    parser.add_argument("--server", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    cases: List[Callable[[argparse.Namespace, Chromium], None]] = [sim_page, cli_page,
                                                                    episode_page]
    passed = failed = 0
    with Chromium() as browser:
        for case in cases:
            try:
                case(args, browser)
                passed += 1
                print(f"ok: {case.__name__}", flush=True)
            except Exception:  # noqa: BLE001 - report every case
                failed += 1
                print(f"FAILED: {case.__name__}\n{traceback.format_exc()}", flush=True)
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
