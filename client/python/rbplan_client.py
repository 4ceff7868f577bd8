"""A small typed Python client for the rbplan planning service (rbplan.v1).

Runs on Debian's python3-grpcio and python3-protobuf (/usr/bin/python3). The
message and stub modules are generated at build time by CMake into
<build>/client/python; point RBPLAN_PYTHON_STUBS at that folder (or call
add_stubs_path() before importing this module's users' code).

    import rbplan_client as rb
    with rb.RbplanClient("127.0.0.1:50051") as client:
        session = client.create_session(rb.session_config(particles=100, seed=7))
        # or a model served by name, e.g. a plug-in, with its parameters:
        # rb.session_config(model="light-dark", parameters={"dimension": 3}, particles=100)
        plan = client.plan(session.name, max_iterations=50)
        update = client.update_belief(session.name, plan.action, observation,
                                      expected_step=session.step)

Every call has a deadline (the client's default_timeout unless a call names
its own) and raises RbplanError, which carries the canonical status code and
the server's message, instead of a bare grpc.RpcError. Every message of a Run
stream has one too (step_timeout): a step not answered in time cancels the
stream and raises RbplanError(DEADLINE_EXCEEDED) naming the step. The channel
pings the server while calls are in flight (keepalive, see channel_options),
so a dead connection fails the calls instead of hanging them.

TLS (docs/CLIENTS.md): RbplanClient(target, tls_ca="ca.pem") checks the
server's certificate against that CA bundle; tls=True against the system's
roots; tls_cert/tls_key (both or neither) add this client's certificate for a
server that asks for one (mutual TLS). Without any of them the channel is
plaintext.
"""

from __future__ import annotations

import os
import queue
import sys
import threading
from typing import Iterable, Iterator, List, Mapping, Optional, Sequence


def add_stubs_path(path: Optional[str]) -> None:
    """Puts the generated stubs' folder first on sys.path (None: no change)."""
    if path and path not in sys.path:
        sys.path.insert(0, path)


# The stubs live in the build tree, not beside this file: find them before the
# imports below. An explicit add_stubs_path() by the caller works as well.
add_stubs_path(os.environ.get("RBPLAN_PYTHON_STUBS"))

try:
    import grpc
    from google.protobuf import duration_pb2
    try:
        # In a checkout: the build tree's stubs (RBPLAN_PYTHON_STUBS).
        from grpc_health.v1 import health_pb2, health_pb2_grpc
    except ImportError:
        # The installed package (client/python/pyproject.toml) carries its own.
        from rbplan._grpc_health.v1 import health_pb2, health_pb2_grpc
    from rbplan.v1 import (belief_pb2, config_pb2, planning_service_pb2,
                           planning_service_pb2_grpc, session_pb2)
except ImportError as error:  # pragma: no cover - environment problem
    raise ImportError(
        f"rbplan_client: {error}. Install the package (pip install client/python, "
        "docs/CLIENTS.md), or build the 'rbplan_python_stubs' target and set "
        "RBPLAN_PYTHON_STUBS=<build>/client/python; use /usr/bin/python3, which "
        "sees Debian's python3-grpcio") from error

# Re-exported so that callers need not import the generated modules.
pb = planning_service_pb2

DEFAULT_TARGET = "127.0.0.1:50051"
# The request header naming the session a call is about ("sessions/{id}"), sent
# with every call on a session so that a proxy in front of several replicas
# can keep one session on one replica (docs/SCALING.md).
SESSION_HEADER = "x-rbplan-session"

# Keepalive (docs/CLIENTS.md): a ping every 30 s while calls are in flight,
# none without calls, at most 2 until the client sends data again, and the
# connection dropped when a ping is not acknowledged within 10 s. A gRPC
# server with default enforcement (at most one ping per 5 minutes on a
# connection it sends nothing on) accepts this.
KEEPALIVE_TIME_S = 30.0
KEEPALIVE_TIMEOUT_S = 10.0
MAX_PINGS_WITHOUT_DATA = 2
# Longest wait between two reconnection attempts (gRPC's default: 120 s).
MAX_RECONNECT_BACKOFF_S = 10.0


