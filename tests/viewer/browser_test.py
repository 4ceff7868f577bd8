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
   opens the tree of step 1's plan node by node, picks a belief node (its
   belief mean drawn on the map, gone at the next step), switches to
   episode 1, and saves a screenshot.
2. The rbplan CLI's `plan --tree_depth --html` page against the same plan's
   JSON (--output=json): root visits, the tree's node count, the bars, and
   every belief node's observation and belief summary (the values the page
   holds and the numbers it prints), and the picked node's mean, ellipse and
   observation rays on the map.
3. rbplan-episode --html (in process): steps and outcome against its
   summary line; its tree's nodes show observations and beliefs, as printed
   from the page's own data.
4. A search-and-rescue session (docs/SEARCH_AND_RESCUE.md): rbplan-sim with
   a config of its own, FastSLAM and the joint SIR filter, writes the page
   and the steps, episodes and landmark CSVs. Frame by frame, the SAR layers
   against the CSVs and the config: the true landmarks, victims and visited
   marks, the belief's landmark means (the config's priors at frame 0) and
   2-sigma ellipses, one landmark estimate per particle per landmark, the
   victim probability bars, the sensing range and scan radius around the
   robot (the config's radii), a scan circle per scan step so far, and the
   victims-found count; the pose belief and particles where the pose is.
5. The generic view of a model without a scene (a plug-in model): a
   synthetic document (a 1 + 3 RBPF state with an unconfirmed update, and a
   2 + 1 SIR state with names of its own) put into the page template. One
   chart per state component, labelled sampled or analytic, with one truth
   point per frame and one mean point per belief (the values the document
   holds), the particle scatter with one mark per particle at its sampled
   value and analytic mean on the chosen components (the default: the first
   sampled and the first analytic; then others picked), bigger for heavier
   particles, the truth and the mean marked; no map drawn.
6. A plug-in model from a real server: rbplan-server --model-plugin-dir
   with the light-dark example (d = 4), a session of it, and the rbplan
   CLI's `plan --html` page: the generic view (no map), scenario.state the
   named model's (light-dark, s0..s3, 1 sampled + 3 analytic, from the RBPF
   particles), one chart per component with the belief's mean point and no
   truth (the CLI has no world), and one scatter mark per particle at its
   sampled value and first analytic mean, as GetBelief gave them.
