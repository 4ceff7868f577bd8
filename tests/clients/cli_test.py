#!/usr/bin/python3
"""Drives the rbplan CLI through a session's life against a live server:
create -> get -> list -> update (and its retry) -> plan -> belief -> delete,
JSON output parsed, plus the exit codes and stderr of failures; and a
search-and-rescue session (--config_json, --readings and --detections, the
flat form with nan, its landmarks in the belief, refusals).

    cli_test.py --rbplan PATH --server HOST:PORT

Run by with_server.py, which starts the server. Prints one "ok ..." line per
check and "N passed, 0 failed" at the end; exits 1 on the first failure.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
from typing import List, Sequence, Tuple

from script_checks import ScriptChecks


def canonical_observation(x: float, y: float, heading: float) -> List[float]:
    """Noise-free range/bearing to the four default landmarks."""
    values: List[float] = []
    for lx, ly in ((-10.0, 0.0), (0.0, -10.0), (5.0, 5.0), (-5.0, 5.0)):
        dx, dy = lx - x, ly - y
        bearing = math.atan2(dy, dx) - heading
        bearing = math.atan2(math.sin(bearing), math.cos(bearing))
        values.extend((math.hypot(dx, dy), bearing))
    return values


# A search-and-rescue map of the test's own: one room within the scan radius
# of the start (so that a first scan reports on it), one within sensing
# range only, one out of range.
SAR_CONFIG = {"searchRescue": {"landmarks": [
    {"mean": {"x": 1.5, "y": 0.5}, "covariance": {"xx": 0.09, "xy": 0.0, "yy": 0.09},
     "victimProbability": 0.4},
    {"mean": {"x": 4.0, "y": -3.0}, "victimProbability": 0.3},
    {"mean": {"x": 14.0, "y": 3.0}, "victimProbability": 0.6},
]}}


def sar_first_step(scenario: dict) -> Tuple[List[Tuple[int, float, float]], List[int]]:
    """The noise-free readings from the start pose's mean, of every landmark
    within sensing range, and the landmarks within the scan radius, from the
    scenario in force (Session.config.searchRescue)."""
    x, y, heading = scenario["initialX"], scenario["initialY"], scenario["initialHeading"]
    readings: List[Tuple[int, float, float]] = []
    scanned: List[int] = []
    for index, landmark in enumerate(scenario["landmarks"]):
        dx, dy = landmark["mean"]["x"] - x, landmark["mean"]["y"] - y
        distance = math.hypot(dx, dy)
        if distance > scenario["sensingRange"]:
            continue
        bearing = math.atan2(dy, dx) - heading
        readings.append((index, distance, math.atan2(math.sin(bearing), math.cos(bearing))))
        if distance <= scenario["scanRadius"]:
            scanned.append(index)
    return readings, scanned


def trace(covariance: Sequence[float]) -> float:
    return covariance[0] + covariance[3]


class Cli(ScriptChecks):
    def __init__(self, binary: str, server: str):
        super().__init__()
        self.binary = binary
        self.server = server

    def run(self, *args: str, output: str = "json") -> Tuple[int, str, str]:
        command = [self.binary, f"--server={self.server}", f"--output={output}",
                   "--deadline=20s", *args]
        result = subprocess.run(command, stdin=subprocess.DEVNULL, capture_output=True,
                                text=True, timeout=60)
        return result.returncode, result.stdout, result.stderr

    def ok(self, *args: str) -> dict:
        code, out, err = self.run(*args)
        self.check(code == 0, f"rbplan {' '.join(args)} exited {code}: {err.strip()}")
        try:
            return json.loads(out)
        except json.JSONDecodeError as error:
            self.fail(f"rbplan {' '.join(args)} printed no JSON ({error}): {out!r}")
            raise


def check_search_rescue(cli: Cli) -> None:
    """A search-and-rescue session through the CLI: created from
    --config_json, updated with --readings and --detections (and the same step
    in the flat form), its landmarks in the belief, a plan, and refusals that
    leave the belief as it was."""
    config = json.dumps(dict(SAR_CONFIG, seed="21"))
    session = cli.ok("create", f"--config_json={config}", "--particles=50", "--iterations=20")
    name = session["name"]
    scenario = session["config"]["searchRescue"]
    cli.check(len(scenario["landmarks"]) == 3, f"sar create: landmarks {scenario['landmarks']}")
    cli.check(session["config"]["filter"]["particles"] == 50, "sar create: --particles over JSON")
    cli.check(session["observationDim"] == 9, f"sar: observation_dim {session['observationDim']}")
    actions = {action["name"]: action["index"] for action in session["actions"]}
    cli.check({"forward", "scan"} <= set(actions), f"sar actions: {actions}")
    prior = session["belief"]["landmarks"]
    cli.check(len(prior) == 3 and not any(landmark["visited"] for landmark in prior),
              f"sar create: belief landmarks {prior}")
    code, text, _ = cli.run("get", name, output="text")
    cli.check(code == 0 and text.count("victim ") == 3 and "landmarks" in text,
              f"sar get text shows three landmarks: {text!r}")
    cli.note(f"sar create {name} from --config_json")

    readings, scanned = sar_first_step(scenario)
    cli.check([index for index, _, _ in readings] == [0, 1] and scanned == [0],
              f"the test's map: readings {readings}, scanned {scanned}")
    readings_flag = ",".join(f"{i}:{r:.6f}:{b:.6f}" for i, r, b in readings)
    detections_flag = ",".join(f"{i}:1" for i in scanned)
    update = cli.ok("update", name, f"--action={actions['scan']}",
                    f"--readings={readings_flag}", f"--detections={detections_flag}",
                    "--expected_step=0")
    cli.check(update["step"] == "1" and update["replayed"] is False, f"sar update: {update}")
    belief = cli.ok("belief", name)
    landmarks = belief["summary"]["landmarks"]
    cli.check(len(landmarks) == 3, f"sar belief: {len(landmarks)} landmarks")
    for landmark in landmarks:
        cli.check(len(landmark["covariance"]) == 4 and trace(landmark["covariance"]) > 0
                  and 0.0 <= landmark["victimProbability"] <= 1.0, f"sar landmark: {landmark}")
    # Scanned and found: visited, and more likely to hold a victim than its
    # prior says. Read, not scanned: known better, victim prior kept. Never
    # seen: the prior.
    cli.check(landmarks[0]["visited"] and landmarks[0]["victimProbability"] > 0.4 + 0.2,
              f"scanned landmark: {landmarks[0]}")
    cli.check(not landmarks[1]["visited"]
              and abs(landmarks[1]["victimProbability"] - 0.3) < 1e-9
              and trace(landmarks[1]["covariance"]) < trace(prior[1]["covariance"]) / 2,
              f"read landmark: {landmarks[1]} against the prior {prior[1]}")
    cli.check(not landmarks[2]["visited"]
              and abs(landmarks[2]["victimProbability"] - 0.6) < 1e-9
              and abs(trace(landmarks[2]["covariance"]) - trace(prior[2]["covariance"])) < 1e-6
              and abs(landmarks[2]["x"] - 14.0) < 1e-6, f"unseen landmark: {landmarks[2]}")
    code, text, _ = cli.run("belief", name, output="text")
    cli.check(code == 0 and "visited yes" in text and text.count("visited no") == 2,
              f"sar belief text: {text[:600]!r}")
    cli.note("sar update --readings --detections; belief shows the landmarks (json and text)")

    # The same step in the flat form (range, bearing, detection per landmark,
    # nan for what was not read) on a twin session gives the same belief.
    twin = cli.ok("create", f"--config_json={config}", "--particles=50", "--iterations=20")
    flat: List[str] = []
    read = {i: (r, b) for i, r, b in readings}
    for index in range(3):
        r, b = read.get(index, (math.nan, math.nan))
        flat += [f"{r:.6f}", f"{b:.6f}", "1" if index in scanned else "nan"]
    cli.ok("update", twin["name"], f"--action={actions['scan']}",
           "--observation=" + ",".join(flat), "--expected_step=0")
    twin_belief = cli.ok("belief", twin["name"])
    cli.check(twin_belief["summary"] == belief["summary"]
              and twin_belief["particles"] == belief["particles"],
              "flat and structured forms of one step give the same belief")
    cli.check(cli.ok("delete", twin["name"]) == {}, "delete the twin")
    cli.note("sar update --observation with nan: the flat form, the same belief")

    # Refused by the server, naming the field; the belief stays as it was.
    for flags, field in (
            ((f"--action={actions['forward']}", "--readings=7:2:0.1"),
             "landmark_observation.readings[0].landmark"),
            ((f"--action={actions['forward']}", "--readings=0:1.2:0.3", "--detections=0:1"),
             "landmark_observation.detections[0]")):
        code, _, err = cli.run("update", name, *flags, "--expected_step=1")
        cli.check(code == 1 and err.startswith("rbplan: INVALID_ARGUMENT: ") and field in err,
                  f"sar update {flags}: {code} {err!r}")
    after = cli.ok("belief", name)
    cli.check(after == belief, "refused updates left the belief unchanged")
    cli.check(cli.ok("get", name)["step"] == "1", "refused updates left the step at 1")
    cli.note("sar: unknown landmark, detection after a motion: INVALID_ARGUMENT, belief unchanged")

    # Nothing read is "none"; then a plan from the new belief.
    moved = cli.ok("update", name, f"--action={actions['forward']}", "--readings=none",
                   "--expected_step=1")
    cli.check(moved["step"] == "2", f"sar update --readings=none: {moved['step']!r}")
    plan = cli.ok("plan", name, "--iterations=15")
    cli.check(plan["action"] in actions.values() and plan["step"] == "2"
              and 0 < int(plan["statistics"]["iterations"]) <= 15, f"sar plan: {plan}")
    code, text, _ = cli.run("plan", name, "--iterations=5", output="text")
    cli.check(code == 0 and text.startswith("action ") and "scan" in text,
              f"sar plan text: {text!r}")
    cli.check(cli.ok("delete", name) == {}, "delete the sar session")
    cli.note(f"sar update --readings=none, plan -> {plan['actionName']}")


def check_models(cli: Cli) -> None:
    """rbplan models: the served models in name order, JSON and text; each
    listed SessionConfig field, given an empty message through --config_json,
    opens a session with the listed actions and observation size."""
    listed = cli.ok("models")
    models = listed["models"]
    names = [model["name"] for model in models]
    cli.check(names == sorted(names) and {"localization", "search_rescue"} <= set(names),
              f"models: names {names!r}")
    for model in models:
        cli.check(model["source"] == "built-in" and model["version"], f"models: {model!r}")
        config = {model["scenarioField"]: {}}
        if model["scenarioField"] == "named":
            config["named"] = {"model": model["name"]}
        session = cli.ok("create", "--particles=40", "--iterations=5",
                         "--config_json=" + json.dumps(config))
        cli.check([a["name"] for a in session["actions"]] == model["actionNames"],
                  f"models: {model['name']}'s actions are its session's")
        cli.check(session["observationDim"] == model["observationDim"],
                  f"models: {model['name']}'s observation size is its session's")
        cli.check(cli.ok("delete", session["name"]) == {}, "delete a models session")
    localization = models[names.index("localization")]
    cli.check((localization["sampledStateDim"], localization["analyticStateDim"],
               localization["observationDim"]) == (1, 2, 8),
              f"models: localization's sizes {localization!r}")
    code, text, _ = cli.run("models", output="text")
    lines = text.splitlines()
    cli.check(code == 0 and lines[0].startswith("MODEL") and lines[-1] == f"{len(models)} model(s)"
              and any(line.startswith("localization ") for line in lines),
              f"models text: {text!r}")
    code, _, err = cli.run("models", "extra")
    cli.check(code == 1 and "INVALID_ARGUMENT" in err, f"models with an argument: {code} {err!r}")
    cli.note("models (json and text; each listed field opens its model)")


def main(argv: Sequence[str]) -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rbplan", required=True)
    parser.add_argument("--server", required=True)
    args = parser.parse_args(argv)
    cli = Cli(args.rbplan, args.server)

    session = cli.ok("create", "--particles=40", "--iterations=15", "--seed=5",
                     "--planner=rb-pomcpow", "--filter=rbpf", "--budget=2s")
    name = session["name"]
    cli.check(name.startswith("sessions/"), f"create: name {name!r}")
    cli.check(session["step"] == "0", f"create: step {session['step']!r}")  # int64: a string
    cli.check(session["config"]["filter"]["particles"] == 40, "create: particles")
    cli.check(session["config"]["filter"]["kind"] == "FILTER_KIND_RBPF", "create: filter kind")
    cli.check(session["config"]["planner"]["maxIterations"] == 15, "create: iterations")
    cli.check(session["config"]["seed"] == "5", "create: seed")
    cli.check(len(session["actions"]) == 6, "create: six actions")
    cli.note(f"create {name}")

    got = cli.ok("get", name.split("/", 1)[1])  # the bare id works too
    cli.check(got["name"] == name, "get: same session")
    code, text, _ = cli.run("get", name, output="text")
    cli.check(code == 0 and f"session      {name}" in text, f"get text: {text!r}")
    cli.note("get (json and text)")

    listed = cli.ok("list", "--all")
    cli.check(any(s["name"] == name for s in listed["sessions"]), "list: has the session")
    cli.note("list")

    observation = ",".join(f"{v:.6f}" for v in canonical_observation(-10.0, -10.0, math.pi / 4))
    update = cli.ok("update", name, "--action=0", f"--observation={observation}",
                    "--expected_step=0")
    cli.check(update["step"] == "1", f"update: step {update['step']!r}")
    cli.check(update["replayed"] is False, "update: not replayed")
    cli.check(0.0 <= update["normalizedEss"] <= 1.0, "update: ESS in [0, 1]")
    retry = cli.ok("update", name, "--action=0", f"--observation={observation}",
                   "--expected_step=0")
    cli.check(retry["replayed"] is True and retry["step"] == "1", "update: retry replayed")
    # Without --expected_step the CLI reads the session's step first.
    moved = canonical_observation(-9.3, -9.3, math.pi / 4)
    third = cli.ok("update", name, "--action=0",
                   "--observation=" + ",".join(str(v) for v in moved))
    cli.check(third["step"] == "2", f"update without --expected_step: {third['step']!r}")
    cli.note("update (with retry, and reading the step)")

    plan = cli.ok("plan", name, "--iterations=10", "--budget=2s")
    cli.check(0 <= plan["action"] < 6, f"plan: action {plan['action']}")
    cli.check(len(plan["actionParameters"]) == 2, "plan: (v, omega)")
    cli.check(plan["step"] == "2", f"plan: step {plan['step']!r}")
    cli.check(0 < int(plan["statistics"]["iterations"]) <= 10, "plan: iterations within the cap")
    code, text, _ = cli.run("plan", name, "--iterations=5", output="text")
    cli.check(code == 0 and text.startswith("action "), f"plan text: {text!r}")
    cli.note(f"plan -> {plan['actionName']}")

    belief = cli.ok("belief", name)
    cli.check(len(belief["particles"]) == 40, "belief: 40 particles")
    total = sum(p["weight"] for p in belief["particles"])
    cli.check(abs(total - 1.0) < 1e-9, f"belief: weights sum to {total}")
    cli.check(belief["filter"] == "FILTER_KIND_RBPF", "belief: filter")
    cli.note("belief")

    sirpf = cli.ok("create", '--config_json={"filter": {"kind": "FILTER_KIND_SIRPF", '
                             '"particles": 200}, "seed": "9"}', "--iterations=7")
    cli.check(sirpf["config"]["filter"]["kind"] == "FILTER_KIND_SIRPF", "config_json: filter")
    cli.check(sirpf["config"]["filter"]["particles"] == 200, "config_json: particles")
    cli.check(sirpf["config"]["planner"]["maxIterations"] == 7, "config_json + flag override")
    cli.check(sirpf["config"]["planner"]["algorithm"] == "PLANNER_ALGORITHM_POMCPOW",
              "config_json: the SIRPF's default planner")
    cli.check(cli.ok("delete", sirpf["name"]) == {}, "delete the SIRPF session")
    cli.note("create --config_json")

    # The planner flags: a preset, then fields over it; Session.config spells
    # out what is in force and names no preset.
    paper = cli.ok("create", "--particles=40", "--seed=6", "--planner-preset=paper")
    planner = paper["config"]["planner"]
    cli.check(planner.get("preset", "") == "", f"preset not echoed: {planner.get('preset')!r}")
    cli.check(planner["conditionOnSurvival"] is False, "paper preset: no survival conditioning")
    cli.check(planner["rolloutPolicy"] == "ROLLOUT_POLICY_HEURISTIC",
              f"paper preset: goal-seeking rollout, got {planner['rolloutPolicy']}")
    cli.check(planner["leafValue"] == "LEAF_VALUE_ROLLOUT",
              f"paper preset: rollout leaves, got {planner['leafValue']}")
    mixed = cli.ok("create", "--particles=40", "--seed=6", "--planner-preset=paper",
                   "--leaf-value=zero", "--rollout-policy=guided", "--condition-on-survival=true",
                   "--iterations=12")
    planner = mixed["config"]["planner"]
    cli.check(planner["leafValue"] == "LEAF_VALUE_ZERO", f"--leaf-value: {planner['leafValue']}")
    cli.check(planner["rolloutPolicy"] == "ROLLOUT_POLICY_GUIDED",
              f"--rollout-policy: {planner['rolloutPolicy']}")
    cli.check(planner["conditionOnSurvival"] is True, "--condition-on-survival=true over paper")
    cli.check(planner["maxIterations"] == 12, "--iterations over the preset")
    for key in ("explorationConstant", "actionWideningK", "observationWideningAlpha",
                "simulateQuadrature", "rolloutQuadrature"):
        cli.check(planner[key] == paper["config"]["planner"][key], f"preset's {key} kept")
    plan = cli.ok("plan", mixed["name"], "--iterations=8")
    cli.check(0 < int(plan["statistics"]["iterations"]) <= 8, "plan with the preset session")
    for session_name in (paper["name"], mixed["name"]):
        cli.check(cli.ok("delete", session_name) == {}, "delete a preset session")
    code, _, err = cli.run("create", "--planner-preset=fastest")
    cli.check(code == 1 and "INVALID_ARGUMENT" in err and "session_config.planner.preset" in err,
              f"unknown preset: {code} {err!r}")
    code, _, err = cli.run("create", "--leaf-value=greedy")
    cli.check(code == 1 and "INVALID_ARGUMENT" in err and "--leaf-value" in err,
              f"bad --leaf-value: {code} {err!r}")
    code, _, err = cli.run("create", "--rollout-policy=greedy")
    cli.check(code == 1 and "--rollout-policy" in err, f"bad --rollout-policy: {code} {err!r}")
    cli.note("create --planner-preset, --leaf-value, --rollout-policy, --condition-on-survival")

    # A localization session takes values, not landmark readings: the server
    # says so, naming the field.
    code, _, err = cli.run("update", name, "--action=0", "--readings=0:5:0.1")
    cli.check(code == 1 and "INVALID_ARGUMENT" in err and "landmark_observation" in err,
              f"--readings to a localization session: {code} {err!r}")
    cli.note("--readings to a localization session: INVALID_ARGUMENT")

    check_search_rescue(cli)
    check_models(cli)

    cli.check(cli.ok("delete", name) == {}, "delete: prints {}")
    code, _, err = cli.run("get", name)
    cli.check(code == 1 and err.startswith("rbplan: NOT_FOUND: "), f"get deleted: {code} {err!r}")
    cli.note("delete, then get is NOT_FOUND")

    code, _, err = cli.run("update", "sessions/nope", "--action=0", "--observation=1,abc",
                           "--expected_step=0")
    cli.check(code == 1 and "INVALID_ARGUMENT" in err, f"bad observation: {code} {err!r}")
    # Malformed landmark pieces fail before any call (the session does not
    # exist: a call would have been NOT_FOUND), naming the flag and the piece.
    for flags, says in ((("--readings=0:4.9:0.6,1:abc:0.2",), ("--readings", '"1:abc:0.2"')),
                        (("--readings=0:4.9",), ("--readings", '"0:4.9"',
                                                  "LANDMARK:RANGE:BEARING")),
                        (("--detections=0:yes",), ("--detections", '"0:yes"')),
                        (("--readings=0:4.9:0.6", "--observation=1,2,3"),
                         ("--observation", "--readings"))):
        code, _, err = cli.run("update", "sessions/nope", "--action=4", *flags,
                               "--expected_step=0")
        cli.check(code == 1 and err.startswith("rbplan: INVALID_ARGUMENT: ")
                  and all(part in err for part in says), f"update {flags}: {code} {err!r}")
    code, _, err = cli.run("create", "--particles=0")
    cli.check(code == 1 and "INVALID_ARGUMENT" in err, f"particles=0: {code} {err!r}")
    code, _, err = cli.run("frobnicate")
    cli.check(code == 2 and "unknown command" in err, f"unknown command: {code} {err!r}")
    code, _, err = cli.run("plan")
    cli.check(code == 1 and "INVALID_ARGUMENT" in err, f"plan without a name: {code} {err!r}")
    cli.note("failures: exit codes and CODE: message on stderr")

    print(f"{cli.passed} passed, 0 failed", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