def channel_options(*, max_receive_message_bytes: int = 64 << 20,
                    keepalive_time: float = KEEPALIVE_TIME_S,
                    keepalive_timeout: float = KEEPALIVE_TIMEOUT_S) -> List[tuple]:
    """The grpc channel options RbplanClient builds its channel with.

    keepalive_time 0 turns keepalive off. Use them for a channel of your own
    (RbplanClient(channel=grpc.insecure_channel(target, options=channel_options()))).
    """
    options = [("grpc.max_receive_message_length", max_receive_message_bytes),
               ("grpc.max_reconnect_backoff_ms", int(MAX_RECONNECT_BACKOFF_S * 1000))]
    if keepalive_time > 0:
        options += [("grpc.keepalive_time_ms", int(round(keepalive_time * 1000))),
                    ("grpc.keepalive_timeout_ms", int(round(keepalive_timeout * 1000))),
                    ("grpc.keepalive_permit_without_calls", 0),
                    ("grpc.http2.max_pings_without_data", MAX_PINGS_WITHOUT_DATA)]
    return options


def _read_pem(argument: str, path) -> bytes:
    """The bytes of the PEM file `path`; ValueError naming `argument` if it cannot be used."""
    if not isinstance(path, (str, bytes, os.PathLike)) or not os.fspath(path):
        raise ValueError(f"{argument}: expected the path of a PEM file, got {path!r}")
    try:
        with open(path, "rb") as file:
            data = file.read()
    except OSError as error:
        raise ValueError(f"{argument}: cannot read {os.fsdecode(path)!r}: "
                         f"{error.strerror or error}") from None
    if b"-----BEGIN " not in data:
        raise ValueError(f"{argument}: {os.fsdecode(path)!r} is not a PEM file "
                         "(no -----BEGIN line)")
    return data


def channel_credentials(*, tls_ca: Optional[str] = None, tls_cert: Optional[str] = None,
                        tls_key: Optional[str] = None,
                        tls: bool = False) -> Optional[grpc.ChannelCredentials]:
    """TLS credentials from PEM files, read now; None (plaintext) when no argument asks for TLS.

    tls_ca: the CA bundle the server's certificate must chain to (None: the
    system's roots). tls_cert and tls_key, both or neither: this client's
    certificate chain and private key, for a server that requires mutual TLS.
    tls=True turns TLS on with the system's roots; any file implies it.
    ValueError, naming the argument, when a file cannot be read or is not PEM,
    or only one of tls_cert and tls_key is given. For a channel of your own:
    grpc.secure_channel(target, channel_credentials(tls_ca=...), options=channel_options()).
    """
    if (tls_cert is None) != (tls_key is None):
        raise ValueError("tls_key: needs tls_cert (its certificate)" if tls_cert is None
                         else "tls_cert: needs tls_key (its private key)")
    if not tls and tls_ca is None and tls_cert is None:
        return None
    root = _read_pem("tls_ca", tls_ca) if tls_ca is not None else None
    chain = _read_pem("tls_cert", tls_cert) if tls_cert is not None else None
    key = _read_pem("tls_key", tls_key) if tls_key is not None else None
    return grpc.ssl_channel_credentials(root_certificates=root, private_key=key,
                                        certificate_chain=chain)


class RbplanError(Exception):
    """A failed call: the canonical gRPC code and the server's message."""

    def __init__(self, code: grpc.StatusCode, message: str, method: str = ""):
        self.code = code
        self.message = message
        self.method = method
        super().__init__(f"{code.name}: {message}")

    @property
    def code_name(self) -> str:
        """"NOT_FOUND", "INVALID_ARGUMENT", ... as in every gRPC language."""
        return self.code.name

    @classmethod
    def from_rpc_error(cls, error: grpc.RpcError, method: str = "") -> "RbplanError":
        # Call errors implement grpc.Call; a few transport errors do not.
        code = error.code() if hasattr(error, "code") else grpc.StatusCode.UNKNOWN
        details = error.details() if hasattr(error, "details") else str(error)
        return cls(code, details or "", method)