7. rbplan-sim --model-plugin-dir on the same server: a light-dark episode
   (d = 3, so that the records' three state columns hold the whole state)
   with --html. Frame by frame, the generic view against the steps and
   episodes CSVs of the same run: one truth point per frame per component
   at the world's state, one mean point per belief at the belief's mean,
   one scatter mark per particle drawn, the truth mark at the true state,
   and the outcome on the last frame.

Prints "N passed, 0 failed" last (the launcher's --expect).
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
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


def expand_tree(page: Page) -> None:
    """Opens every node of the shown tree."""
    for _ in range(12):
        closed = page.evaluate(
            "(() => { const c = document.querySelectorAll('#tree .tree-node.collapsed > .row');"
            " c.forEach(r => r.click()); return c.length; })()")
        if not closed:
            return


def shown_details(page: Page) -> Dict[int, Dict]:
    """Per shown tree node (by its index in the tree): the observation and
    belief it holds (data attributes) and prints."""
    rows = page.evaluate("""Array.from(document.querySelectorAll('#tree .tree-node')).map(n => {
        const o = n.querySelector(':scope > .detail.obs');
        const b = n.querySelector(':scope > .detail.belief');
        return {index: Number(n.getAttribute('data-index')), kind: n.getAttribute('data-kind'),
                obs: o ? JSON.parse(o.getAttribute('data-observation')) : null,
                obs_text: o ? o.textContent : null,
                mean: b ? JSON.parse(b.getAttribute('data-mean')) : null,
                cov: b ? JSON.parse(b.getAttribute('data-covariance')) : null,
                belief_text: b ? b.textContent : null}; })""")
    return {row["index"]: row for row in rows}


def printed_numbers(line: str) -> List[float]:
    """The numbers a detail line prints, "—" (no value) as NaN."""
    return [math.nan if t == "\u2014" else float(t) for t in
            re.findall(r"-?\d+\.\d+|\u2014", line)]


def numbers_close(printed: List[float], expected: List[float], what: str) -> None:
    check(len(printed) == len(expected), f"{what}: prints {printed}, expected {expected}")
    for p, e in zip(printed, expected):
        if math.isnan(e):
            check(math.isnan(p), f"{what}: prints {p}, expected no value")
        else:
            # Two decimals, from the page's 9 significant digits.
            check(abs(p - e) <= 0.0051, f"{what}: prints {printed}, expected {expected}")


def values_close(shown: List[float], expected: List[float], what: str) -> None:
    check(len(shown) == len(expected), f"{what}: {len(shown)} values, expected {len(expected)}")
    for a, b in zip(shown, expected):
        check(math.isclose(a, b, rel_tol=TOLERANCE, abs_tol=TOLERANCE),
              f"{what}: the page holds {shown}, expected {expected}")


def expected_belief_numbers(mean: List[float], cov: List[float], heading_sd, ess: float
                            ) -> List[float]:
    """What the page's belief line says: mean (ξ, η, θ), σξ, ση, their
    correlation, σθ (circular) and the ESS."""
    sx, sy = math.sqrt(max(cov[0], 0.0)), math.sqrt(max(cov[4], 0.0))
    rho = cov[1] / (sx * sy) if sx > 0 and sy > 0 else math.nan
    st = heading_sd if heading_sd is not None else math.sqrt(max(cov[8], 0.0))
    return [mean[0], mean[1], mean[2], sx, sy, rho, st, ess]


def check_details(page: Page, expected: Dict[int, Dict], where: str) -> int:
    """The shown tree's observation and belief lines against `expected` (by
    node index: observation, mean, covariance, heading_sd, ess, or absent).
    Returns how many belief summaries were checked."""
    shown = shown_details(page)
    summaries = 0
    for index, row in shown.items():
        want = expected.get(index, {})
        node = f"{where} node {index}"
        if want.get("observation"):
            check(row["obs"] is not None, f"{node}: the observation is not shown")
            values_close(row["obs"], want["observation"], f"{node} observation")
            numbers_close(printed_numbers(row["obs_text"]), want["observation"],
                          f"{node} observation line")
        else:
            check(row["obs"] is None, f"{node} shows an observation it has not")
        if want.get("mean") is not None:
            check(row["mean"] is not None, f"{node}: the belief is not shown")
            values_close(row["mean"], want["mean"], f"{node} belief mean")
            values_close(row["cov"], want["covariance"], f"{node} belief covariance")
            numbers_close(printed_numbers(row["belief_text"]),
                          expected_belief_numbers(want["mean"], want["covariance"],
                                                  want["heading_sd"], want["ess"]),
                          f"{node} belief line")
            summaries += 1
        else:
            check(row["mean"] is None, f"{node} shows a belief it has not")
    return summaries


def page_tree_expectations(page: Page, episode: int, frame: int) -> Dict[int, Dict]:
    """The first tree of a frame's plan as the page's own JSON holds it."""
    nodes = page.evaluate(
        "JSON.parse(document.getElementById('episode-data').textContent)"
        f".episodes[{episode}].frames[{frame}].plan.trees[0].nodes")
    out = {}
    for i, n in enumerate(nodes):
        b = n.get("belief")
        out[i] = {"observation": n.get("observation"),
                  "mean": b["mean"] if b else None, "covariance": b["covariance"] if b else None,
                  "heading_sd": b["heading_sd"] if b else None, "ess": b["ess"] if b else None}
    return out


def pick_node(page: Page, index: int) -> None:
    page.evaluate(f"document.querySelector('#tree .tree-node[data-index=\"{index}\"] > .row')"
                  ".click()")


def check_picked(page: Page, want: Dict, where: str) -> None:
    """The picked node on the map: mean, 2σ ellipse, one ray per landmark
    from the mean along heading + bearing, as long as the range."""
    check(attr(page, "#map #tree-node-mean", "cx") is not None, f"{where}: no node mean drawn")
    close(float(attr(page, "#map #tree-node-mean", "cx")), want["mean"][0], f"{where} mean x")
    close(float(attr(page, "#map #tree-node-mean", "cy")), want["mean"][1], f"{where} mean y")
    check(attr(page, "#map #tree-node-ellipse", "rx") is not None, f"{where}: no ellipse")
    rays = page.evaluate("Array.from(document.querySelectorAll('#map .tree-obs-ray')).map(r =>"
                         " [Number(r.getAttribute('x2')), Number(r.getAttribute('y2'))])")
    o = want["observation"]
    check(len(rays) == len(o) // 2, f"{where}: {len(rays)} rays for {len(o) // 2} landmarks")
    heading = want["mean"][2]
    for j, (x2, y2) in enumerate(rays):
        a = heading + o[2 * j + 1]
        close(x2, want["mean"][0] + o[2 * j] * math.cos(a), f"{where} ray {j} x")
        close(y2, want["mean"][1] + o[2 * j] * math.sin(a), f"{where} ray {j} y")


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
    # Its observation branches show their observation and belief; picking one
    # draws its belief on the map until the next step.
    expected = page_tree_expectations(page, 0, 0)
    check(check_details(page, expected, "sim frame 0") > 0, "no belief node shows a belief")
    picked = next(i for i, row in shown_details(page).items() if row["mean"] is not None)
    pick_node(page, picked)
    check_picked(page, expected[picked], f"sim frame 0 node {picked}")

    for k in range(1, n + 1):
        page.press("ArrowRight")
        row = ep0[k - 1]
        check(text(page, "step-label") == f"Step {k} / {n}",
              f"after {k} presses the label is {text(page, 'step-label')!r}")
        check(attr(page, "#map #tree-node-mean", "cx") is None,
              f"step {k}: the picked tree node of another step's plan is still drawn")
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
    created = json.loads(run([args.rbplan, f"--server={args.server}", "--output=json",
                              "--seed=7", "create"]))
    session = created["name"]
    observation_dim = int(created["observationDim"])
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
    expand_tree(page)
    shown = page.evaluate("document.querySelectorAll('#tree .tree-node').length")
    check(shown == len(tree), f"fully expanded the page shows {shown} nodes, the JSON has "
          f"{len(tree)}")
    # Every belief node's observation and belief summary, against the plan's
    # JSON (PlanTreeNode.observation, .belief).
    expected = {}
    for i, n in enumerate(tree):
        b = n.get("belief")
        sd = None
        if b:
            for angle in b.get("angles", []):
                if angle.get("component", 0) == 2:
                    sd = float(angle["circularStddev"])
        expected[i] = {"observation": [float(v) for v in n.get("observation", [])],
                       "mean": [float(v) for v in b["mean"]] if b else None,
                       "covariance": [float(v) for v in b["covariance"]] if b else None,
                       "heading_sd": sd, "ess": float(b["normalizedEss"]) if b else None}
    under_action = [i for i, n in enumerate(tree)
                    if n["kind"] == "PLAN_TREE_NODE_KIND_BELIEF" and int(n.get("depth", 0)) > 0]
    check(len(under_action) >= 3, f"the tree has {len(under_action)} belief nodes under actions")
    for i in under_action:
        check(len(expected[i]["observation"]) == observation_dim
              and expected[i]["mean"] is not None,
              f"JSON node {i}: an RB-POMCPOW node without its observation or belief: {tree[i]}")
    summaries = check_details(page, expected, "CLI")
    check(summaries == len(under_action),
          f"{summaries} belief summaries shown, the JSON has {len(under_action)}")
    # The deepest belief node, picked, on the map.
    deepest = max(under_action, key=lambda i: int(tree[i].get("depth", 0)))
    pick_node(page, deepest)
    check(page.evaluate(f"document.querySelector('#tree .tree-node[data-index=\"{deepest}\"]')"
                        ".classList.contains('selected')"), "the picked node is not marked")
    check_picked(page, expected[deepest], f"CLI node {deepest}")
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
    # In process the trees come from the core, not the wire: their nodes
    # show observations and beliefs too.
    expand_tree(page)
    check(check_details(page, page_tree_expectations(page, 0, 0), "episode frame 0") > 0,
          "no belief node of the in-process tree shows a belief")
    no_errors(page)


def sar_page(args: argparse.Namespace, browser: Chromium) -> None:
    # Numbers of our own, none the model's defaults, so that what is drawn
    # can only have come from this config.
    landmarks = [{"mean": {"x": 3.0, "y": 2.0}, "victimProbability": 0.8,
                  "covariance": {"xx": 0.5, "xy": 0.1, "yy": 0.3}},
                 {"mean": {"x": 3.0, "y": -2.0}, "victimProbability": 0.3},
                 {"mean": {"x": 8.0, "y": 0.5}, "victimProbability": 0.6,
                  "covariance": {"xx": 0.25, "xy": 0.0, "yy": 0.25}}]
    sensing_range, scan_radius = 5.0, 2.25
    for filter_kind, particles in (("rbpf", 20), ("sirpf", 200)):
        where = f"SAR {filter_kind}"
        config = {"searchRescue": {"landmarks": landmarks, "sensingRange": sensing_range,
                                   "scanRadius": scan_radius, "maxSteps": 30},
                  "filter": {"kind": "FILTER_KIND_" + filter_kind.upper(),
                             "particles": particles}}
        out = os.path.join(args.out, f"sar-{filter_kind}")
        os.makedirs(out, exist_ok=True)
        config_path, html, steps_csv, episodes_csv, landmark_csv = (
            os.path.join(out, n) for n in ("config.json", "sar.html", "steps.csv",
                                           "episodes.csv", "landmarks.csv"))
        with open(config_path, "w") as f:
            json.dump(config, f)
        run([args.rbplan_sim, f"--server={args.server}", "--episodes=1", "--seed=4",
             "--iterations=40", "--progress=false", "--deadline=20s", "--html_particles=50",
             "--mode=unary", "--tree_depth=2", "--tree_steps=1",
             f"--config_json={config_path}", f"--html={html}", f"--steps_csv={steps_csv}",
             f"--episodes_csv={episodes_csv}", f"--landmark_csv={landmark_csv}"])
        steps, episode = read_csv(steps_csv), read_csv(episodes_csv)[0]
        rows = read_csv(landmark_csv)
        n_lm, n = len(landmarks), int(episode["steps"])
        check(len(rows) == n * n_lm, f"{where}: {len(rows)} landmark rows for {n} steps")
        page = browser.open_page("file://" + os.path.abspath(html), width=1400, height=1000)
        no_errors(page)
        check(page.evaluate("!document.getElementById('sar-panel').hidden"),
              f"{where}: the landmark panel is hidden")
        check(page.evaluate("Array.from(document.querySelectorAll('.sar-only')).every(n => !n.hidden)"),
              f"{where}: the SAR legend is hidden")
        check(page.evaluate("document.querySelectorAll('#map .sar-prior').length") == n_lm,
              f"{where}: not one prior per landmark")
        data = page.evaluate("JSON.parse(document.getElementById('episode-data').textContent)"
                             ".episodes[0].frames.map(f => f.belief ? f.belief.particles : [])")
        # Step 1's tree: a belief node's observation is (range, bearing,
        # detection) per landmark, null where not read; picked, one ray per
        # landmark read, from its pose mean along heading + bearing.
        check(page.evaluate("!document.getElementById('tree-section').hidden"),
              f"{where}: step 1's tree is not shown")
        expand_tree(page)
        nodes = page.evaluate("JSON.parse(document.getElementById('episode-data').textContent)"
                              ".episodes[0].frames[0].plan.trees[0].nodes")
        picked = next((i for i, node in enumerate(nodes) if node.get("belief") and any(
            v is not None for v in node["observation"][0::3])), None)
        check(picked is not None, f"{where}: no belief node with a reading in the tree")
        node = nodes[picked]
        check(len(node["observation"]) == 3 * n_lm, f"{where}: observation {node['observation']}")
        line = page.evaluate(f"document.querySelector('#tree .tree-node[data-index=\"{picked}\"]"
                             " > .detail.obs').textContent")
        read = [i for i in range(n_lm) if node["observation"][3 * i] is not None]
        check(all(f"L{i} (" in line for i in read) and line.count("L") == len(read),
              f"{where}: node {picked} prints {line!r}, read {read}")
        pick_node(page, picked)
        rays = page.evaluate("Array.from(document.querySelectorAll('#map .tree-obs-ray')).map(r =>"
                             " [Number(r.getAttribute('x2')), Number(r.getAttribute('y2'))])")
        check(len(rays) == len(read), f"{where}: {len(rays)} rays, {len(read)} landmarks read")
        m = node["belief"]["mean"]
        for (x2, y2), i in zip(rays, read):
            rho, phi = node["observation"][3 * i], node["observation"][3 * i + 1]
            close(x2, m[0] + rho * math.cos(m[2] + phi), f"{where} ray L{i} x")
            close(y2, m[1] + rho * math.sin(m[2] + phi), f"{where} ray L{i} y")
        scans_so_far: List[Dict[str, str]] = []
        for k in range(0, n + 1):
            if k > 0:
                page.press("ArrowRight")
            at = f"{where} frame {k}"
            check(text(page, "step-label") == f"Step {k} / {n}", f"{at}: {text(page, 'step-label')!r}")
            mine = [r for r in rows if int(r["step"]) == max(k, 1)]
            if k == 0:
                x, y = float(episode["start_x"]), float(episode["start_y"])
            else:
                step = steps[k - 1]
                x, y = float(step["true_x"]), float(step["true_y"])
                # The pose belief is the state's first three components.
                close(float(attr(page, "#belief-mean", "cx")), float(step["mean_x"]), f"{at} mean x")
                close(float(attr(page, "#belief-mean", "cy")), float(step["mean_y"]), f"{at} mean y")
                if step["action_name"] == "scan":
                    scans_so_far.append(step)
            # The sensors' reach around the true robot, the config's radii.
            for element, radius in (("#sar-sensing-range", sensing_range),
                                    ("#sar-scan-radius", scan_radius)):
                close(float(attr(page, f"#map {element}", "r")), radius, f"{at} {element} r")
                close(float(attr(page, f"#map {element}", "cx")), x, f"{at} {element} cx")
                close(float(attr(page, f"#map {element}", "cy")), y, f"{at} {element} cy")
            # One scan circle per scan so far, where it was taken.
            circles = page.evaluate("Array.from(document.querySelectorAll('#map .sar-scan')).map(c =>"
                                    " [Number(c.getAttribute('cx')), Number(c.getAttribute('cy')),"
                                    " Number(c.getAttribute('r'))])")
            check(len(circles) == len(scans_so_far),
                  f"{at}: {len(circles)} scans drawn, {len(scans_so_far)} taken")
            for (cx, cy, r), s in zip(circles, scans_so_far):
                close(cx, float(s["true_x"]), f"{at} scan x")
                close(cy, float(s["true_y"]), f"{at} scan y")
                close(r, scan_radius, f"{at} scan r")
            # The truth: positions, victims; visited from the step's row (none
            # at the start).
            truth = page.evaluate("Array.from(document.querySelectorAll('#map .sar-landmark')).map(r =>"
                                  " ({i: Number(r.getAttribute('data-landmark')),"
                                  " x: Number(r.getAttribute('x')) + Number(r.getAttribute('width')) / 2,"
                                  " y: Number(r.getAttribute('y')) + Number(r.getAttribute('height')) / 2,"
                                  " victim: r.getAttribute('data-victim'),"
                                  " visited: r.getAttribute('data-visited')}))")
            check([t["i"] for t in truth] == list(range(n_lm)), f"{at}: landmarks drawn {truth}")
            visited_now = 0
            for t, r in zip(truth, mine):
                close(t["x"], float(r["true_x"]), f"{at} L{t['i']} true x")
                close(t["y"], float(r["true_y"]), f"{at} L{t['i']} true y")
                check(t["victim"] == ("true" if r["victim"] == "1" else "false"), f"{at}: {t} vs {r}")
                want_visited = k > 0 and r["visited"] == "1"
                visited_now += want_visited
                check(t["visited"] == ("true" if want_visited else "false"), f"{at}: {t} vs {r}")
            victims = sum(r["victim"] == "1" for r in mine)
            check(page.evaluate("document.querySelectorAll('#map .sar-victim').length") == victims,
                  f"{at}: victims drawn")
            check(page.evaluate("document.querySelectorAll('#map .sar-visited').length") == visited_now,
                  f"{at}: visited marks drawn")
            found = sum(k > 0 and r["victim"] == "1" and r["visited"] == "1" for r in mine)
            check(attr(page, "#sar-summary", "data-found") == str(found), f"{at}: found")
            check(attr(page, "#sar-summary", "data-victims") == str(victims), f"{at}: victims")
            check(attr(page, "#sar-summary", "data-scans") == str(len(scans_so_far)), f"{at}: scans")
            # The belief's landmarks: the config's priors at the start, the
            # landmark CSV's after every update; one bar per landmark.
            means = page.evaluate("Array.from(document.querySelectorAll('#map .sar-landmark-mean'))"
                                  ".map(c => [Number(c.getAttribute('cx')), Number(c.getAttribute('cy'))])")
            bars_p = page.evaluate("Array.from(document.querySelectorAll('#sar-bars .sar-row'))"
                                   ".map(r => Number(r.getAttribute('data-p')))")
            check(len(means) == n_lm and len(bars_p) == n_lm, f"{at}: {means} {bars_p}")
            check(page.evaluate("document.querySelectorAll('#map .sar-landmark-ellipse').length")
                  == n_lm, f"{at}: landmark ellipses")
            for i in range(n_lm):
                if k == 0 and filter_kind == "sirpf":
                    # The joint SIR filter starts from draws of the priors:
                    # their sample moments, within 5 standard errors.
                    prior = landmarks[i]
                    cov = prior.get("covariance", {"xx": 1.0, "yy": 1.0})
                    p0 = prior["victimProbability"]
                    for got, mu, var in ((means[i][0], prior["mean"]["x"], cov["xx"]),
                                         (means[i][1], prior["mean"]["y"], cov["yy"]),
                                         (bars_p[i], p0, p0 * (1 - p0))):
                        check(abs(got - mu) < 5 * math.sqrt(var / particles),
                              f"{at} L{i}: the initial belief has {got}, its prior {mu}")
                    continue
                if k == 0:
                    # FastSLAM's landmark Gaussians start as the priors.
                    want = (landmarks[i]["mean"]["x"], landmarks[i]["mean"]["y"],
                            landmarks[i]["victimProbability"])
                else:
                    want = (float(mine[i]["mean_x"]), float(mine[i]["mean_y"]),
                            float(mine[i]["victim_probability"]))
                close(means[i][0], want[0], f"{at} L{i} belief x")
                close(means[i][1], want[1], f"{at} L{i} belief y")
                close(bars_p[i], want[2], f"{at} L{i} P(victim)")
            # Particles: the pose sampled (both filters), and one landmark
            # estimate per particle per landmark.
            drawn = page.evaluate("document.querySelectorAll('#particles .particle').length")
            check(drawn == min(particles, 50) == len(data[k]), f"{at}: {drawn} particles drawn")
            first = page.evaluate("(() => { const c = document.querySelector('#particles .particle "
                                  "circle'); return [Number(c.getAttribute('cx')),"
                                  " Number(c.getAttribute('cy'))]; })()")
            close(first[0], data[k][0]["s"][0], f"{at} particle 0 x")
            close(first[1], data[k][0]["s"][1], f"{at} particle 0 y")
            estimates = page.evaluate("document.querySelectorAll('#map .sar-particle-landmark').length")
            check(estimates == drawn * n_lm, f"{at}: {estimates} particle landmarks, {drawn} x {n_lm}")
        # The episode scanned and found a victim (both runs here end with the
        # scan that finds the last one), or the layers above were checked
        # empty.
        check(len(scans_so_far) > 0 and int(episode["victims_found"]) > 0,
              f"{where}: no scan or no victim found ({episode}); the checks saw too little")
        png = page.screenshot()
        check(png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10000, f"{where}: no screenshot")
        with open(os.path.join(args.out, f"sar-{filter_kind}.png"), "wb") as f:
            f.write(png)
        no_errors(page)


TEMPLATE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "client", "viewer",
                        "viewer.html")
DATA_MARKER = "/*RBPLAN_VIEWER_DATA*/"


def generic_episode(label: str, names: List[str], sampled_dim: int, sir: bool, frames: int,
                    particles: int, named: bool, unconfirmed: int) -> Dict:
    """An episode of a model without a scene, laid out as
    client/viewer/viewer_document.cc writes one (docs/VIEWER.md, The data):
    scenario.state, per frame the whole true state, per belief state_mean,
    state_variance and the particles as the wire lays them out (RBPF: s the
    sampled part, m and c the analytic Gaussian; SIR: s the whole state)."""
    dim = len(names)
    analytic = dim - sampled_dim
    out_frames = []
    for k in range(frames):
        truth = [0.5 * k + i - 0.25 * i * k for i in range(dim)]
        belief = None
        if k != unconfirmed:
            ps = []
            for j in range(particles):
                w = (j + 1) / (particles * (particles + 1) / 2)
                value = [truth[i] + 0.1 * (j - particles / 2) * (i + 1) / particles
                         for i in range(dim)]
                if sir:
                    ps.append({"w": w, "s": value})
                else:
                    c = [0.0] * (analytic * analytic)
                    for a in range(analytic):
                        c[a * analytic + a] = 0.01 * (a + 1) * (j + 1)
                    ps.append({"w": w, "s": value[:sampled_dim], "m": value[sampled_dim:], "c": c})
            mean = [sum(p["w"] * v for p, v in zip(ps, col)) for col in
                    zip(*[truth_plus(truth, j, particles) for j in range(particles)])]
            variance = [0.04 * (i + 1) / (k + 1) for i in range(dim)]
            pose = (mean + [None, None, None])[:3]
            cov = [None] * 9
            for r in range(min(dim, 3)):
                for c2 in range(min(dim, 3)):
                    cov[3 * r + c2] = variance[r] if r == c2 else 0.0
            belief = {"filter": "sirpf" if sir else "rbpf", "mean": pose, "covariance": cov,
                      "state_mean": mean, "state_variance": variance, "ess": 0.5,
                      "total_particles": particles + 7, "particles": ps}
        plan = None
        if k + 1 < frames:
            plan = {"action": k % 2, "action_name": ["step+", "declare"][k % 2], "q": 1.0,
                    "visits": 10, "iterations": 20, "plan_ms": 1.5, "call_ms": 2.0,
                    "tree_nodes": 5, "max_depth_reached": 2, "stop_reason": "iterations",
                    "actions": [{"action": 0, "name": "step+", "visits": 12, "q": 0.5},
                                {"action": 1, "name": "declare", "visits": 8, "q": -0.25}],
                    "tree_depth": -1, "trees": []}
        out_frames.append({"step": k, "true_state": truth,
                           "action_taken": "" if k == 0 else "step+", "reward": -1.0 * (k > 0),
                           "update": "unconfirmed" if k == unconfirmed else "applied",
                           "belief": belief, "plan": plan})
    return {"label": label, "episode": 0, "world_seed": 1, "session_seed": 2, "session": "",
            "filter": "sirpf" if sir else "rbpf", "planner": "rb-pomcpow",
            "scenario": {"model": "", "landmarks": [], "obstacles": [],
                         "state": {"model": "light-dark" if named else "", "names": names,
                                   "sampled_dim": sampled_dim, "analytic_dim": analytic},
                         "max_steps": 0},
            "outcome": "goal", "steps": frames - 1, "discounted_return": 90.0,
            "undiscounted_return": 95.0, "upper_bound": None, "status": "", "frames": out_frames}


def truth_plus(truth: List[float], j: int, particles: int) -> List[float]:
    return [t + 0.1 * (j - particles / 2) * (i + 1) / particles for i, t in enumerate(truth)]


def generic_page(args: argparse.Namespace, browser: Chromium) -> None:
    episodes = [generic_episode("light-dark d=4", ["s0", "s1", "s2", "s3"], 1, False, frames=7,
                                particles=25, named=True, unconfirmed=3),
                generic_episode("sir 2+1", ["x1", "x2", "x3"], 2, True, frames=4, particles=40,
                                named=False, unconfirmed=-1)]
    document = {"format": "rbplan-viewer/1", "title": "generic view", "generator": "browser_test",
                "particle_cap": 300, "episodes": episodes}
    with open(TEMPLATE, encoding="utf-8") as f:
        template = f.read()
    check(template.count(DATA_MARKER) == 1, "the template has no data marker")
    html = os.path.join(args.out, "generic.html")
    with open(html, "w", encoding="utf-8") as f:
        f.write(template.replace(DATA_MARKER, json.dumps(document).replace("<", "\\u003c")))
    page = browser.open_page("file://" + os.path.abspath(html), width=1400, height=1400)
    no_errors(page)

    def charts() -> List[Dict]:
        return page.evaluate("""Array.from(document.querySelectorAll('#component-charts .component-chart'))
            .map(c => ({i: Number(c.getAttribute('data-component')), kind: c.getAttribute('data-kind'),
                        name: c.querySelector('.chart-name').textContent,
                        label: c.querySelector('.chart-kind').textContent,
                        truth: Array.from(c.querySelectorAll('.truth-point')).map(p =>
                          [Number(p.getAttribute('data-frame')), Number(p.getAttribute('data-value'))]),
                        mean: Array.from(c.querySelectorAll('.mean-point')).map(p =>
                          [Number(p.getAttribute('data-frame')), Number(p.getAttribute('data-value')),
                           Number(p.getAttribute('data-sd'))]),
                        band: c.querySelectorAll('.band').length,
                        cursor: Number(c.querySelector('.cursor').getAttribute('x1'))}))""")

    def marks() -> List[Dict]:
        return page.evaluate("""Array.from(document.querySelectorAll('#scatter .particle-mark')).map(m => ({
            w: Number(m.getAttribute('data-w')), x: Number(m.getAttribute('data-x')),
            y: Number(m.getAttribute('data-y')),
            r: m.querySelector('circle') ? Number(m.querySelector('circle').getAttribute('r')) : null}))""")

    def pick(axis: str, component: int) -> None:
        page.evaluate(f"(() => {{ const s = document.getElementById('scatter-{axis}');"
                      f" s.value = '{component}'; s.dispatchEvent(new Event('change')); }})()")

    def check_scatter(ep: Dict, k: int, cx: int, cy: int, where: str) -> None:
        frame = ep["frames"][k]
        sampled = ep["scenario"]["state"]["sampled_dim"]

        def value(p: Dict, i: int) -> float:
            return p["s"][i] if i < sampled or "m" not in p else p["m"][i - sampled]
        got = marks()
        ps = frame["belief"]["particles"] if frame["belief"] else []
        check(len(got) == len(ps), f"{where}: {len(got)} particle marks, the belief has {len(ps)}")
        for j, (m, p) in enumerate(zip(got, ps)):
            close(m["x"], value(p, cx), f"{where} particle {j} x")
            close(m["y"], value(p, cy), f"{where} particle {j} y")
        # Heavier particles are drawn bigger.
        radii = [m["r"] for m in sorted(got, key=lambda m: m["w"])]
        check(all(a <= b for a, b in zip(radii, radii[1:])) and (not radii or radii[0] < radii[-1]),
              f"{where}: mark sizes do not grow with weight: {radii}")
        truth = frame["true_state"]
        close(float(attr(page, "#scatter-truth", "data-x")), truth[cx], f"{where} truth x")
        close(float(attr(page, "#scatter-truth", "data-y")), truth[cy], f"{where} truth y")
        if frame["belief"]:
            close(float(attr(page, "#scatter-mean", "data-x")), frame["belief"]["state_mean"][cx],
                  f"{where} mean x")
            close(float(attr(page, "#scatter-mean", "data-y")), frame["belief"]["state_mean"][cy],
                  f"{where} mean y")
        else:
            check(attr(page, "#scatter-mean", "cx") is None, f"{where}: a mean without a belief")

    for e, ep in enumerate(episodes):
        where = f"generic episode {e}"
        if e > 0:
            page.evaluate(f"(() => {{ const s = document.getElementById('episode-select');"
                          f" s.value = '{e}'; s.dispatchEvent(new Event('change')); }})()")
        st = ep["scenario"]["state"]
        names, sampled = st["names"], st["sampled_dim"]
        frames = ep["frames"]
        check(page.evaluate("document.getElementById('map-wrap').hidden && "
                            "document.getElementById('zoom-panel').hidden && "
                            "!document.getElementById('generic').hidden"),
              f"{where}: the map is shown, or the generic view is not")
        check(page.evaluate("document.querySelectorAll('#map *').length") == 0,
              f"{where}: something is drawn on the map")
        got = charts()
        check(len(got) == len(names), f"{where}: {len(got)} charts for {len(names)} components")
        for i, c in enumerate(got):
            kind = "sampled" if i < sampled else "analytic"
            check(c["i"] == i and c["name"] == names[i] and c["kind"] == kind
                  and c["label"].startswith(kind), f"{where}: chart {i} is {c}")
            truth = [(k, f["true_state"][i]) for k, f in enumerate(frames)]
            means = [(k, f["belief"]["state_mean"][i], math.sqrt(f["belief"]["state_variance"][i]))
                     for k, f in enumerate(frames) if f["belief"]]
            check(len(c["truth"]) == len(frames), f"{where} chart {i}: {len(c['truth'])} truth "
                  f"points for {len(frames)} frames")
            check(len(c["mean"]) == len(means), f"{where} chart {i}: {len(c['mean'])} mean points "
                  f"for {len(means)} beliefs")
            for (k, v), (gk, gv) in zip(truth, c["truth"]):
                check(k == gk, f"{where} chart {i}: truth point of frame {gk}, expected {k}")
                close(gv, v, f"{where} chart {i} truth at frame {k}")
            for (k, v, sd), (gk, gv, gsd) in zip(means, c["mean"]):
                check(k == gk, f"{where} chart {i}: mean point of frame {gk}, expected {k}")
                close(gv, v, f"{where} chart {i} mean at frame {k}")
                close(gsd, sd, f"{where} chart {i} sigma at frame {k}")
            check(c["band"] == 1, f"{where} chart {i}: no 2-sigma band")
        # The scatter's defaults: the first sampled and the first analytic.
        cx = int(page.evaluate("document.getElementById('scatter-x').value"))
        cy = int(page.evaluate("document.getElementById('scatter-y').value"))
        check((cx, cy) == (0, sampled), f"{where}: the scatter shows ({cx}, {cy}), expected "
              f"(0, {sampled})")
        check(names[cy] in page.evaluate("document.getElementById('scatter-y-title').textContent"),
              f"{where}: the vertical axis is not named {names[cy]}")
        cursors = []
        for k in range(len(frames)):
            if k > 0:
                page.press("ArrowRight")
            check(text(page, "step-label") == f"Step {k} / {len(frames) - 1}",
                  f"{where}: {text(page, 'step-label')!r}")
            check_scatter(ep, k, cx, cy, f"{where} frame {k}")
            cursors.append(charts()[0]["cursor"])
            check(names[0] in text(page, "true-state"), f"{where}: the true state is not by name")
        check(all(a < b for a, b in zip(cursors, cursors[1:])), f"{where}: the cursor did not move")
        # Other components, picked.
        last = len(names) - 1
        pick("x", last)
        pick("y", 0)
        check_scatter(ep, len(frames) - 1, last, 0, f"{where} picked ({last}, 0)")
        page.press("Home")
        check_scatter(ep, 0, last, 0, f"{where} picked, frame 0")
        no_errors(page)
    png = page.screenshot()
    with open(os.path.join(args.out, "generic.png"), "wb") as f:
        f.write(png)
    # Back to the first episode: its charts again, the map still unused.
    page.evaluate("(() => { const s = document.getElementById('episode-select'); s.value = '0';"
                  " s.dispatchEvent(new Event('change')); })()")
    check(len(charts()) == 4, "episode 0's charts are not back")
    no_errors(page)


@contextlib.contextmanager
def plugin_server(args: argparse.Namespace):
    """A server of its own with the light-dark plug-in; yields its address
    and the plug-in directory."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "clients"))
    from with_server import Server  # noqa: E402
    with tempfile.TemporaryDirectory() as workdir:
        # The loader refuses a plug-in others may change, and the build
        # tree's plug-in folder holds broken fixtures too: a directory of
        # its own.
        os.chmod(workdir, 0o755)
        plugin_dir = os.path.join(workdir, "models")
        os.mkdir(plugin_dir)
        os.chmod(plugin_dir, 0o755)
        target = os.path.join(plugin_dir, "liblight_dark.so")
        shutil.copyfile(args.plugin, target)
        os.chmod(target, 0o755)
        server = Server(args.server_binary, ["--metrics-port=-1", "--workers=2",
                                             f"--model-plugin-dir={plugin_dir}"],
                        startup_timeout=30.0)
        try:
            server.wait_listening()
            yield server.address, plugin_dir
        finally:
            server.process.terminate()
            server.process.wait(timeout=30)


def plugin_sim_page(args: argparse.Namespace, browser: Chromium) -> None:
    out = os.path.join(args.out, "plugin-sim")
    os.makedirs(out, exist_ok=True)
    config_path, html, steps_csv, episodes_csv = (
        os.path.join(out, n) for n in ("config.json", "sim.html", "steps.csv", "episodes.csv"))
    with open(config_path, "w") as f:
        json.dump({"named": {"model": "light-dark", "parameters": {"dimension": 3}},
                   "filter": {"kind": "FILTER_KIND_RBPF", "particles": 40}}, f)
    with plugin_server(args) as (address, plugin_dir):
        run([args.rbplan_sim, f"--server={address}", f"--model-plugin-dir={plugin_dir}",
             "--episodes=1", "--seed=3", "--iterations=20", "--mode=unary", "--progress=false",
             "--deadline=20s", f"--config_json={config_path}", f"--html={html}",
             f"--steps_csv={steps_csv}", f"--episodes_csv={episodes_csv}"])
    steps, episode = read_csv(steps_csv), read_csv(episodes_csv)[0]
    n = int(episode["steps"])
    check(len(steps) == n and n > 0, f"{len(steps)} step rows for {n} steps")
    page = browser.open_page("file://" + os.path.abspath(html), width=1400, height=1200)
    no_errors(page)
    check(page.evaluate("document.getElementById('map-wrap').hidden && "
                        "!document.getElementById('generic').hidden"), "no generic view")
    doc = page.evaluate("JSON.parse(document.getElementById('episode-data').textContent)")
    st = doc["episodes"][0]["scenario"]["state"]
    check(st["model"] == "light-dark" and st["names"] == ["s0", "s1", "s2"]
          and st["sampled_dim"] == 1, f"scenario.state {st}")
    truth = [[float(episode[c]) for c in ("start_x", "start_y", "start_theta")]] + [
        [float(r[c]) for c in ("true_x", "true_y", "true_theta")] for r in steps]
    means = {k + 1: [float(r[c]) for c in ("mean_x", "mean_y", "mean_theta")]
             for k, r in enumerate(steps) if r.get("update", "applied") != "unconfirmed"}
    charts = page.evaluate("""Array.from(document.querySelectorAll('#component-charts .component-chart'))
        .map(c => ({kind: c.getAttribute('data-kind'),
                    truth: Array.from(c.querySelectorAll('.truth-point')).map(p =>
                      [Number(p.getAttribute('data-frame')), Number(p.getAttribute('data-value'))]),
                    mean: Array.from(c.querySelectorAll('.mean-point')).map(p =>
                      [Number(p.getAttribute('data-frame')), Number(p.getAttribute('data-value'))])}))""")
    check([c["kind"] for c in charts] == ["sampled", "analytic", "analytic"], f"charts {charts}")
    for i, c in enumerate(charts):
        check([k for k, _ in c["truth"]] == list(range(n + 1)), f"chart {i}: truth frames {c['truth']}")
        for k, v in c["truth"]:
            close(v, truth[k][i], f"chart {i} truth at frame {k}")
        check(len(c["mean"]) >= len(means), f"chart {i}: {len(c['mean'])} mean points")
        for k, v in c["mean"]:
            if k in means:
                close(v, means[k][i], f"chart {i} mean at frame {k}")
    for k in range(n + 1):
        if k > 0:
            page.press("ArrowRight")
        drawn = page.evaluate("document.querySelectorAll('#scatter .particle-mark').length")
        frame = doc["episodes"][0]["frames"][k]
        want = len(frame["belief"]["particles"]) if frame["belief"] else 0
        check(drawn == want and (want == 40 or not frame["belief"]),
              f"frame {k}: {drawn} marks, the belief has {want}")
        close(float(attr(page, "#scatter-truth", "data-x")), truth[k][0], f"frame {k} truth x")
        close(float(attr(page, "#scatter-truth", "data-y")), truth[k][1], f"frame {k} truth y")
    check(text(page, "outcome").startswith(f"{episode['outcome']} after {n} steps"),
          f"outcome {text(page, 'outcome')!r}, the CSV {episode['outcome']!r}")
    with open(os.path.join(args.out, "plugin-sim.png"), "wb") as f:
        f.write(page.screenshot())
    no_errors(page)


def plugin_plan_page(args: argparse.Namespace, browser: Chromium) -> None:
    with plugin_server(args) as (address, _):
        config = {"named": {"model": "light-dark", "parameters": {"dimension": 4}},
                  "filter": {"kind": "FILTER_KIND_RBPF", "particles": 60}}
        created = json.loads(run([args.rbplan, f"--server={address}", "--output=json",
                                  "--seed=5", f"--config_json={json.dumps(config)}",
                                  "create"]))
        session = created["name"]
        belief = json.loads(run([args.rbplan, f"--server={address}", "--output=json",
                                 "belief", session]))
        html = os.path.join(args.out, "plugin-plan.html")
        run([args.rbplan, f"--server={address}", "--output=json", "--iterations=30",
             f"--html={html}", "plan", session])
        run([args.rbplan, f"--server={address}", "delete", session])
    page = browser.open_page("file://" + os.path.abspath(html), width=1400, height=1200)
    no_errors(page)
    doc = page.evaluate("JSON.parse(document.getElementById('episode-data').textContent)")
    episode = doc["episodes"][0]
    st = episode["scenario"]["state"]
    check(episode["scenario"]["model"] == "" and st["model"] == "light-dark"
          and st["names"] == ["s0", "s1", "s2", "s3"] and st["sampled_dim"] == 1
          and st["analytic_dim"] == 3, f"the plug-in's scenario: {episode['scenario']}")
    check(page.evaluate("document.getElementById('map-wrap').hidden && "
                        "!document.getElementById('generic').hidden"), "no generic view")
    frame = episode["frames"][0]
    check(frame["true_state"] is None, "the CLI's page has a true state")
    b = frame["belief"]
    summary_mean = [float(v) for v in belief["summary"]["mean"]]
    values_close(b["state_mean"], summary_mean, "state_mean against GetBelief")
    kinds = page.evaluate("Array.from(document.querySelectorAll('#component-charts "
                          ".component-chart')).map(c => [c.getAttribute('data-kind'), "
                          "c.querySelectorAll('.mean-point').length, "
                          "c.querySelectorAll('.truth-point').length])")
    check(kinds == [["sampled", 1, 0]] + [["analytic", 1, 0]] * 3, f"charts {kinds}")
    marks = page.evaluate("Array.from(document.querySelectorAll('#scatter .particle-mark')).map(m =>"
                          " [Number(m.getAttribute('data-x')), Number(m.getAttribute('data-y'))])")
    wire = belief["particles"]
    check(len(wire) > 1 and len(marks) == min(len(wire), 300) == len(b["particles"]),
          f"{len(marks)} marks, GetBelief has {len(wire)} particles")
    # The page holds the heaviest, in the wire's order.
    wire = [p for p in wire if any(math.isclose(float(p.get("weight", 0.0)), q["w"], rel_tol=1e-6)
                                   for q in b["particles"])][:len(marks)] if len(wire) > 300 else wire
    for j, ((x, y), p) in enumerate(zip(marks, wire)):
        close(x, float(p["sampled"][0]), f"particle {j} sampled")
        close(y, float(p["mean"][0]), f"particle {j} analytic mean")
    no_errors(page)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rbplan-sim", required=True)
    parser.add_argument("--rbplan", required=True)
    parser.add_argument("--rbplan-episode", required=True)
    parser.add_argument("--server", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--server-binary", required=True)
    parser.add_argument("--plugin", required=True, help="the light-dark example plug-in")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    cases: List[Callable[[argparse.Namespace, Chromium], None]] = [sim_page, cli_page,
                                                                    episode_page, sar_page,
                                                                    generic_page, plugin_plan_page,
                                                                    plugin_sim_page]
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
