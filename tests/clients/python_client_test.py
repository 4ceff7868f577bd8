#!/usr/bin/python3
"""The Python client's keepalive and Run-stream watchdog.

    python_client_test.py --server-binary PATH --stubs DIR

- the channel is built with the keepalive options (grpc.insecure_channel
  intercepted: what the client passes, not what it says it passes);
- a Run step against a frozen server (SIGSTOP) fails with DEADLINE_EXCEEDED
  naming the step within about its deadline, and the step, resent with the
  same expected_step on a new stream once the server is back, is answered
  (replayed if the first attempt had been applied);
- keepalive closes the connection to a frozen server under a unary call with
  a long deadline, so the call fails with UNAVAILABLE long before it;
- a search_rescue session takes landmark observations (landmark_observation()),
  unary and on a Run stream, and a refusal names the reading.

Starts its own rbplan-server (loopback, --port 0, metrics off). Prints
"N passed, 0 failed" last.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time
from typing import Callable, List, Tuple

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "client", "python"))

from script_checks import run_named_checks  # noqa: E402
from with_server import Server  # noqa: E402

# Canonical observation of the initial belief's mean pose (-10, -10, pi/4).
OBSERVATION = [10.0, 0.785398, 10.0, -0.785398, 21.2132, 0.0, 15.8114, 0.463648]


def channel_options_are_passed(rb) -> None:
    captured = {}
    real = rb.grpc.insecure_channel

    def spy(target, options=None, compression=None):
        captured["options"] = dict(options or [])
        return real(target, options=options, compression=compression)

    rb.grpc.insecure_channel = spy
    try:
        client = rb.RbplanClient("127.0.0.1:1")
        client.close()
    finally:
        rb.grpc.insecure_channel = real
    options = captured["options"]
    assert options["grpc.keepalive_time_ms"] == 30000, options
    assert options["grpc.keepalive_timeout_ms"] == 10000, options
    assert options["grpc.keepalive_permit_without_calls"] == 0, options
    assert options["grpc.http2.max_pings_without_data"] == 2, options
    assert options["grpc.max_reconnect_backoff_ms"] == 10000, options
    assert options["grpc.max_receive_message_length"] == 64 << 20, options
    off = dict(rb.channel_options(keepalive_time=0))
    assert "grpc.keepalive_time_ms" not in off, off


class FrozenServer:
    """SIGSTOP for the with-block, SIGCONT after, whatever happens."""

    def __init__(self, server: Server):
        self.server = server

    def __enter__(self) -> "FrozenServer":
        self.server.freeze()
        return self

    def __exit__(self, *exc_info) -> None:
        self.server.thaw()


def step_watchdog(rb, server: Server) -> None:
    with rb.RbplanClient(server.address, default_timeout=10.0, step_timeout=1.0) as client:
        start = rb.pb.RunStart(create=rb.pb.CreateSessionRequest(
            session_config=rb.session_config(particles=50, seed=4)), max_iterations=10)
        stream = client.run(start)
        name = stream.session.name
        first = stream.step(stream.first_plan.action, OBSERVATION, max_iterations=10)
        assert first.update.step == 1, first
        action = first.plan.action
        with FrozenServer(server):
            began = time.monotonic()
            try:
                stream.step(action, OBSERVATION, max_iterations=10)
                raise AssertionError("a step against a frozen server was answered")
            except rb.RbplanError as error:
                waited = time.monotonic() - began
                print(f"watchdog: {error.code_name} after {waited:.2f} s", flush=True)
                assert error.code_name == "DEADLINE_EXCEEDED", error
                assert "Run(step 2, expected_step 1)" in error.message, error.message
                assert "no answer within 1 s" in error.message, error.message
                assert waited < 3.0, waited  # the step deadline is 1 s
        # Back: the same step with the same expected_step on a new stream.
        # The cancelled stream may hold the session for a moment.
        deadline = time.monotonic() + 10
        while True:
            try:
                resumed = client.run(rb.pb.RunStart(name=name, max_iterations=1))
                break
            except rb.RbplanError as error:
                if error.code_name != "FAILED_PRECONDITION" or time.monotonic() > deadline:
                    raise
                time.sleep(0.1)
        assert resumed.session.step in (1, 2), resumed.session
        # Resent with the step it was first sent with.
        answer = resumed.step(action, OBSERVATION, max_iterations=10, expected_step=1)
        assert answer.update.step == 2, answer.update
        assert answer.update.replayed == (resumed.session.step == 2), answer.update
        resumed.close()
        client.delete_session(name)


def keepalive_notices_a_frozen_server(rb, server: Server) -> None:
    with rb.RbplanClient(server.address, default_timeout=60.0, keepalive_time=1.0,
                         keepalive_timeout=1.0) as client:
        session = client.create_session(rb.session_config(particles=50, seed=5))
        with FrozenServer(server):
            began = time.monotonic()
            try:
                client.get_session(session.name)
                raise AssertionError("a call to a frozen server was answered")
            except rb.RbplanError as error:
                waited = time.monotonic() - began
                print(f"keepalive: UNAVAILABLE after {waited:.2f} s", flush=True)
                assert error.code_name == "UNAVAILABLE", error
                # About keepalive time + timeout (2 s); far below the 60 s deadline.
                assert waited < 15.0, waited
    # Cleaned up by a client with the default keepalive: a 1 s timeout is too
    # short for a server catching up after the freeze on a busy machine.
    with rb.RbplanClient(server.address, default_timeout=30.0) as cleaner:
        cleaner.wait_for_ready(30.0)
        cleaner.delete_session(session.name)


def search_rescue_session(rb, server: Server) -> None:
    """A search_rescue session takes a landmark observation, unary and on a Run stream,
    and refuses one that names an unknown landmark with the field."""
    config = rb.config_pb2.SessionConfig(seed=3)
    config.filter.particles = 20
    room = config.search_rescue.landmarks.add()
    room.mean.x, room.mean.y, room.victim_probability = 1.0, 0.0, 0.6
    with rb.RbplanClient(server.address, default_timeout=10.0) as client:
        session = client.create_session(config)
        assert session.observation_dim == 3, session
        scan = [a.index for a in session.actions if a.name == "scan"][0]
        seen = rb.landmark_observation(readings=[(0, 1.1, 0.02)], detections=[(0, True)])
        update = client.update_belief(session.name, scan, seen, expected_step=0)
        assert update.step == 1, update
        assert update.belief.landmarks[0].visited, update.belief
        assert update.belief.landmarks[0].victim_probability > 0.6, update.belief
        try:
            client.update_belief(session.name, scan,
                                 rb.landmark_observation(readings=[(4, 1.0, 0.0)]),
                                 expected_step=1)
            raise AssertionError("a reading of landmark 4 of 1 was taken")
        except rb.RbplanError as error:
            assert error.code_name == "INVALID_ARGUMENT", error
            assert "landmark_observation.readings[0].landmark" in error.message, error.message
        start = rb.pb.RunStart(create=rb.pb.CreateSessionRequest(session_config=config),
                               max_iterations=20)
        stream = client.run(start)
        response = stream.step(scan, seen, max_iterations=20)
        assert response.update.step == 1, response
        stream.close()


def list_models(rb, server: Server) -> None:
    """list_models: the served models in name order; each listed scenario_field, set to
    an empty message, opens a session with the listed actions and observation size."""
    with rb.RbplanClient(server.address, default_timeout=10.0) as client:
        models = client.list_models()
        names = [model.name for model in models]
        assert names == sorted(names), names
        assert {"localization", "search_rescue"} <= set(names), names
        version = client.get_server_info().version
        for model in models:
            assert model.source == "built-in" and model.version == version, model
            config = rb.config_pb2.SessionConfig(seed=2)
            config.filter.particles = 20
            field = rb.config_pb2.SessionConfig.DESCRIPTOR.fields_by_name[model.scenario_field]
            getattr(config, field.name).SetInParent()
            if model.scenario_field == "named":
                config.named.model = model.name
            session = client.create_session(config)
            try:
                assert [a.name for a in session.actions] == list(model.action_names), \
                    (model.name, session.actions)
                assert session.observation_dim == model.observation_dim, model
            finally:
                client.delete_session(session.name)
        localization = models[names.index("localization")]
        assert (localization.sampled_state_dim, localization.analytic_state_dim) == (1, 2), \
            localization


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--server-binary", required=True)
    parser.add_argument("--stubs", required=True)
    args = parser.parse_args()
    os.environ["RBPLAN_PYTHON_STUBS"] = args.stubs
    sys.path.insert(0, args.stubs)
    import rbplan_client as rb

    def on_signal(signum, _frame):
        raise SystemExit(f"python_client_test: got signal {signum}")
    signal.signal(signal.SIGTERM, on_signal)

    server = Server(args.server_binary, ["--metrics-port=-1", "--workers=2"], 30.0)
    try:
        server.wait_listening()
        checks: List[Tuple[str, Callable[[], None]]] = [
            ("channel options are passed", lambda: channel_options_are_passed(rb)),
            ("list_models lists what CreateSession takes", lambda: list_models(rb, server)),
            ("a search_rescue session takes landmark observations",
             lambda: search_rescue_session(rb, server)),
            ("Run step watchdog on a frozen server", lambda: step_watchdog(rb, server)),
            ("keepalive notices a frozen server",
             lambda: keepalive_notices_a_frozen_server(rb, server)),
        ]
        return run_named_checks(checks)
    finally:
        server.stop()


if __name__ == "__main__":
    sys.exit(main())