def duration(seconds: float) -> duration_pb2.Duration:
    """A google.protobuf.Duration of `seconds` (fractions kept to the nanosecond)."""
    message = duration_pb2.Duration()
    message.FromNanoseconds(int(round(seconds * 1e9)))
    return message


def session_name(id_or_name: str) -> str:
    """"sessions/{id}" from either the id or the full name."""
    return id_or_name if id_or_name.startswith("sessions/") else f"sessions/{id_or_name}"


_FILTERS = {"rbpf": config_pb2.FILTER_KIND_RBPF, "sirpf": config_pb2.FILTER_KIND_SIRPF}
_PLANNERS = {
    "rb-pomcpow": config_pb2.PLANNER_ALGORITHM_RB_POMCPOW,
    "pomcpow": config_pb2.PLANNER_ALGORITHM_POMCPOW,
    "pomcpow-rb-sampled": config_pb2.PLANNER_ALGORITHM_POMCPOW_RB_SAMPLED,
    "rb-pomcp": config_pb2.PLANNER_ALGORITHM_RB_POMCP,
    "pomcp": config_pb2.PLANNER_ALGORITHM_POMCP,
}
_ROLLOUT_POLICIES = {
    "random": config_pb2.ROLLOUT_POLICY_RANDOM,
    "heuristic": config_pb2.ROLLOUT_POLICY_HEURISTIC,
    "guided": config_pb2.ROLLOUT_POLICY_GUIDED,
}
_LEAF_VALUES = {
    "rollout": config_pb2.LEAF_VALUE_ROLLOUT,
    "zero": config_pb2.LEAF_VALUE_ZERO,
    "heuristic": config_pb2.LEAF_VALUE_HEURISTIC,
}


def landmark_observation(readings: Iterable[tuple] = (),
                         detections: Iterable[tuple] = ()) -> planning_service_pb2.LandmarkObservation:
    """A search_rescue observation: readings (landmark, range, bearing), detections
    (landmark, detected) after a scan (docs/SEARCH_AND_RESCUE.md, The wire)."""
    message = planning_service_pb2.LandmarkObservation()
    for landmark, range_m, bearing in readings:
        message.readings.add(landmark=landmark, range=range_m, bearing=bearing)
    for landmark, detected in detections:
        message.detections.add(landmark=landmark, detected=bool(detected))
    return message


def _set_observation(message, observation) -> None:
    """An UpdateBeliefRequest's or RunStep's observation: values or a LandmarkObservation."""
    if isinstance(observation, planning_service_pb2.LandmarkObservation):
        message.landmark_observation.CopyFrom(observation)
    else:
        message.observation.extend(list(observation))


def _lookup(table: dict, what: str, value: str) -> int:
    try:
        return table[value.lower().replace("_", "-")]
    except KeyError:
        raise ValueError(f"unknown {what} {value!r}; expected one of {', '.join(table)}") from None


