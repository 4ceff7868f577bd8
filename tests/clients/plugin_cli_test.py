#!/usr/bin/python3
"""The rbplan CLI on a model plug-in (issue 27, item 3).

    plugin_cli_test.py --rbplan PATH --server HOST:PORT

Run by with_server.py --model-plugin=<the light-dark example>, which serves
it. Checks: `rbplan models` lists light-dark as a plug-in with its version
and parameter schema (JSON and text); `rbplan create --config_json=...`
with the named light-dark config and its parameters (the session flags over
it); `update --observation` with its flat observation of 3 values; `plan`;
`belief` (each particle samples x1 and carries x2..x3 as a Gaussian); the
session's text form names the model; and a bad parameter or observation
length fails with INVALID_ARGUMENT naming it. Prints one "ok ..." line per
check group and "N passed, 0 failed" at the end; exits 1 on the first
failure.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Sequence

from cli_test import Cli

DIMENSION = 3
PLUS_X1 = 1


def light_dark(dimension: int) -> str:
    return json.dumps({"named": {"model": "light-dark", "parameters": {"dimension": dimension}},
                       "seed": "5"})


def main(argv: Sequence[str]) -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rbplan", required=True)
    parser.add_argument("--server", required=True)
    args = parser.parse_args(argv)
    cli = Cli(args.rbplan, args.server)

    models = {model["name"]: model for model in cli.ok("models")["models"]}
    cli.check("light-dark" in models, f"models: {sorted(models)}")
    model = models["light-dark"]
    cli.check((model["source"], model["version"], model["scenarioField"])
              == ("plug-in", "1.0.0", "named"), f"models: light-dark {model!r}")
    cli.check(model["actionNames"][0] == "declare", f"models: actions {model['actionNames']}")
    schema = {parameter["name"]: parameter for parameter in model["parameters"]}
    cli.check("dimension" in schema and schema["dimension"]["integer"] is True
              and (schema["dimension"]["minimum"], schema["dimension"]["maximum"]) == (2, 12),
              f"models: the schema {schema!r}")
    code, text, _ = cli.run("models", output="text")
    row = [line for line in text.splitlines() if line.startswith("light-dark ")]
    cli.check(code == 0 and len(row) == 1 and "plug-in" in row[0] and "1.0.0" in row[0]
              and "  parameter dimension: " in text, f"models text: {text!r}")
    cli.note("models lists light-dark (plug-in, 1.0.0, its schema; json and text)")

    session = cli.ok("create", f"--config_json={light_dark(DIMENSION)}", "--particles=50",
                     "--iterations=50")
    name = session["name"]
    config = session["config"]
    cli.check(config["named"]["model"] == "light-dark", f"create: model {config!r}")
    cli.check(config["named"]["parameters"]["dimension"] == DIMENSION
              and "light" in config["named"]["parameters"],
              f"create: parameters in force {config['named']['parameters']!r}")
    cli.check(config["filter"]["particles"] == 50 and config["planner"]["maxIterations"] == 50,
              "create: the session flags over --config_json")
    cli.check(session["observationDim"] == DIMENSION, f"create: {session['observationDim']}")
    actions = [action["name"] for action in session["actions"]]
    cli.check(len(actions) == 2 * DIMENSION + 1 and actions[PLUS_X1] == "+x1",
              f"create: actions {actions}")
    code, text, _ = cli.run("get", name, output="text")
    cli.check(code == 0 and "model        light-dark (dimension=3" in text,
              f"get text names the model and its parameters: {text!r}")
    cli.note(f"create {name} from the named light-dark --config_json")

    update = cli.ok("update", name, f"--action={PLUS_X1}", "--observation=3.0,2.1,1.9",
                    "--expected_step=0")
    cli.check(update["step"] == "1" and update["replayed"] is False, f"update: {update!r}")
    cli.check(update["belief"]["particles"] == 50, "update: the belief's particles")
    # Without --expected_step: the CLI reads the session's step first.
    second = cli.ok("update", name, f"--action={PLUS_X1}", "--observation=2.5,2.0,2.0")
    cli.check(second["step"] == "2", f"update without --expected_step: {second['step']!r}")
    cli.note("update --observation (3 values, twice)")

    plan = cli.ok("plan", name, "--iterations=30")
    cli.check(0 <= plan["action"] < len(actions) and plan["actionName"] == actions[plan["action"]],
              f"plan: {plan['action']} {plan['actionName']}")
    cli.check(0 < int(plan["statistics"]["iterations"]) <= 30, "plan: iterations within the cap")
    code, text, _ = cli.run("plan", name, "--iterations=10", output="text")
    cli.check(code == 0 and text.startswith("action "), f"plan text: {text!r}")
    cli.note(f"plan -> {plan['actionName']}")

    belief = cli.ok("belief", name)
    particles = belief["particles"]
    cli.check(len(particles) == 50, f"belief: {len(particles)} particles")
    cli.check(all(len(p["sampled"]) == 1 and len(p["mean"]) == DIMENSION - 1
                  and len(p["covariance"]) == (DIMENSION - 1) ** 2 for p in particles),
              "belief: x1 sampled, x2..x3 a Gaussian")
    code, text, _ = cli.run("belief", name, output="text")
    cli.check(code == 0 and text.startswith(f"{name}/belief: RBPF"), f"belief text: {text!r}")
    cli.note("belief (json and text)")

    code, _, err = cli.run("create", f"--config_json={light_dark(13)}")
    cli.check(code == 1 and "INVALID_ARGUMENT" in err
              and "session_config.named.parameters.dimension" in err,
              f"dimension 13: {code} {err!r}")
    code, _, err = cli.run("update", name, f"--action={PLUS_X1}", "--observation=3.0",
                           "--expected_step=2")
    cli.check(code == 1 and "INVALID_ARGUMENT" in err and "expected 3 values" in err,
              f"an observation of 1 value: {code} {err!r}")
    cli.check(cli.ok("get", name)["step"] == "2", "the refused update changed nothing")
    cli.note("a bad parameter and a short observation: INVALID_ARGUMENT naming them")

    cli.check(cli.ok("delete", name) == {}, "delete the light-dark session")
    print(f"{cli.passed} passed, 0 failed", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
