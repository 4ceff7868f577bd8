#!/usr/bin/python3
"""rbplan-load end to end against a live server: a bounded number of calls in
each mode (plan, step, run) and open loop, the JSON report parsed and checked
(count, no error but RESOURCE_EXHAUSTED, percentiles in order), the same for
search-and-rescue sessions from --config_json, then the exit
codes: 3 for an impossible --max-p99, 2 for a bad flag, 1 for an unreachable
server. No timing assertions, but one ratio of two throughputs measured one
after the other, with a wide margin: under 10x overload the server still
answers plans at half its capacity or more (it sheds, it does not collapse).

    load_test.py --rbplan-load PATH --server HOST:PORT

Run by with_server.py, which starts the server. Prints one "ok ..." line per
check group and "N passed, 0 failed" at the end; exits 1 on the first failure.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from typing import List, Sequence, Tuple

from script_checks import ScriptChecks

PERCENTILES = ("fastest", "p10", "p25", "p50", "p75", "p90", "p95", "p99", "p99_9", "slowest")
# Small and quick: few particles and iterations, a short budget.
COMMON = ("--particles=50", "--iterations=20", "--budget=50ms", "--deadline-margin=200ms",
          "--max-time=60s")


class LoadTest(ScriptChecks):
    def __init__(self, binary: str, server: str):
        super().__init__()
        self.binary = binary
        self.server = server

    def run(self, *args: str, server: str = "") -> Tuple[int, str, str]:
        command = [self.binary, f"--server={server or self.server}", *args]
        result = subprocess.run(command, stdin=subprocess.DEVNULL, capture_output=True,
                                text=True, timeout=90)
        return result.returncode, result.stdout, result.stderr

    def report(self, *args: str, expect_code: int = 0) -> dict:
        """Runs with --format=json --output=FILE and returns the parsed report."""
        with tempfile.TemporaryDirectory() as directory:
            path = os.path.join(directory, "report.json")
            code, out, err = self.run("--format=json", f"--output={path}", *args)
            self.check(code == expect_code,
                       f"rbplan-load {' '.join(args)} exited {code}, not {expect_code}: {err}")
            self.check(out == "", f"--output given, yet stdout has {out!r}")
            with open(path, encoding="utf-8") as file:
                return json.load(file)

    def check_report(self, report: dict, calls: int, what: str) -> None:
        self.check(report["tool"] == "rbplan-load", f"{what}: tool")
        self.check(report["count"] == calls, f"{what}: count {report['count']} != {calls}")
        codes = report["status_codes"]
        self.check(set(codes) <= {"OK", "RESOURCE_EXHAUSTED"},
                   f"{what}: errors other than refusals: {codes} {report['error_examples']}")
        self.check(sum(codes.values()) == calls, f"{what}: codes add up to {codes}")
        self.check(report["ok"] + report["refused"] == calls and report["failed"] == 0,
                   f"{what}: ok {report['ok']} refused {report['refused']}")
        self.check(report["ok"] > 0, f"{what}: nothing accepted")
        latency = report["latency_ms"]
        self.check(latency["count"] == report["ok"], f"{what}: latency count")
        values = [latency[key] for key in PERCENTILES]
        self.check(all(a <= b for a, b in zip(values, values[1:])),
                   f"{what}: percentiles out of order: {dict(zip(PERCENTILES, values))}")
        self.check(values[0] > 0, f"{what}: fastest call took no time")
        self.check(sum(b["count"] for b in report["histogram"]) == report["ok"],
                   f"{what}: histogram does not hold every accepted call")
        self.check(report["total_ms"] > 0 and report["requests_per_sec"] > 0, f"{what}: rate")
        self.check(not report["truncated"], f"{what}: truncated")
        setup = report["setup"]["rpcs"]
        sessions = report["options"]["sessions"]
        self.check(setup["CreateSession"]["status_codes"].get("OK", 0) >= sessions,
                   f"{what}: sessions created {setup['CreateSession']}")
        deleted = setup["DeleteSession"]["status_codes"].get("OK", 0)
        self.check(deleted >= sessions, f"{what}: sessions deleted {setup['DeleteSession']}")


def check_search_rescue(test: LoadTest) -> None:
    """Search-and-rescue sessions from --config_json (a file, as a user keeps
    a map): in step and run modes every observation of the simulated world
    is sent as landmark_observation, and the server, which refuses an
    implausible one with INVALID_ARGUMENT, must take them all; a short step
    limit makes episodes end and start again on new sessions."""
    config = {"searchRescue": {"maxSteps": 12, "landmarks": [
        {"mean": {"x": 3.0, "y": 2.5}, "victimProbability": 0.4},
        {"mean": {"x": 3.0, "y": -2.5}, "victimProbability": 0.6},
        {"mean": {"x": 6.0, "y": 2.5}, "victimProbability": 0.2},
        {"mean": {"x": 6.0, "y": -2.5}, "victimProbability": 0.4},
    ]}}
    with tempfile.TemporaryDirectory() as directory:
        path = os.path.join(directory, "sar.json")
        with open(path, "w", encoding="utf-8") as file:
            json.dump(config, file)
        for mode, rpcs in (("step", ["Plan", "UpdateBelief"]), ("run", ["Run.step"]),
                           ("plan", ["Plan"])):
            report = test.report(f"--mode={mode}", f"--config_json=@{path}", "--concurrency=2",
                                 "--sessions=2", "--calls=40", "--seed=5", *COMMON)
            what = f"sar {mode}"
            test.check_report(report, 40, what)
            test.check(report["options"]["scenario"] == "search_rescue",
                       f"{what}: scenario {report['options']['scenario']!r}")
            test.check(sorted(report["rpcs"]) == sorted(rpcs), f"{what}: rpcs {report['rpcs']}")
            for rpc in rpcs:
                codes = report["rpcs"][rpc]["status_codes"]
                test.check(set(codes) <= {"OK", "RESOURCE_EXHAUSTED"} and codes.get("OK", 0) > 0,
                           f"{what}: {rpc} answered {codes} {report['error_examples']}")
            # Plan latencies reported, client side and server side.
            latency = report["rpcs"][rpcs[0]]["latency_ms"]
            test.check(latency["count"] > 0 and 0 < latency["p50"] <= latency["p99"],
                       f"{what}: {rpcs[0]} latency {latency}")
            server = report["server"]
            test.check(server["plans"] == report["ok"] and server["search_ms"]["p50"] > 0
                       and server["iterations_per_plan"] <= 20, f"{what}: server side {server}")
            if mode != "plan":
                # 20 steps a session against a limit of 12.
                test.check(report["episodes_restarted"] >= 2,
                           f"{what}: episodes restarted {report['episodes_restarted']}")
            test.note(f"--config_json=@FILE search_rescue, --mode={mode}: 40 calls, no error")
        code, out, _ = test.run("--mode=step", f"--config_json={path}", "--calls=4", *COMMON)
        test.check(code == 0 and "scenario=search_rescue" in out, f"a bare path: {code} {out!r}")
    code, _, err = test.run("--config_json={\"searchRescue\": {\"landmarkz\": []}}", "--calls=1")
    test.check(code == 2 and "config_json" in err, f"a typo in the JSON: {code} {err!r}")
    code, _, err = test.run("--config_json=@/nonexistent/sar.json", "--calls=1")
    test.check(code == 2 and "cannot read" in err, f"a missing file: {code} {err!r}")
    code, _, err = test.run("--mode=step", '--config_json={"searchRescue": {"landmarks": []}, '
                            '"named": {"model": "nope"}}', "--calls=1", *COMMON)
    test.check(code == 2 and "config_json" in err, f"two scenarios: {code} {err!r}")
    code, _, err = test.run("--mode=step", '--config_json={"searchRescue": {"speed": -1}}',
                            "--calls=1", *COMMON)
    test.check(code == 1 and "speed" in err, f"an invalid scenario fails before any session: "
                                             f"{code} {err!r}")
    test.note("--config_json: typos, missing files and invalid scenarios refused")


def main(argv: Sequence[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rbplan-load", required=True)
    parser.add_argument("--server", required=True)
    args = parser.parse_args(argv)
    test = LoadTest(args.rbplan_load, args.server)

    for mode, rpcs in (("plan", ["Plan"]), ("step", ["Plan", "UpdateBelief"]),
                       ("run", ["Run.step"])):
        report = test.report(f"--mode={mode}", "--concurrency=2", "--sessions=3", "--calls=40",
                             "--warmup=4", "--seed=11", *COMMON)
        test.check_report(report, 40, mode)
        test.check(report["warmup_calls"] == 4, f"{mode}: warmup calls {report['warmup_calls']}")
        test.check(sorted(report["rpcs"]) == sorted(rpcs), f"{mode}: rpcs {list(report['rpcs'])}")
        test.check(report["options"]["mode"] == mode and report["options"]["seed"] == 11,
                   f"{mode}: options echoed")
        server = report["server"]
        test.check(server["plans"] == report["ok"], f"{mode}: server-side plans {server['plans']}")
        test.check(server["iterations_per_plan"] <= 20, f"{mode}: iteration cap not applied")
        test.note(f"--mode={mode}: 40 calls, report checked")

    # Episodes end (goal, obstacle or 50 steps) and start again with a new session.
    report = test.report("--mode=step", "--calls=60", *COMMON)
    test.check_report(report, 60, "step episodes")
    test.check(report["episodes_restarted"] >= 1, f"no episode restarted in 60 steps: {report}")
    test.note("--mode=step: a 50-step episode ends and a new session takes over")

    report = test.report("--mode=plan", "--concurrency=2", "--connections=2", "--rate=100",
                         "--calls=30", *COMMON)
    test.check_report(report, 30, "open loop")
    test.check(report["options"]["loop"] == "open", "open loop: options")
    test.note("--rate: open loop")

    report = test.report("--mode=plan", "--calls=10", "--max-p99=0.001", *COMMON, expect_code=3)
    test.check(report["slo"]["met"] is False and report["slo"]["p99_ms"] > 0.001,
               f"impossible SLO: {report['slo']}")
    report = test.report("--mode=plan", "--calls=10", "--max-p99=60000", *COMMON)
    test.check(report["slo"]["met"] is True, f"easy SLO: {report['slo']}")
    test.note("--max-p99: exit 3 when breached, 0 when met")

    # The planner flags reach the sessions: they plan, and the report names them.
    report = test.report("--mode=plan", "--calls=10", "--planner-preset=paper",
                         "--leaf-value=zero", "--rollout-policy=guided",
                         "--condition-on-survival=true", *COMMON)
    test.check_report(report, 10, "planner flags")
    options = report["options"]
    test.check(options["planner_preset"] == "paper" and options["leaf_value"] == "LEAF_VALUE_ZERO"
               and options["rollout_policy"] == "ROLLOUT_POLICY_GUIDED"
               and options["condition_on_survival"] is True, f"planner flags echoed: {options}")
    code, _, err = test.run("--mode=plan", "--calls=1", "--planner-preset=fastest", *COMMON)
    test.check(code == 1 and "session_config.planner.preset" in err,
               f"unknown preset: the server's refusal: {code} {err!r}")
    code, _, err = test.run("--leaf-value=greedy")
    test.check(code == 2 and "--leaf-value" in err, f"bad leaf value: {code} {err!r}")
    test.note("--planner-preset, --leaf-value, --rollout-policy, --condition-on-survival")

    check_search_rescue(test)

    # Client back-off: 16 threads on the server's 2 workers, 20 ms plans and
    # 5 ms of slack, so that admission control refuses some calls; each
    # refused attempt but a call's last is retried, at once (the retry storm)
    # or after a jittered back-off. Whatever the server's figures, the
    # accounting must add up exactly.
    overload = ("--mode=plan", "--concurrency=16", "--sessions=16", "--calls=160",
                "--budget=20ms", "--deadline-margin=5ms", "--particles=50", "--max-time=60s")
    baseline = test.report(*overload)
    test.check(baseline["retries"] == 0 and baseline["rpcs"]["Plan"]["retries"] == 0
               and baseline["rpcs"]["Plan"]["count"] == 160, f"no retries asked: {baseline}")
    refused = {"baseline": baseline["refused"]}
    for label, flags in (("storm", ("--max_retries=3", "--retry_initial_backoff=0",
                                    "--retry_max_backoff=0")),
                         ("back-off", ("--max_retries=3", "--retry_initial_backoff=5ms",
                                       "--retry_max_backoff=50ms"))):
        report = test.report(*overload, *flags)
        plan = report["rpcs"]["Plan"]
        test.check(report["count"] == 160, f"{label}: count {report['count']}")
        test.check(report["retries"] == plan["retries"] <= 3 * 160,
                   f"{label}: retries {report['retries']} vs Plan's {plan['retries']}")
        test.check(plan["count"] == 160 + plan["retries"],
                   f"{label}: every retry is one more Plan: {plan['count']} != 160 + "
                   f"{plan['retries']}")
        refused_attempts = plan["status_codes"].get("RESOURCE_EXHAUSTED", 0)
        refused_calls = report["status_codes"].get("RESOURCE_EXHAUSTED", 0)
        test.check(refused_attempts == plan["retries"] + refused_calls,
                   f"{label}: {refused_attempts} refused attempts != {plan['retries']} retries "
                   f"+ {refused_calls} calls refused in the end")
        options = report["options"]
        test.check(options["max_retries"] == 3, f"{label}: options echoed: {options}")
        refused[label] = f"{refused_calls} calls refused after {plan['retries']} retries"
    code, out, _ = test.run(*overload, "--max_retries=2")
    test.check(code == 0 and "Retries:" in out, f"text report names the retries: {out!r}")
    code, _, err = test.run("--max_retries=-1")
    test.check(code == 2 and "max_retries" in err, f"bad --max_retries: {code} {err!r}")
    code, _, err = test.run("--retry_initial_backoff=1s", "--retry_max_backoff=10ms")
    test.check(code == 2 and "retry_max_backoff" in err, f"bad back-off: {code} {err!r}")
    test.note(f"--max_retries with and without back-off ({refused})")

    # Goodput under overload: the capacity (closed loop, a plan in flight per
    # worker), then ten times that offered in open loop. A server that sheds
    # at once keeps serving about its capacity (docs/PERFORMANCE.md measures
    # 125 %) with plans that still search: half the capacity is the bar, and
    # nine plans in ten searching a quarter of their budget or more. (A server
    # that admitted everything would still answer plans, but ones that queued
    # until almost nothing of their deadline was left to search.) A collapse
    # fails, not a speed.
    plans = ("--mode=plan", "--budget=20ms", "--deadline-margin=10ms", "--particles=50",
             "--max-time=60s", "--warmup=500ms")
    capacity = test.report(*plans, "--concurrency=2", "--sessions=4", "--duration=3s")
    test.check(capacity["refused"] + capacity["failed"] <= capacity["count"] // 10,
               f"at capacity almost nothing is refused: {capacity['status_codes']}")
    rate = 10 * capacity["accepted_per_sec"]
    overloaded = test.report(*plans, f"--rate={rate:.0f}", "--concurrency=64", "--sessions=64",
                             "--duration=3s")
    test.check(overloaded["refused"] > overloaded["count"] // 2,
               f"at 10x most calls are refused: {overloaded['status_codes']}")
    test.check(overloaded["accepted_per_sec"] >= 0.5 * capacity["accepted_per_sec"],
               f"goodput at 10x: {overloaded['accepted_per_sec']:.1f} plans/s against a "
               f"capacity of {capacity['accepted_per_sec']:.1f}")
    search_p10 = overloaded["server"]["search_ms"]["p10"]
    test.check(search_p10 >= 20 / 4, f"at 10x the plans served still search: p10 {search_p10} ms")
    test.note(f"goodput at 10x overload: {overloaded['accepted_per_sec']:.1f} plans/s, capacity "
              f"{capacity['accepted_per_sec']:.1f}")

    code, out, err = test.run("--mode=plan", "--calls=5", *COMMON)
    test.check(code == 0 and "Summary:" in out and "Latency distribution:" in out
               and "Status code distribution:" in out and "[OK]" in out,
               f"text report: {code} {out!r} {err!r}")
    test.note("--format=text: the ghz-like summary")

    code, _, err = test.run("--mode=walk")
    test.check(code == 2 and "mode" in err, f"bad mode: {code} {err!r}")
    code, _, err = test.run("--calls=5", "--duration=1s")
    test.check(code == 2 and "exactly one" in err, f"calls and duration: {code} {err!r}")
    code, _, err = test.run("--calls=1", "--connect-timeout=200ms", server="127.0.0.1:1")
    test.check(code == 1 and "connect" in err, f"unreachable server: {code} {err!r}")
    test.note("exit codes: 2 for bad flags, 1 for an unreachable server")

    print(f"{test.passed} passed, 0 failed", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