def session_config(*, filter_kind: Optional[str] = None, particles: Optional[int] = None,
                   planner: Optional[str] = None, iterations: Optional[int] = None,
                   budget: Optional[float] = None, threads: Optional[int] = None,
                   seed: Optional[int] = None, rollout_policy: Optional[str] = None,
                   leaf_value: Optional[str] = None,
                   condition_on_survival: Optional[bool] = None,
                   planner_preset: Optional[str] = None, model: Optional[str] = None,
                   parameters: Optional[Mapping[str, object]] = None
                   ) -> config_pb2.SessionConfig:
    """The canonical localization problem (or the model `model`) with only the given fields set.

    Everything left None keeps the server's default (config.proto documents
    each), so the client holds no second copy of them. `filter_kind` is "rbpf" or
    "sirpf"; `planner` one of "rb-pomcpow", "pomcpow", "pomcpow-rb-sampled",
    "rb-pomcp", "pomcp"; `budget` the default plan budget in seconds;
    `rollout_policy` "random", "heuristic" or "guided"; `leaf_value` "rollout",
    "zero" or "heuristic"; `planner_preset` "default" or "paper" (the server
    checks the name; the other planner fields override the preset's values).

    `model` names a model served by name (ListModels' scenario_field "named",
    e.g. a plug-in such as "light-dark"): the config's scenario is then
    SessionConfig.named, with `parameters` (a dict of numbers, its
    ModelParameter names) as NamedScenario.parameters; unset parameters take
    the model's defaults, and the server checks them against the model's
    schema (INVALID_ARGUMENT naming session_config.named.parameters.NAME).
    `parameters` without `model` is a ValueError.
    """
    message = config_pb2.SessionConfig()
    if model is not None:
        message.named.model = model
        message.named.parameters.update(dict(parameters or {}))
    elif parameters is not None:
        raise ValueError("parameters: only a model served by name (model=...) takes parameters")
    else:
        message.localization.SetInParent()  # the empty scenario is the canonical one
    if filter_kind is not None:
        message.filter.kind = _FILTERS[filter_kind.lower().replace("_", "-")]
    if particles is not None:
        message.filter.particles = particles
    if planner is not None:
        message.planner.algorithm = _PLANNERS[planner.lower().replace("_", "-")]
    if iterations is not None:
        message.planner.max_iterations = iterations
    if budget is not None:
        message.planner.default_budget.CopyFrom(duration(budget))
    if threads is not None:
        message.planner.threads = threads
    if rollout_policy is not None:
        message.planner.rollout_policy = _lookup(_ROLLOUT_POLICIES, "rollout policy",
                                                 rollout_policy)
    if leaf_value is not None:
        message.planner.leaf_value = _lookup(_LEAF_VALUES, "leaf value", leaf_value)
    if condition_on_survival is not None:
        message.planner.condition_on_survival = condition_on_survival
    if planner_preset is not None:
        message.planner.preset = planner_preset
    if seed is not None:
        message.seed = seed
    return message


class _Watchdog:
    """Cancels `call` unless the with-block ends within `timeout` s (None: never).

    A stream's blocking read has no timeout of its own; this bounds it.
    """

    def __init__(self, call, timeout: Optional[float]):
        self.fired = threading.Event()
        self._timer = None
        if timeout is not None:
            self._timer = threading.Timer(timeout, self._expire, args=(call,))
            self._timer.daemon = True

    def _expire(self, call) -> None:
        self.fired.set()
        call.cancel()

    def __enter__(self) -> "_Watchdog":
        if self._timer is not None:
            self._timer.start()
        return self

    def __exit__(self, *exc_info) -> None:
        if self._timer is not None:
            self._timer.cancel()


