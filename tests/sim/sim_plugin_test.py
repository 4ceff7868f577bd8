#!/usr/bin/python3
"""rbplan-sim and rbplan-load end to end on a plug-in model (issue 27, item 3).

    sim_plugin_test.py --rbplan-sim PATH --rbplan-load PATH --server-binary PATH
                       --plugin PATH

Copies the light-dark plug-in into a directory of its own (mode 0755: the
loader refuses files others can write, and the build tree's plug-in folder
holds the broken fixtures too), starts rbplan-server --model-plugin-dir on a
free loopback port (tests/clients/with_server.py's Server), and plays short
light-dark episodes with rbplan-sim --model-plugin-dir in Run and unary
modes: the episodes' CSV rows add up, the outcomes are the plug-in's event
names or the step limit, the upper bound is nan, both modes play the same
episodes, and a run without the flag is refused at once. rbplan-load
--model-plugin-dir then steps light-dark worlds in step and run modes,
every call answered and the episodes replaced as they end. Prints
"N passed, M failed" last; the exit code is ctest's verdict.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
from typing import Dict, List, Tuple

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "clients"))
from script_checks import run_named_checks  # noqa: E402
from with_server import Server  # noqa: E402

# Short episodes: four coordinates, at most 8 steps, a small belief and
# a fixed iteration cap (reproducible whatever the machine's speed).
MAX_STEPS = 8
DISCOUNT = 0.9
CONFIG = {"named": {"model": "light-dark",
                    "parameters": {"dimension": 4, "max_steps": MAX_STEPS,
                                   "discount": DISCOUNT}}}
COMMON = ["--episodes=2", "--seed=11", "--iterations=20", "--particles=50", "--progress=false"]
TIMING = {"plan_ms", "call_ms", "mean_plan_ms", "wall_s", "session"}


def read_csv(path: str) -> List[Dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


class Sim:
    def __init__(self, binary: str, server: str, plugin_dir: str, workdir: str):
        self.binary, self.server, self.plugin_dir, self.workdir = (binary, server, plugin_dir,
                                                                   workdir)
        self.runs = 0

    def run(self, *flags: str, plugins: bool = True,
            expect_code: int = 0) -> Tuple[str, str, str, str]:
        self.runs += 1
        steps = os.path.join(self.workdir, f"steps{self.runs}.csv")
        episodes = os.path.join(self.workdir, f"episodes{self.runs}.csv")
        command = [self.binary, f"--server={self.server}", f"--steps_csv={steps}",
                   f"--episodes_csv={episodes}", f"--config_json={json.dumps(CONFIG)}", *flags]
        if plugins:
            command.append(f"--model-plugin-dir={self.plugin_dir}")
        done = subprocess.run(command, capture_output=True, text=True, timeout=200)
        assert done.returncode == expect_code, (
            f"{' '.join(command)}: exit {done.returncode}\n{done.stdout}\n{done.stderr}")
        return done.stdout, done.stderr, steps, episodes


def check_episodes(out: str, steps: List[Dict[str, str]],
                   episodes: List[Dict[str, str]]) -> None:
    assert [int(e["episode"]) for e in episodes] == [0, 1], episodes
    for e in episodes:
        index = int(e["episode"])
        assert int(e["world_seed"]) == 11 + index, e
        assert e["error"] == "", e
        # light-dark's terminal events by name, or the step limit.
        assert e["outcome"] in ("goal", "miss", "step-limit"), e
        assert e["upper_bound"] == "nan", e
        mine = [s for s in steps if int(s["episode"]) == index]
        assert len(mine) == int(e["steps"]) <= MAX_STEPS, (len(mine), e)
        if e["outcome"] == "step-limit":
            assert int(e["steps"]) == MAX_STEPS, e
        else:
            # A terminal event comes only from declaring (action 0).
            assert mine[-1]["action_name"] == "declare", mine[-1]
        rewards = [float(s["reward"]) for s in mine]
        assert math.isclose(sum(rewards), float(e["return"]), rel_tol=1e-9, abs_tol=1e-9), e
        discounted = sum(r * DISCOUNT ** k for k, r in enumerate(rewards))
        assert math.isclose(discounted, float(e["discounted_return"]), rel_tol=1e-9,
                            abs_tol=1e-9), e
        for s in mine:
            assert 0 <= int(s["action"]) < 9, s  # 2 d + 1 actions
            assert s["update"] == "applied", s
            assert 0.0 < float(s["ess"]) <= 1.0, s
            # The pose columns are x1, x2, x3: finite, with a belief around them.
            for key in ("true_x", "true_y", "true_theta", "mean_x", "mean_y", "mean_theta"):
                assert math.isfinite(float(s[key])), s
            assert float(s["cov_x_x"]) > 0 and float(s["cov_y_y"]) > 0, s
    # The text output agrees with the CSV.
    lines = re.findall(r"^episode (\d+): outcome=(\S+)", out, re.M)
    assert [(int(i), o) for i, o in lines] == [(int(e["episode"]), e["outcome"])
                                               for e in episodes], (lines, out)
    events = [e["outcome"] for e in episodes if e["outcome"] != "step-limit"]
    if events:
        match = re.search(r"^  terminal events: (.*)$", out, re.M)
        assert match, out
        for name in set(events):
            assert f"{name} {events.count(name)} (" in match.group(1), (name, match.group(1))
    else:
        assert "terminal events" not in out, out
    assert re.search(r"upper bound nan \(mean\)", out), out


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rbplan-sim", required=True)
    parser.add_argument("--rbplan-load", required=True)
    parser.add_argument("--server-binary", required=True)
    parser.add_argument("--plugin", required=True)
    args = parser.parse_args()

    def on_signal(signum, _frame):
        raise SystemExit(f"sim_plugin_test: got signal {signum}")
    signal.signal(signal.SIGTERM, on_signal)

    with tempfile.TemporaryDirectory() as workdir:
        plugin_dir = os.path.join(workdir, "models")
        os.mkdir(plugin_dir)
        os.chmod(plugin_dir, 0o755)
        target = os.path.join(plugin_dir, "liblight_dark.so")
        shutil.copyfile(args.plugin, target)
        os.chmod(target, 0o755)
        os.chmod(workdir, 0o755)

        server = Server(args.server_binary,
                        ["--metrics-port=-1", "--workers=2", f"--model-plugin-dir={plugin_dir}"],
                        startup_timeout=30.0)
        try:
            server.wait_listening()
            sim = Sim(args.rbplan_sim, server.address, plugin_dir, workdir)
            results: Dict[str, Tuple[List[Dict[str, str]], List[Dict[str, str]]]] = {}

            def mode(name: str) -> None:
                out, _, steps_path, episodes_path = sim.run(*COMMON, f"--mode={name}")
                steps, episodes = read_csv(steps_path), read_csv(episodes_path)
                check_episodes(out, steps, episodes)
                results[name] = (steps, episodes)

            def same_in_both_modes() -> None:
                # The world's draws depend on the seed alone, and the belief
                # and plans on the session's seed and the iteration cap.
                strip = lambda rows: [{k: v for k, v in r.items() if k not in TIMING}
                                      for r in rows]
                assert strip(results["run"][0]) == strip(results["unary"][0])
                assert strip(results["run"][1]) == strip(results["unary"][1])

            def page_charts_every_component() -> None:
                # The generic view's truth is the whole state (4 components
                # here); its first three are the steps CSV's true_x, true_y,
                # true_theta, which the page must agree with.
                page = os.path.join(workdir, "episodes.html")
                _, _, steps_path, _ = sim.run(*COMMON, "--mode=run", f"--html={page}")
                with open(page, encoding="utf-8") as f:
                    html = f.read()
                found = re.search(r'<script id="episode-data" type="application/json">(.*?)</script>',
                                  html, re.S)
                assert found, "no episode data in the page"
                doc = json.loads(found.group(1))
                all_rows = read_csv(steps_path)
                assert all_rows, "no steps"
                rows = [r for r in all_rows if r["episode"] == all_rows[0]["episode"]]
                frames = doc["episodes"][0]["frames"]
                assert len(frames) == len(rows) + 1, (len(frames), len(rows))
                for frame in frames:
                    truth = frame["true_state"]
                    assert len(truth) == 4 and all(math.isfinite(v) for v in truth), truth
                for row, frame in zip(rows, frames[1:]):
                    for name, value in zip(("true_x", "true_y", "true_theta"),
                                           frame["true_state"]):
                        # The page prints 9 significant digits (json_writer.cc).
                        assert math.isclose(float(row[name]), value, rel_tol=1e-8,
                                            abs_tol=1e-12), (name, row[name], value)

            def refused_without_the_flag() -> None:
                _, err, _, _ = sim.run(*COMMON, plugins=False, expect_code=2)
                assert "light-dark" in err and "--model-plugin-dir" in err, err

            def refused_with_a_bad_directory() -> None:
                _, err, _, _ = sim.run(*COMMON, "--model-plugin-dir=/no/such/dir",
                                       plugins=False, expect_code=2)
                assert "/no/such/dir" in err, err

            def load(load_mode: str) -> None:
                # 30 steps of episodes of at most MAX_STEPS on one session:
                # the session is replaced at least 30 / MAX_STEPS - 1 times.
                command = [args.rbplan_load, f"--server={server.address}",
                           f"--model-plugin-dir={plugin_dir}", f"--mode={load_mode}",
                           "--calls=30", "--concurrency=1", "--sessions=1", "--particles=50",
                           "--iterations=10", "--budget=500ms", "--deadline-margin=5s",
                           f"--config_json={json.dumps(CONFIG)}", "--format=json"]
                done = subprocess.run(command, capture_output=True, text=True, timeout=120)
                assert done.returncode == 0, (done.returncode, done.stdout, done.stderr)
                report = json.loads(done.stdout)
                assert report["options"]["scenario"] == "light-dark", report["options"]
                assert (report["count"], report["ok"], report["failed"]) == (30, 30, 0), report
                assert report["episodes_restarted"] >= 30 // MAX_STEPS - 1, report

            def load_refused_without_the_flag() -> None:
                command = [args.rbplan_load, f"--server={server.address}", "--mode=step",
                           "--calls=5", f"--config_json={json.dumps(CONFIG)}"]
                done = subprocess.run(command, capture_output=True, text=True, timeout=60)
                assert done.returncode != 0, (done.stdout, done.stderr)
                assert "light-dark" in done.stderr, done.stderr

            return run_named_checks([
                ("run mode", lambda: mode("run")),
                ("unary mode", lambda: mode("unary")),
                ("same episodes in both modes", same_in_both_modes),
                ("the page charts every state component", page_charts_every_component),
                ("refused without --model-plugin-dir", refused_without_the_flag),
                ("refused with a directory that does not load", refused_with_a_bad_directory),
                ("rbplan-load step mode", lambda: load("step")),
                ("rbplan-load run mode", lambda: load("run")),
                ("rbplan-load refused without --model-plugin-dir", load_refused_without_the_flag),
            ])
        except RuntimeError as error:
            print(f"sim_plugin_test: FAIL: {error}", flush=True)
            return 1
        finally:
            code = server.stop()
            print(f"sim_plugin_test: server exited with {code}", flush=True)


if __name__ == "__main__":
    sys.exit(main())
