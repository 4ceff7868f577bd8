#!/usr/bin/python3
"""rbplan-sim end to end against a live server (started by with_server.py).

    sim_cli_test.py --rbplan-sim PATH --server HOST:PORT

Runs the binary in Run and unary modes over a few short episodes, parses the
CSV files it writes and checks them against each other and against the
printed summary. Prints "N passed, 0 failed" last (the launcher's --expect).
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
import tempfile
from typing import Callable, Dict, List, Tuple

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "clients"))
from script_checks import run_named_checks  # noqa: E402

STEP_COLUMNS = ["episode", "step", "true_x", "true_y", "true_theta", "action", "action_name",
                "reward", "mean_x", "mean_y", "mean_theta", "cov_x_x", "cov_x_y", "cov_x_theta",
                "cov_y_x", "cov_y_y", "cov_y_theta", "cov_theta_x", "cov_theta_y",
                "cov_theta_theta", "ess", "resampled", "plan_q", "plan_visits",
                "plan_iterations", "plan_ms", "call_ms", "update"]
EPISODE_COLUMNS = ["episode", "world_seed", "session_seed", "outcome", "steps", "return",
                   "discounted_return", "upper_bound", "start_x", "start_y", "start_theta",
                   "mean_plan_ms", "wall_s", "session", "retries", "error"]
SAR_EPISODE_COLUMNS = EPISODE_COLUMNS + ["victims_total", "victims_found", "scans"]
LANDMARK_COLUMNS = ["episode", "step", "landmark", "true_x", "true_y", "victim", "visited",
                    "distance", "mean_x", "mean_y", "cov_x_x", "cov_x_y", "cov_y_x", "cov_y_y",
                    "victim_probability", "belief_visited"]
# Columns that measure time: they differ between any two runs.
TIMING = {"plan_ms", "call_ms", "mean_plan_ms", "wall_s", "session"}


def read_csv(path: str, columns: List[str]) -> List[Dict[str, str]]:
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        assert header == columns, f"{path}: header {header}"
        rows = [dict(zip(header, row)) for row in reader]
        for row in rows:
            assert len(row) == len(columns), f"{path}: short row {row}"
        return rows


class Sim:
    def __init__(self, binary: str, server: str, workdir: str):
        self.binary, self.server, self.workdir = binary, server, workdir
        self.runs = 0

    def run(self, *flags: str, expect_code: int = 0) -> Tuple[str, str, str, str]:
        self.runs += 1
        steps = os.path.join(self.workdir, f"steps{self.runs}.csv")
        episodes = os.path.join(self.workdir, f"episodes{self.runs}.csv")
        command = [self.binary, f"--server={self.server}", f"--steps_csv={steps}",
                   f"--episodes_csv={episodes}", *flags]
        done = subprocess.run(command, capture_output=True, text=True, timeout=240)
        assert done.returncode == expect_code, (
            f"{' '.join(command)}: exit {done.returncode}\n{done.stdout}\n{done.stderr}")
        return done.stdout, done.stderr, steps, episodes


def check_episode_consistency(steps: List[Dict[str, str]], episodes: List[Dict[str, str]],
                              seed: int, discount: float = 0.95, max_steps: int = 50) -> None:
    for e in episodes:
        index = int(e["episode"])
        assert int(e["world_seed"]) == seed + index, e
        assert int(e["session_seed"]) == seed + index + 1000, e
        assert e["outcome"] in ("goal", "obstacle", "step-limit"), e
        assert e["error"] == "" and e["retries"] == "0", e
        mine = [s for s in steps if int(s["episode"]) == index]
        assert len(mine) == int(e["steps"]), (len(mine), e)
        assert [int(s["step"]) for s in mine] == list(range(1, len(mine) + 1))
        rewards = [float(s["reward"]) for s in mine]
        assert math.isclose(sum(rewards), float(e["return"]), rel_tol=1e-9, abs_tol=1e-9)
        discounted = sum(r * discount ** k for k, r in enumerate(rewards))
        assert math.isclose(discounted, float(e["discounted_return"]), rel_tol=1e-9,
                            abs_tol=1e-9)
        if e["outcome"] == "step-limit":
            assert int(e["steps"]) == max_steps, e
        else:
            assert int(e["steps"]) <= max_steps, e
        for s in mine:
            assert 0.0 < float(s["ess"]) <= 1.0, s
            assert float(s["cov_x_x"]) > 0 and float(s["cov_y_y"]) > 0, s
            assert math.isclose(float(s["cov_x_y"]), float(s["cov_y_x"]), rel_tol=1e-9), s
            assert int(s["plan_iterations"]) == 10, s
            assert 0 <= int(s["action"]) < 6, s
            assert s["update"] == "applied", s


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rbplan-sim", required=True)
    parser.add_argument("--server", required=True)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as workdir:
        sim = Sim(args.rbplan_sim, args.server, workdir)
        common = ["--episodes=3", "--seed=40", "--iterations=10", "--particles=50",
                  "--progress=false"]
        results: Dict[str, Tuple[List[Dict[str, str]], List[Dict[str, str]]]] = {}

        def mode_run(mode: str, concurrency: int) -> None:
            out, _, steps_path, episodes_path = sim.run(*common, f"--mode={mode}",
                                                        f"--concurrency={concurrency}",
                                                        "--print_steps")
            steps = read_csv(steps_path, STEP_COLUMNS)
            episodes = read_csv(episodes_path, EPISODE_COLUMNS)
            assert [int(e["episode"]) for e in episodes] == [0, 1, 2], episodes
            check_episode_consistency(steps, episodes, seed=40)
            # The text output says the same as the CSV.
            assert len(re.findall(r"^episode \d+: outcome=", out, re.M)) == 3, out
            assert re.search(r"^summary: 3 episodes", out, re.M), out
            counts = {o: sum(e["outcome"] == o for e in episodes)
                      for o in ("goal", "obstacle", "step-limit")}
            match = re.search(r"goal (\d+) .*obstacle (\d+) .*step limit (\d+)", out)
            assert match, out
            assert [int(g) for g in match.groups()] == [counts["goal"], counts["obstacle"],
                                                        counts["step-limit"]], (match, counts)
            mean_return = sum(float(e["return"]) for e in episodes) / 3
            match = re.search(r"^  return (-?[\d.]+) ± ([\d.]+)", out, re.M)
            assert match and math.isclose(float(match.group(1)), mean_return, abs_tol=1e-3), out
            step_lines = re.findall(r"^\s+\d+\s+\d+\s+\S+\s+-?\d", out, re.M)
            assert len(step_lines) == len(steps), (len(step_lines), len(steps))
            results[f"{mode}/{concurrency}"] = (steps, episodes)

        def same_episodes(a: str, b: str) -> None:
            (steps_a, episodes_a), (steps_b, episodes_b) = results[a], results[b]
            strip = lambda rows: [{k: v for k, v in r.items() if k not in TIMING} for r in rows]
            assert strip(episodes_a) == strip(episodes_b), (a, b)
            assert strip(steps_a) == strip(steps_b), (a, b)

        def bad_flags() -> None:
            _, err, _, _ = sim.run("--episodes=0", expect_code=2)
            assert "episodes" in err, err
            _, err, _, _ = sim.run("--mode=carrier-pigeon", expect_code=2)
            assert "mode" in err, err
            _, err, _, _ = sim.run("--max_retries=-1", expect_code=2)
            assert "max_retries" in err, err
            _, err, _, _ = sim.run("--retry_initial_backoff=2s", "--retry_max_backoff=1s",
                                   expect_code=2)
            assert "retry_max_backoff" in err, err

        def config_json_scenario() -> None:
            config = {"localization": {"maxSteps": 3}, "filter": {"particles": 30}}
            path = os.path.join(workdir, "config.json")
            with open(path, "w") as f:
                json.dump(config, f)
            out, _, steps_path, episodes_path = sim.run(
                "--episodes=2", "--seed=3", "--iterations=10", "--progress=false",
                f"--config_json={path}", "--mode=unary")
            steps = read_csv(steps_path, STEP_COLUMNS)
            episodes = read_csv(episodes_path, EPISODE_COLUMNS)
            check_episode_consistency(steps, episodes, seed=3, max_steps=3)
            assert all(int(e["steps"]) <= 3 for e in episodes), episodes

        def planner_flags() -> None:
            # Episodes play with a preset and fields over it; in Run mode and
            # unary mode alike (the same session config).
            flags = ("--episodes=1", "--seed=5", "--iterations=10", "--particles=30",
                     "--progress=false", "--planner-preset=paper", "--leaf-value=zero",
                     "--rollout-policy=guided", "--condition-on-survival=true")
            runs = {}
            for mode in ("run", "unary"):
                out, _, steps_path, episodes_path = sim.run(*flags, f"--mode={mode}")
                steps = read_csv(steps_path, STEP_COLUMNS)
                episodes = read_csv(episodes_path, EPISODE_COLUMNS)
                check_episode_consistency(steps, episodes, seed=5)
                runs[mode] = (steps, episodes)
            strip = lambda rows: [{k: v for k, v in r.items() if k not in TIMING} for r in rows]
            assert strip(runs["run"][0]) == strip(runs["unary"][0]), "modes differ"
            # --leaf-value reaches the planner: rollout leaves value the first
            # plan differently from zero leaves (same seeds, same everything else).
            rollout_flags = [f if not f.startswith("--leaf-value=") else "--leaf-value=rollout"
                             for f in flags]
            _, _, steps_path, _ = sim.run(*rollout_flags, "--mode=run")
            rollout_steps = read_csv(steps_path, STEP_COLUMNS)
            assert rollout_steps[0]["plan_q"] != runs["run"][0][0]["plan_q"], (
                rollout_steps[0], runs["run"][0][0])
            # The server sees the preset: an unknown one is its refusal (exit 1),
            # not retried, and the failed episode has its row.
            _, err, _, episodes_path = sim.run("--episodes=2", "--progress=false",
                                               "--planner-preset=fastest", expect_code=1)
            assert "session_config.planner.preset" in err, err
            assert "retry" not in err, err
            assert "stopped after 1 of 2 episodes" in err, err
            failed = read_csv(episodes_path, EPISODE_COLUMNS)
            assert [e["outcome"] for e in failed] == ["failed"], failed
            assert failed[0]["error"].startswith("INVALID_ARGUMENT: episode 0: "), failed
            # Bad values are bad flags (exit 2), named.
            _, err, _, _ = sim.run("--leaf-value=greedy", expect_code=2)
            assert "--leaf-value" in err, err
            _, err, _, _ = sim.run("--rollout-policy=greedy", expect_code=2)
            assert "--rollout-policy" in err, err

        def search_rescue_csvs() -> None:
            # Three landmarks of our own (so that every number checked below
            # comes from this config, not from the model's defaults), a scan
            # radius and a victim reward that are not the defaults.
            landmarks = [{"mean": {"x": 3.0, "y": 1.5}, "victimProbability": 0.9},
                         {"mean": {"x": 3.0, "y": -1.5}, "victimProbability": 0.5},
                         {"mean": {"x": 7.0, "y": 0.0}, "victimProbability": 0.9,
                          "covariance": {"xx": 0.25, "xy": 0.0, "yy": 0.25}}]
            scan_radius, reward, max_steps = 2.5, 80.0, 30
            config = {"searchRescue": {"landmarks": landmarks, "scanRadius": scan_radius,
                                       "victimReward": reward, "maxSteps": max_steps},
                      "filter": {"particles": 30}}
            path = os.path.join(workdir, "sar.json")
            with open(path, "w") as f:
                json.dump(config, f)
            landmark_path = os.path.join(workdir, "landmarks.csv")
            _, _, steps_path, episodes_path = sim.run(
                "--episodes=3", "--seed=21", "--iterations=30", "--progress=false",
                f"--config_json={path}", f"--landmark_csv={landmark_path}")
            steps = read_csv(steps_path, STEP_COLUMNS)  # the pose's columns, unchanged
            episodes = read_csv(episodes_path, SAR_EPISODE_COLUMNS)
            rows = read_csv(landmark_path, LANDMARK_COLUMNS)
            n = len(landmarks)
            # One row per step per landmark, in (episode, step, landmark) order.
            assert len(rows) == len(steps) * n, (len(rows), len(steps))
            assert [(r["episode"], r["step"], int(r["landmark"])) for r in rows] == [
                (s["episode"], s["step"], i) for s in steps for i in range(n)]
            for e in episodes:
                assert e["error"] == "" and e["outcome"] in ("goal", "step-limit"), e
                index = e["episode"]
                mine = [s for s in steps if s["episode"] == index]
                assert len(mine) == int(e["steps"]) <= max_steps, e
                assert int(e["scans"]) == sum(s["action_name"] == "scan" for s in mine), e
                by_step = {int(s["step"]): [r for r in rows if r["episode"] == index and
                                            r["step"] == s["step"]] for s in mine}
                first = by_step[1]
                visited = [False] * n
                for s in mine:
                    k = int(s["step"])
                    here = by_step[k]
                    newly_found = 0
                    for i, r in enumerate(here):
                        # The landmarks do not move and their victims stay.
                        for key in ("true_x", "true_y", "victim"):
                            assert r[key] == first[i][key], (r, first[i])
                        # The distance is the true pose's (the steps file's).
                        d = math.hypot(float(r["true_x"]) - float(s["true_x"]),
                                       float(r["true_y"]) - float(s["true_y"]))
                        assert math.isclose(d, float(r["distance"]), rel_tol=1e-12), (r, s)
                        now = r["visited"] == "1"
                        scanned_here = s["action_name"] == "scan" and d <= scan_radius
                        # Visited once a scan within the radius reported on it,
                        # and never unvisited.
                        assert now == (visited[i] or scanned_here), (r, s, visited)
                        if now and not visited[i] and r["victim"] == "1":
                            newly_found += 1
                        visited[i] = now
                        # The belief knows what a scan reported on, and holds
                        # a proper 2 x 2 covariance and a probability.
                        assert r["belief_visited"] == r["visited"], r
                        assert float(r["cov_x_x"]) > 0 and float(r["cov_y_y"]) > 0, r
                        assert r["cov_x_y"] == r["cov_y_x"], r
                        assert 0.0 <= float(r["victim_probability"]) <= 1.0, r
                    # The reward pays R0 for each victim first visited at this
                    # step; what is left is the costs (at most a few units).
                    rest = float(s["reward"]) - reward * newly_found
                    assert -10.0 < rest < 0.0, (s, newly_found)
                last = by_step[int(e["steps"])]
                victims = [r["victim"] == "1" for r in last]
                assert int(e["victims_total"]) == sum(victims), (e, last)
                assert int(e["victims_found"]) == sum(
                    v and r["visited"] == "1" for v, r in zip(victims, last)), (e, last)
                # A goal is the scan that leaves no victim unvisited.
                if e["outcome"] == "goal":
                    assert e["victims_found"] == e["victims_total"], e
                    assert mine[-1]["action_name"] == "scan", mine[-1]
            # The priors place the landmarks: within 6 standard deviations.
            for r in rows:
                prior = landmarks[int(r["landmark"])]
                sd = 0.5 if "covariance" in prior else 1.0
                assert abs(float(r["true_x"]) - prior["mean"]["x"]) < 6 * sd, r
                assert abs(float(r["true_y"]) - prior["mean"]["y"]) < 6 * sd, r
            # Some episode found a victim, or the checks above said little.
            assert any(int(e["victims_found"]) > 0 for e in episodes), episodes

        def landmark_csv_needs_landmarks() -> None:
            _, err, _, episodes_path = sim.run(
                "--progress=false", f"--landmark_csv={os.path.join(workdir, 'no.csv')}",
                expect_code=2)
            assert "landmark_csv" in err and "maps no landmarks" in err, err

        def unreachable_server() -> None:
            done = subprocess.run([args.rbplan_sim, "--server=127.0.0.1:1", "--deadline=1s",
                                   "--max_retries=2", "--retry_initial_backoff=10ms",
                                   "--progress=false"], capture_output=True, text=True,
                                  timeout=60)
            assert done.returncode == 1, (done.returncode, done.stderr)
            assert "UNAVAILABLE" in done.stderr or "DEADLINE" in done.stderr, done.stderr
            # Retried with back-off before giving up, each retry said.
            assert "episode 0: retry 1 of 2 in " in done.stderr, done.stderr
            assert "episode 0: retry 2 of 2 in " in done.stderr, done.stderr
            assert "gave up after 2 retries" in done.stderr, done.stderr

        checks: List[Tuple[str, Callable[[], None]]] = [
            ("run mode", lambda: mode_run("run", 1)),
            ("unary mode", lambda: mode_run("unary", 1)),
            ("run mode, concurrency 2", lambda: mode_run("run", 2)),
            ("run and unary play the same episodes", lambda: same_episodes("run/1", "unary/1")),
            ("concurrency keeps the episodes", lambda: same_episodes("run/1", "run/2")),
            ("bad flags exit 2", bad_flags),
            ("--config_json scenario", config_json_scenario),
            ("planner flags", planner_flags),
            ("search and rescue: victims and the landmark CSV", search_rescue_csvs),
            ("--landmark_csv needs a model with landmarks", landmark_csv_needs_landmarks),
            ("unreachable server exits 1", unreachable_server),
        ]
        return run_named_checks(checks)


if __name__ == "__main__":
    sys.exit(main())