class RunStream:
    """The client side of the Run stream: one step in, one response out.

    Made by RbplanClient.run(), which has already sent the start message and
    read its answer (the session and the first plan). Each answer must come
    within `step_timeout` seconds (None: only the stream's `timeout` bounds
    it); if not, the stream is cancelled and RbplanError(DEADLINE_EXCEEDED)
    names the step. The step may or may not have been applied: send it again
    with the same expected_step on a new stream (RunStart(name=...)), and the
    server replays an applied step instead of applying it twice.
    """

    _CLOSE = object()

    def __init__(self, stub: planning_service_pb2_grpc.PlanningServiceStub,
                 start: planning_service_pb2.RunStart, timeout: Optional[float],
                 metadata: Sequence[tuple], step_timeout: Optional[float] = None):
        # gRPC Python's synchronous bidi calls read requests from an iterator
        # on their own thread; a queue lets us feed it one step at a time.
        self._requests: "queue.Queue[object]" = queue.Queue()
        self._requests.put(planning_service_pb2.RunRequest(start=start))
        self._call = stub.Run(self._request_iterator(), timeout=timeout, metadata=metadata)
        self._closed = False
        self.step_timeout = step_timeout
        first = self._next("Run(start)", step_timeout)
        self.session = first.session
        self.first_plan = first.plan
        self.step_count = first.session.step

    def _request_iterator(self) -> Iterator[planning_service_pb2.RunRequest]:
        while True:
            item = self._requests.get()
            if item is RunStream._CLOSE:
                return
            yield item

    def _next(self, what: str, timeout: Optional[float]) -> planning_service_pb2.RunResponse:
        watchdog = _Watchdog(self._call, timeout)
        try:
            with watchdog:
                response = next(self._call)
        except grpc.RpcError as error:
            self._end_requests()
            if watchdog.fired.is_set():
                raise self._watchdog_error(what, timeout) from None
            raise RbplanError.from_rpc_error(error, what) from None
        except StopIteration:
            self._end_requests()
            raise RbplanError(grpc.StatusCode.INTERNAL,
                              "the server closed the Run stream without answering", what) from None
        if watchdog.fired.is_set():
            # The answer came as the timer cancelled the stream: too late,
            # and the stream is over all the same.
            self._end_requests()
            raise self._watchdog_error(what, timeout)
        return response

    @staticmethod
    def _watchdog_error(what: str, timeout: Optional[float]) -> RbplanError:
        return RbplanError(grpc.StatusCode.DEADLINE_EXCEEDED,
                           f"{what}: no answer within {timeout:g} s (the step deadline); the Run "
                           "stream was cancelled", what)

    def _end_requests(self) -> None:
        # Releases gRPC's request thread, which would otherwise wait on the
        # queue for a step that will never come.
        self._closed = True
        self._requests.put(RunStream._CLOSE)

    def step(self, action: int, observation: Iterable[float], *,
             budget: Optional[float] = None, max_iterations: Optional[int] = None,
             check_step: bool = True, expected_step: Optional[int] = None,
             timeout: Optional[float] = None) -> planning_service_pb2.RunResponse:
        """Reports the action taken and what followed; returns update and next plan.

        expected_step is sent when check_step (default: the stream's step_count;
        give the step a resent step was first sent with). `timeout` (seconds)
        bounds this step's answer; None: the stream's step_timeout.
        """
        if self._closed:
            raise RbplanError(grpc.StatusCode.FAILED_PRECONDITION, "the Run stream is closed")
        message = planning_service_pb2.RunStep(action=action)
        _set_observation(message, observation)
        if check_step:
            message.expected_step = self.step_count if expected_step is None else expected_step
        if budget is not None:
            message.budget.CopyFrom(duration(budget))
        if max_iterations is not None:
            message.max_iterations = max_iterations
        self._requests.put(planning_service_pb2.RunRequest(step=message))
        what = (f"Run(step {message.expected_step + 1}, expected_step {message.expected_step})"
                if check_step else f"Run(step {self.step_count + 1})")
        response = self._next(what, self.step_timeout if timeout is None else timeout)
        if response.HasField("update"):
            self.step_count = response.update.step
        return response

    def close(self) -> None:
        """Half-closes the stream and waits (at most step_timeout) for the server's status."""
        if self._closed:
            return
        self._end_requests()
        watchdog = _Watchdog(self._call, self.step_timeout)
        try:
            with watchdog:
                for _ in self._call:  # nothing is expected; drain until the status
                    pass
        except grpc.RpcError as error:
            if watchdog.fired.is_set():
                raise RbplanError(grpc.StatusCode.DEADLINE_EXCEEDED,
                                  f"Run(close): the stream did not end within "
                                  f"{self.step_timeout:g} s (the step deadline); it was cancelled",
                                  "Run(close)") from None
            if error.code() != grpc.StatusCode.CANCELLED:
                raise RbplanError.from_rpc_error(error, "Run(close)") from None

    def cancel(self) -> None:
        self._end_requests()
        self._call.cancel()

    def __enter__(self) -> "RunStream":
        return self

    def __exit__(self, *exc_info) -> None:
        if exc_info[0] is None:
            self.close()
        else:
            self.cancel()


