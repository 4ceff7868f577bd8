#!/usr/bin/python3
"""The Python client on a model plug-in (issue 27, item 3).

    plugin_python_test.py --server HOST:PORT --stubs DIR

Run by with_server.py --model-plugin=<the light-dark example>, which serves
it. Checks, through client/python/rbplan_client.py only:
- list_models() lists light-dark as a plug-in (version 1.0.0, field "named")
  with its parameter schema (dimension, an integer in [2, 12]);
- session_config(model="light-dark", parameters={"dimension": 3}) opens a
  session of it: 3 observation values, 7 actions, the parameters in force;
- update_belief() with a flat observation of 3 values, plan(), get_belief()
  (each particle samples x1 and carries x2..x3 as a Gaussian);
- a Run stream of two steps on a new light-dark session;
- refusals: dimension 13 is INVALID_ARGUMENT naming
  session_config.named.parameters.dimension, an observation of the wrong
  length names the expected count, and parameters without a model are a
  ValueError before any call.
Prints "N passed, 0 failed" last.
"""

from __future__ import annotations

import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "client", "python"))

from script_checks import run_named_checks  # noqa: E402

DIMENSION = 3
PLUS_X1 = 1
OBSERVATION = [3.0, 2.1, 1.9]


def main(argv) -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--server", required=True)
    parser.add_argument("--stubs", required=True)
    args = parser.parse_args(argv)
    os.environ["RBPLAN_PYTHON_STUBS"] = args.stubs
    import rbplan_client as rb  # noqa: E402  (needs the stubs' path first)

    client = rb.RbplanClient(args.server, default_timeout=30.0)
    client.wait_for_ready(20.0)

    def config(**parameters):
        return rb.session_config(model="light-dark", parameters=parameters, particles=50,
                                 iterations=50, seed=5)

    def lists_the_plugin() -> None:
        models = {model.name: model for model in client.list_models()}
        assert "light-dark" in models, sorted(models)
        light_dark = models["light-dark"]
        assert light_dark.source == "plug-in", light_dark
        assert light_dark.version == "1.0.0", light_dark
        assert light_dark.scenario_field == "named", light_dark
        assert light_dark.action_names[0] == "declare", light_dark.action_names
        schema = {parameter.name: parameter for parameter in light_dark.parameters}
        dimension = schema["dimension"]
        assert (dimension.minimum, dimension.maximum, dimension.integer) == (2, 12, True), schema
        assert models["localization"].source == "built-in", models["localization"]

    def unary_session() -> None:
        session = client.create_session(config(dimension=DIMENSION))
        assert session.observation_dim == DIMENSION, session
        assert [action.name for action in session.actions][:3] == ["declare", "+x1", "-x1"], \
            session.actions
        assert len(session.actions) == 2 * DIMENSION + 1, session.actions
        assert session.config.WhichOneof("scenario") == "named", session.config
        assert session.config.named.model == "light-dark", session.config
        in_force = dict(session.config.named.parameters)
        assert in_force["dimension"] == DIMENSION and "light" in in_force, in_force

        update = client.update_belief(session.name, PLUS_X1, OBSERVATION,
                                      expected_step=session.step)
        assert update.step == 1, update
        plan = client.plan(session.name, max_iterations=50)
        assert 0 <= plan.action < 2 * DIMENSION + 1, plan
        assert plan.action_name == session.actions[plan.action].name, plan
        belief = client.get_belief(session.name)
        assert len(belief.particles) == 50, len(belief.particles)
        for particle in belief.particles:
            assert len(particle.sampled) == 1, particle
            assert len(particle.mean) == DIMENSION - 1, particle
            assert len(particle.covariance) == (DIMENSION - 1) ** 2, particle
        client.delete_session(session.name)

    def run_stream() -> None:
        start = rb.pb.RunStart(max_iterations=30, delete_on_close=True)
        start.create.session_config.CopyFrom(config(dimension=DIMENSION))
        with client.run(start) as stream:
            assert stream.session.observation_dim == DIMENSION, stream.session
            assert stream.session.config.named.model == "light-dark", stream.session.config
            action = stream.first_plan.action
            for step in (1, 2):
                response = stream.step(action, OBSERVATION, max_iterations=30)
                assert response.update.step == step, response.update
                assert response.update.belief.particles == 50, response.update.belief
                action = response.plan.action
                assert 0 <= action < 2 * DIMENSION + 1, response.plan
            assert stream.step_count == 2, stream.step_count

    def refusals() -> None:
        try:
            client.create_session(config(dimension=13))
            raise AssertionError("dimension 13 was accepted")
        except rb.RbplanError as error:
            assert error.code_name == "INVALID_ARGUMENT", error
            assert "session_config.named.parameters.dimension" in error.message, error
        session = client.create_session(config(dimension=2))
        try:
            client.update_belief(session.name, PLUS_X1, [3.0], expected_step=0)
            raise AssertionError("an observation of 1 value was accepted")
        except rb.RbplanError as error:
            assert error.code_name == "INVALID_ARGUMENT", error
            assert "expected 2 values" in error.message, error
        assert client.get_session(session.name).step == 0
        client.delete_session(session.name)
        try:
            rb.session_config(parameters={"dimension": 3})
            raise AssertionError("parameters without a model were accepted")
        except ValueError as error:
            assert "model" in str(error), error

    try:
        return run_named_checks([
            ("list_models lists the plug-in with its schema", lists_the_plugin),
            ("create, update_belief, plan, get_belief on light-dark", unary_session),
            ("a Run stream of two steps on light-dark", run_stream),
            ("bad parameters and observations refused naming the field", refusals),
        ])
    finally:
        client.close()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