class RbplanClient:
    """The unary calls of rbplan.v1.PlanningService, with deadlines and typed errors."""

    def __init__(self, target: str = DEFAULT_TARGET, *, default_timeout: float = 30.0,
                 stream_timeout: float = 3600.0, step_timeout: Optional[float] = 30.0,
                 token: Optional[str] = None, channel: Optional[grpc.Channel] = None,
                 max_receive_message_bytes: int = 64 << 20,
                 keepalive_time: float = KEEPALIVE_TIME_S,
                 keepalive_timeout: float = KEEPALIVE_TIMEOUT_S,
                 tls_ca: Optional[str] = None, tls_cert: Optional[str] = None,
                 tls_key: Optional[str] = None, tls: bool = False):
        """tls_ca, tls_cert, tls_key, tls: see channel_credentials(); none of them: plaintext."""
        # What the channel is built with (ignored when a channel is given).
        self.channel_options = channel_options(
            max_receive_message_bytes=max_receive_message_bytes, keepalive_time=keepalive_time,
            keepalive_timeout=keepalive_timeout)
        if channel is not None:
            if tls or tls_ca is not None or tls_cert is not None or tls_key is not None:
                raise ValueError("channel: the tls arguments cannot apply to a channel given "
                                 "ready-made; build it with channel_credentials()")
            self._channel = channel
        else:
            credentials = channel_credentials(tls_ca=tls_ca, tls_cert=tls_cert,
                                              tls_key=tls_key, tls=tls)
            if credentials is None:
                self._channel = grpc.insecure_channel(target, options=self.channel_options)
            else:
                self._channel = grpc.secure_channel(target, credentials,
                                                    options=self.channel_options)
        self._stub = planning_service_pb2_grpc.PlanningServiceStub(self._channel)
        self._health = health_pb2_grpc.HealthStub(self._channel)
        self.default_timeout = default_timeout
        self.stream_timeout = stream_timeout
        self.step_timeout = step_timeout
        self._metadata = (("authorization", f"Bearer {token}"),) if token else ()

    def _session_metadata(self, session: str) -> Sequence[tuple]:
        """The call's metadata, with SESSION_HEADER naming `session` when there is one."""
        if not session:
            return self._metadata
        if session.endswith("/belief"):
            session = session[:-len("/belief")]
        return (*self._metadata, (SESSION_HEADER, session))

    def _call(self, method: str, request, timeout: Optional[float], session: str = ""):
        try:
            return getattr(self._stub, method)(
                request, timeout=self.default_timeout if timeout is None else timeout,
                metadata=self._session_metadata(session))
        except grpc.RpcError as error:
            raise RbplanError.from_rpc_error(error, method) from None

    def wait_for_ready(self, timeout: float) -> None:
        """Returns once the channel is connected; RbplanError(DEADLINE_EXCEEDED) if not."""
        try:
            grpc.channel_ready_future(self._channel).result(timeout=timeout)
        except grpc.FutureTimeoutError:
            raise RbplanError(grpc.StatusCode.DEADLINE_EXCEEDED,
                              f"not connected within {timeout} s") from None

    def check_health(self, service: str = "", timeout: Optional[float] = None) -> int:
        """The grpc.health.v1 ServingStatus (health_pb2.HealthCheckResponse.SERVING, ...)."""
        try:
            response = self._health.Check(
                health_pb2.HealthCheckRequest(service=service),
                timeout=self.default_timeout if timeout is None else timeout,
                metadata=self._metadata)
        except grpc.RpcError as error:
            raise RbplanError.from_rpc_error(error, "Check") from None
        return response.status

    def get_server_info(self, *,
                        timeout: Optional[float] = None) -> planning_service_pb2.ServerInfo:
        """The server's version and API package ("rbplan.v1")."""
        return self._call("GetServerInfo", planning_service_pb2.GetServerInfoRequest(), timeout)

    def list_models(self, *, timeout: Optional[float] = None
                    ) -> List[planning_service_pb2.ModelDescription]:
        """The models the server serves, in name order: each one's SessionConfig field
        (scenario_field), its version and source, and the state sizes, observation size
        and action names of its default scenario."""
        return list(self._call("ListModels", planning_service_pb2.ListModelsRequest(),
                               timeout).models)

    def create_session(self, config: Optional[config_pb2.SessionConfig] = None, *,
                       session_id: str = "",
                       timeout: Optional[float] = None) -> session_pb2.Session:
        """A new session; config None is the canonical problem with server defaults."""
        request = planning_service_pb2.CreateSessionRequest(session_id=session_id)
        request.session_config.CopyFrom(config if config is not None else session_config())
        return self._call("CreateSession", request, timeout,
                          session_name(session_id) if session_id else "")

    def get_session(self, name: str, *, timeout: Optional[float] = None) -> session_pb2.Session:
        return self._call("GetSession",
                          planning_service_pb2.GetSessionRequest(name=session_name(name)), timeout,
                          session_name(name))

    def list_sessions(self, page_size: int = 0, page_token: str = "", *,
                      timeout: Optional[float] = None) -> planning_service_pb2.ListSessionsResponse:
        return self._call("ListSessions",
                          planning_service_pb2.ListSessionsRequest(page_size=page_size,
                                                                   page_token=page_token),
                          timeout)

    def list_all_sessions(self, max_sessions: int = 100_000, *,
                          timeout: Optional[float] = None) -> List[session_pb2.Session]:
        """Every page in name order, at most max_sessions sessions."""
        sessions: List[session_pb2.Session] = []
        token = ""
        while len(sessions) < max_sessions:
            page = self.list_sessions(page_token=token, timeout=timeout)
            sessions.extend(page.sessions[:max_sessions - len(sessions)])
            if not page.next_page_token or not page.sessions:
                break
            token = page.next_page_token
        return sessions

    def delete_session(self, name: str, *, timeout: Optional[float] = None) -> None:
        self._call("DeleteSession",
                   planning_service_pb2.DeleteSessionRequest(name=session_name(name)), timeout,
                   session_name(name))

    def update_belief(self, name: str, action: int, observation, *,
                      expected_step: int,
                      timeout: Optional[float] = None) -> planning_service_pb2.UpdateBeliefResponse:
        """One filter step; expected_step (the session's step before it) makes retries safe.

        `observation`: the values (localization, a named or plug-in model: its
        Session.observation_dim numbers), or for a search_rescue session a
        planning_service_pb2.LandmarkObservation (landmark_observation() builds one).
        """
        request = planning_service_pb2.UpdateBeliefRequest(
            name=session_name(name), action=action, expected_step=expected_step)
        _set_observation(request, observation)
        return self._call("UpdateBelief", request, timeout, request.name)

    def plan(self, name: str, *, budget: Optional[float] = None,
             max_iterations: Optional[int] = None, tree_depth: Optional[int] = None,
             timeout: Optional[float] = None) -> planning_service_pb2.PlanResponse:
        """The next action; budget in seconds (None: the session's default)."""
        request = planning_service_pb2.PlanRequest(name=session_name(name))
        if budget is not None:
            request.budget.CopyFrom(duration(budget))
        if max_iterations is not None:
            request.max_iterations = max_iterations
        if tree_depth is not None:
            request.tree_depth = tree_depth
        return self._call("Plan", request, timeout, request.name)

    def get_belief(self, name: str, *, timeout: Optional[float] = None) -> belief_pb2.Belief:
        full = session_name(name)
        if not full.endswith("/belief"):
            full += "/belief"
        return self._call("GetBelief", planning_service_pb2.GetBeliefRequest(name=full), timeout,
                          full)

    def run(self, start: planning_service_pb2.RunStart, *, timeout: Optional[float] = None,
            step_timeout: Optional[float] = None) -> RunStream:
        """Opens a Run stream; `timeout` covers the whole stream, `step_timeout` each answer."""
        if start.WhichOneof("session") == "create":
            session = session_name(start.create.session_id) if start.create.session_id else ""
        else:
            session = session_name(start.name) if start.name else ""
        return RunStream(self._stub, start, self.stream_timeout if timeout is None else timeout,
                         self._session_metadata(session),
                         self.step_timeout if step_timeout is None else step_timeout)

    def close(self) -> None:
        self._channel.close()

    def __enter__(self) -> "RbplanClient":
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()
