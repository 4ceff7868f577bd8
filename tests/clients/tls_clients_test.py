#!/usr/bin/python3
"""The Python, Node and C++ clients against a TLS and a mutual-TLS rbplan-server.

    tls_clients_test.py --server-binary PATH --stubs DIR --rbplan PATH --rbplan-sim PATH
                        --rbplan-load PATH [--node PATH]

Makes, with the openssl CLI in a temporary folder, a CA, a server certificate
(subjectAltName IP:127.0.0.1, DNS:localhost) and a client certificate it
signs, and another CA with a client certificate of its own ("stranger"). Starts
three rbplan-servers on 127.0.0.1 (--port 0, metrics off): one with TLS, one with
mutual TLS (--tls-client-ca), one with TLS and bearer tokens (--auth-tokens).
Then checks:

- Python: RbplanClient(tls_ca=...) builds a grpc.secure_channel with the same
  options as the plaintext one; it creates a session, updates and plans over
  TLS; plaintext against the TLS server and the wrong CA fail with
  UNAVAILABLE; under mutual TLS the client certificate is served, no
  certificate or the stranger's is refused; a missing file, a non-PEM file and
  only one of tls_cert/tls_key are ValueErrors naming the argument; the
  example episode.py takes --tls-ca/--tls-cert/--tls-key;
- Node: the same through one `node` process driving rbplan_client.js (its
  tlsCa/tlsCert/tlsKey options; the options' errors are INVALID_ARGUMENT
  naming the option), and examples/episode.js with the TLS flags;
- C++: `rbplan --tls-ca ... health` prints SERVING (plaintext fails; under
  mutual TLS with --tls-cert/--tls-key it is served, without them not), and
  rbplan-sim plays an episode over TLS and mutual TLS;
- every client's example over TLS with a token: episode.py and episode.js
  (unary and streamed), `rbplan list`, rbplan-sim and rbplan-load, each with
  --token (and once from $RBPLAN_TOKEN) served, and each without a token
  refused with UNAUTHENTICATED.

Every process has a timeout and every server is stopped. Prints
"N passed, M failed" last; exits 0 only when none failed. NODE_PATH must name
the folder holding @grpc/grpc-js and @grpc/proto-loader (the node_install
fixture).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from typing import Callable, Dict, List, Optional, Sequence, Tuple

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "client", "python"))

from script_checks import run_named_checks  # noqa: E402
from with_server import Server  # noqa: E402

# Canonical observation of the initial belief's mean pose (-10, -10, pi/4).
OBSERVATION = [10.0, 0.785398, 10.0, -0.785398, 21.2132, 0.0, 15.8114, 0.463648]
PYTHON_EXAMPLE = os.path.join(ROOT, "client", "python", "examples", "episode.py")
NODE_CLIENT = os.path.join(ROOT, "client", "node", "rbplan_client.js")
NODE_EXAMPLE = os.path.join(ROOT, "client", "node", "examples", "episode.js")
EXAMPLE_ARGS = ["--steps", "2", "--iterations", "10", "--particles", "30", "--timeout", "10"]
# The token the tokened server knows (its file holds only the SHA-256).
TOKEN = "fleet-a-secret-token"


class Pki:
    """PEM files made by the openssl CLI in a temporary folder."""

    def __init__(self) -> None:
        self.dir = tempfile.mkdtemp(prefix="rbplan-tls-clients-")

    def path(self, name: str) -> str:
        return os.path.join(self.dir, name)

    def _run(self, *command: str) -> None:
        result = subprocess.run(["openssl", *command], stdin=subprocess.DEVNULL,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                timeout=30)
        if result.returncode != 0:
            raise RuntimeError(f"openssl {' '.join(command)} failed: {result.stdout}")

    def make_ca(self, ca: str) -> None:
        self._run("req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1",
                  "-nodes", "-keyout", self.path(ca + ".key"), "-out", self.path(ca + ".pem"),
                  "-days", "2", "-subj", f"/CN={ca}")

    def make_cert(self, name: str, ca: str) -> None:
        extensions = self.path(name + ".ext")
        with open(extensions, "w") as file:
            file.write("subjectAltName=IP:127.0.0.1,DNS:localhost\n")
        self._run("req", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes",
                  "-keyout", self.path(name + ".key"), "-out", self.path(name + ".csr"),
                  "-subj", f"/CN={name}")
        self._run("x509", "-req", "-in", self.path(name + ".csr"), "-CA", self.path(ca + ".pem"),
                  "-CAkey", self.path(ca + ".key"), "-CAcreateserial",
                  "-out", self.path(name + ".pem"), "-days", "2", "-extfile", extensions)

    def remove(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)


def run(command: Sequence[str], timeout: float = 30.0,
        env: Optional[Dict[str, str]] = None) -> subprocess.CompletedProcess:
    """`command` to its end (at most `timeout` s: then an AssertionError)."""
    try:
        return subprocess.run(list(command), stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, timeout=timeout,
                              env=env if env is not None else os.environ)
    except subprocess.TimeoutExpired:
        raise AssertionError(f"{command[0]} did not finish within {timeout} s") from None


def describe(result: subprocess.CompletedProcess) -> str:
    return f"exit {result.returncode}; stdout {result.stdout!r}; stderr {result.stderr!r}"


class Checks:
    def __init__(self, rb, args: argparse.Namespace, pki: Pki, tls: Server, mtls: Server,
                 tokened: Server):
        self.rb = rb
        self.args = args
        self.pki = pki
        self.tls = tls.address
        self.mtls = mtls.address
        self.tokened = tokened.address
        self.ca = pki.path("ca.pem")
        self.other_ca = pki.path("other-ca.pem")
        self.client_files = {"tls_ca": self.ca, "tls_cert": pki.path("client.pem"),
                             "tls_key": pki.path("client.key")}
        self.stranger_files = {"tls_ca": self.ca, "tls_cert": pki.path("stranger.pem"),
                               "tls_key": pki.path("stranger.key")}

    # --- Python -----------------------------------------------------------

    def python_session(self, address: str, **tls) -> None:
        """Health, create, update, plan, delete over a client built with `tls`."""
        rb = self.rb
        with rb.RbplanClient(address, default_timeout=10.0, **tls) as client:
            assert client.check_health() == rb.health_pb2.HealthCheckResponse.SERVING
            session = client.create_session(rb.session_config(particles=30, seed=3))
            plan = client.plan(session.name, max_iterations=20)
            update = client.update_belief(session.name, plan.action, OBSERVATION,
                                          expected_step=session.step)
            assert update.step == session.step + 1, update.step
            client.plan(session.name, max_iterations=20)
            client.delete_session(session.name)

    def python_failure(self, address: str, **tls) -> str:
        """The code name of the first call's failure (AssertionError if it succeeds)."""
        rb = self.rb
        began = time.monotonic()
        try:
            self.python_session(address, **tls)
        except rb.RbplanError as error:
            print(f"  python {sorted(tls) or 'plaintext'}: {error.code_name} after "
                  f"{time.monotonic() - began:.2f} s: {error.message[:120]}", flush=True)
            return error.code_name
        raise AssertionError(f"a client with {tls or 'plaintext'} was served")

    def python_secure_channel_options(self) -> None:
        rb = self.rb
        captured = {}
        real_secure, real_insecure = rb.grpc.secure_channel, rb.grpc.insecure_channel

        def secure(target, credentials, options=None, compression=None):
            captured["secure"] = dict(options or [])
            captured["credentials"] = credentials
            return real_secure(target, credentials, options=options, compression=compression)

        def insecure(target, options=None, compression=None):
            captured["insecure"] = dict(options or [])
            return real_insecure(target, options=options, compression=compression)

        rb.grpc.secure_channel, rb.grpc.insecure_channel = secure, insecure
        try:
            rb.RbplanClient("127.0.0.1:1", tls_ca=self.ca).close()
            rb.RbplanClient("127.0.0.1:1").close()
            rb.RbplanClient("127.0.0.1:1", tls=True).close()  # the system's roots
        finally:
            rb.grpc.secure_channel, rb.grpc.insecure_channel = real_secure, real_insecure
        assert isinstance(captured["credentials"], rb.grpc.ChannelCredentials), captured
        assert captured["secure"] == captured["insecure"], captured
        assert captured["secure"]["grpc.keepalive_time_ms"] == 30000, captured
        assert captured["secure"]["grpc.http2.max_pings_without_data"] == 2, captured

    def python_tls(self) -> None:
        self.python_session(self.tls, tls_ca=self.ca)
        code = self.python_failure(self.tls)
        assert code == "UNAVAILABLE", code
        code = self.python_failure(self.tls, tls_ca=self.other_ca)
        assert code == "UNAVAILABLE", code

    def python_mtls(self) -> None:
        self.python_session(self.mtls, **self.client_files)
        code = self.python_failure(self.mtls, tls_ca=self.ca)
        assert code == "UNAVAILABLE", code
        code = self.python_failure(self.mtls, **self.stranger_files)
        assert code == "UNAVAILABLE", code

    def python_argument_errors(self) -> None:
        rb = self.rb
        missing = self.pki.path("missing.pem")
        not_pem = self.pki.path("server.ext")
        client_pem, client_key = self.client_files["tls_cert"], self.client_files["tls_key"]
        # (arguments, what the message starts with, what else it says)
        cases = [
            ({"tls_ca": missing}, "tls_ca: cannot read", "No such file"),
            ({"tls_ca": not_pem}, "tls_ca: ", "not a PEM file"),
            ({"tls_ca": ""}, "tls_ca: ", "expected the path"),
            ({"tls_cert": client_pem}, "tls_cert: needs tls_key", ""),
            ({"tls_key": client_key}, "tls_key: needs tls_cert", ""),
            ({"tls_ca": self.ca, "tls_cert": missing, "tls_key": client_key},
             "tls_cert: cannot read", ""),
            ({"tls_ca": self.ca, "tls_cert": client_pem, "tls_key": missing},
             "tls_key: cannot read", ""),
            ({"tls_ca": self.ca, "channel": rb.grpc.insecure_channel(self.tls)}, "channel: ", ""),
        ]
        for kwargs, prefix, also in cases:
            try:
                rb.RbplanClient(self.tls, **kwargs).close()
            except ValueError as error:
                assert str(error).startswith(prefix) and also in str(error), (kwargs, str(error))
                continue
            finally:
                if "channel" in kwargs:
                    kwargs["channel"].close()
            raise AssertionError(f"RbplanClient({kwargs}) raised no ValueError")

    def python_example(self) -> None:
        command = ["/usr/bin/python3", PYTHON_EXAMPLE, "--server", self.mtls, "--stubs",
                   self.args.stubs, *EXAMPLE_ARGS]
        result = run(command + ["--tls-ca", self.ca, "--tls-cert", self.client_files["tls_cert"],
                                "--tls-key", self.client_files["tls_key"]])
        assert result.returncode == 0 and "outcome: " in result.stdout, describe(result)
        result = run(command + ["--tls-ca", self.ca])  # no client certificate
        assert result.returncode == 1 and "error: UNAVAILABLE" in result.stderr, describe(result)
        result = run(command + ["--tls-cert", self.client_files["tls_cert"]])
        assert result.returncode == 2 and "tls_cert: needs tls_key" in result.stderr, \
            describe(result)

    # --- Node -------------------------------------------------------------

    def node_cases(self) -> List[dict]:
        node_client = {"tlsCa": self.ca, "tlsCert": self.client_files["tls_cert"],
                       "tlsKey": self.client_files["tls_key"]}
        node_stranger = {"tlsCa": self.ca, "tlsCert": self.stranger_files["tls_cert"],
                         "tlsKey": self.stranger_files["tls_key"]}
        missing = self.pki.path("missing.pem")
        return [
            {"name": "tls with tlsCa", "address": self.tls, "options": {"tlsCa": self.ca},
             "expect": "ok"},
            {"name": "plaintext to tls", "address": self.tls, "options": {},
             "expect": "UNAVAILABLE"},
            {"name": "wrong CA", "address": self.tls, "options": {"tlsCa": self.other_ca},
             "expect": "UNAVAILABLE"},
            {"name": "mtls with certificate", "address": self.mtls, "options": node_client,
             "expect": "ok"},
            {"name": "mtls without certificate", "address": self.mtls,
             "options": {"tlsCa": self.ca}, "expect": "fail"},
            {"name": "mtls with the stranger's certificate", "address": self.mtls,
             "options": node_stranger, "expect": "fail"},
            {"name": "missing tlsCa", "address": self.tls, "options": {"tlsCa": missing},
             "expect": "INVALID_ARGUMENT", "message": "tlsCa: cannot read"},
            {"name": "non-PEM tlsCa", "address": self.tls,
             "options": {"tlsCa": self.pki.path("server.ext")},
             "expect": "INVALID_ARGUMENT", "message": "not a PEM file"},
            {"name": "tlsCert alone", "address": self.tls,
             "options": {"tlsCert": node_client["tlsCert"]},
             "expect": "INVALID_ARGUMENT", "message": "tlsCert: needs tlsKey"},
            {"name": "tlsKey alone", "address": self.tls,
             "options": {"tlsKey": node_client["tlsKey"]},
             "expect": "INVALID_ARGUMENT", "message": "tlsKey: needs tlsCert"},
        ]

    def node_client(self) -> None:
        cases = self.node_cases()
        env = dict(os.environ, RBPLAN_TLS_CASES=json.dumps(cases), RBPLAN_NODE_CLIENT=NODE_CLIENT)
        result = run([self.args.node, "-e", NODE_SCRIPT], timeout=45.0, env=env)
        assert result.returncode == 0, describe(result)
        lines = [line for line in result.stdout.splitlines() if line.startswith("{")]
        outcomes = [json.loads(line) for line in lines]
        assert len(outcomes) == len(cases), describe(result)
        failures = []
        for case, outcome in zip(cases, outcomes):
            print(f"  node {case['name']}: {outcome}", flush=True)
            expect = case["expect"]
            if expect == "ok":
                good = outcome["ok"]
            elif expect == "fail":
                good = not outcome["ok"] and outcome["code"] == "UNAVAILABLE"
            else:
                good = (not outcome["ok"] and outcome["code"] == expect and
                        case.get("message", "") in outcome["message"])
            if not good:
                failures.append(f"{case['name']}: expected {expect}, got {outcome}")
        assert not failures, "; ".join(failures)

    def node_example(self) -> None:
        command = [self.args.node, NODE_EXAMPLE, "--server", self.mtls, *EXAMPLE_ARGS]
        result = run(command + ["--tls-ca", self.ca, "--tls-cert", self.client_files["tls_cert"],
                                "--tls-key", self.client_files["tls_key"], "--stream"])
        assert result.returncode == 0 and "outcome: " in result.stdout, describe(result)
        result = run([self.args.node, NODE_EXAMPLE, "--server", self.tls, *EXAMPLE_ARGS,
                      "--tls-ca", self.ca])
        assert result.returncode == 0 and "outcome: " in result.stdout, describe(result)
        result = run(command + ["--tls-ca", self.ca])  # no client certificate
        assert result.returncode == 1 and "error: UNAVAILABLE" in result.stderr, describe(result)
        result = run(command + ["--tls-key", self.client_files["tls_key"]])
        assert result.returncode == 2 and "tlsKey: needs tlsCert" in result.stderr, \
            describe(result)

    # --- C++ --------------------------------------------------------------

    def cli_health(self) -> None:
        cli = self.args.rbplan
        result = run([cli, f"--server={self.tls}", f"--tls-ca={self.ca}", "health"], timeout=20)
        assert result.returncode == 0 and "SERVING" in result.stdout, describe(result)
        result = run([cli, f"--server={self.tls}", "--deadline=5s", "health"], timeout=20)
        assert result.returncode != 0 and "UNAVAILABLE" in result.stderr, describe(result)
        result = run([cli, f"--server={self.mtls}", f"--tls-ca={self.ca}",
                      f"--tls-cert={self.client_files['tls_cert']}",
                      f"--tls-key={self.client_files['tls_key']}", "health"], timeout=20)
        assert result.returncode == 0 and "SERVING" in result.stdout, describe(result)
        result = run([cli, f"--server={self.mtls}", f"--tls-ca={self.ca}", "--deadline=5s",
                      "health"], timeout=20)
        assert result.returncode != 0 and "UNAVAILABLE" in result.stderr, describe(result)

    def sim_episode(self) -> None:
        common = ["--episodes=1", "--iterations=300", "--particles=30", "--progress=false"]
        result = run([self.args.rbplan_sim, f"--server={self.tls}", f"--tls-ca={self.ca}",
                      *common], timeout=45)
        assert result.returncode == 0, describe(result)
        result = run([self.args.rbplan_sim, f"--server={self.mtls}", f"--tls-ca={self.ca}",
                      f"--tls-cert={self.client_files['tls_cert']}",
                      f"--tls-key={self.client_files['tls_key']}", *common], timeout=45)
        assert result.returncode == 0, describe(result)

    # --- TLS with a token: every client's example --------------------------

    def expect_served(self, what: str, result: subprocess.CompletedProcess,
                      marker: str = "") -> None:
        assert result.returncode == 0 and marker in result.stdout, f"{what}: {describe(result)}"
        print(f"  {what}: served", flush=True)

    def expect_unauthenticated(self, what: str, result: subprocess.CompletedProcess) -> None:
        assert result.returncode != 0 and "UNAUTHENTICATED" in result.stdout + result.stderr, \
            f"{what}: {describe(result)}"
        print(f"  {what}: UNAUTHENTICATED", flush=True)

    def without_token_env(self) -> Dict[str, str]:
        return {key: value for key, value in os.environ.items() if key != "RBPLAN_TOKEN"}

    def examples_with_token(self) -> None:
        plain = self.without_token_env()
        with_env = dict(plain, RBPLAN_TOKEN=TOKEN)
        tls = ["--tls-ca", self.ca]
        python = ["/usr/bin/python3", PYTHON_EXAMPLE, "--server", self.tokened, "--stubs",
                  self.args.stubs, *EXAMPLE_ARGS, *tls]
        self.expect_served("episode.py --token",
                           run(python + ["--token", TOKEN], env=plain), "outcome: ")
        self.expect_served("episode.py --stream, $RBPLAN_TOKEN",
                           run(python + ["--stream"], env=with_env), "outcome: ")
        self.expect_unauthenticated("episode.py without a token", run(python, env=plain))
        node = [self.args.node, NODE_EXAMPLE, "--server", self.tokened, *EXAMPLE_ARGS, *tls]
        self.expect_served("episode.js --token",
                           run(node + ["--token", TOKEN], env=plain), "outcome: ")
        self.expect_served("episode.js --stream, $RBPLAN_TOKEN",
                           run(node + ["--stream"], env=with_env), "outcome: ")
        self.expect_unauthenticated("episode.js without a token", run(node, env=plain))
        cli = [self.args.rbplan, f"--server={self.tokened}", f"--tls-ca={self.ca}"]
        self.expect_served("rbplan --token list",
                           run(cli + [f"--token={TOKEN}", "list"], timeout=20, env=plain))
        self.expect_served("rbplan list, $RBPLAN_TOKEN",
                           run(cli + ["list"], timeout=20, env=with_env))
        self.expect_unauthenticated("rbplan list without a token",
                                    run(cli + ["list"], timeout=20, env=plain))
        sim = [self.args.rbplan_sim, f"--server={self.tokened}", f"--tls-ca={self.ca}",
               "--episodes=1", "--iterations=300", "--particles=30", "--progress=false"]
        self.expect_served("rbplan-sim --token",
                           run(sim + [f"--token={TOKEN}"], timeout=45, env=plain))
        self.expect_unauthenticated("rbplan-sim without a token", run(sim, timeout=45, env=plain))
        load = [self.args.rbplan_load, f"--server={self.tokened}", f"--tls-ca={self.ca}",
                "--mode=plan", "--calls=5", "--particles=30", "--iterations=10",
                "--budget=50ms", "--max-time=30s"]
        served = run(load + [f"--token={TOKEN}"], timeout=45, env=plain)
        self.expect_served("rbplan-load --token", served, "[OK]")
        assert "UNAUTHENTICATED" not in served.stdout, describe(served)
        self.expect_unauthenticated("rbplan-load without a token",
                                    run(load, timeout=45, env=plain))


# Runs each case of $RBPLAN_TLS_CASES in turn with rbplan_client.js and prints
# one JSON line per case: {"ok": true} or {"ok": false, "code": ..., "message": ...}.
NODE_SCRIPT = r"""
'use strict';
const { RbplanClient, sessionConfig } = require(process.env.RBPLAN_NODE_CLIENT);
const OBSERVATION = %s;

async function runCase(c) {
  let client;
  try {
    client = new RbplanClient(c.address, { defaultTimeoutMs: 10000, ...c.options });
    const health = await client.checkHealth();
    if (health !== 'SERVING') throw new Error(`health ${health}`);
    const session = await client.createSession(sessionConfig({ particles: 30, seed: 3 }));
    const plan = await client.plan(session.name, { maxIterations: 20 });
    const update = await client.updateBelief(session.name, plan.action, OBSERVATION, session.step);
    if (Number(update.step) !== Number(session.step) + 1) throw new Error(`step ${update.step}`);
    await client.plan(session.name, { maxIterations: 20 });
    await client.deleteSession(session.name);
    return { ok: true };
  } catch (error) {
    return { ok: false, code: error.codeName || null, message: String(error.message) };
  } finally {
    if (client) client.close();
  }
}

(async () => {
  for (const c of JSON.parse(process.env.RBPLAN_TLS_CASES)) {
    console.log(JSON.stringify(await runCase(c)));
  }
})().catch((error) => { console.error(error); process.exitCode = 1; });
""" % json.dumps(OBSERVATION)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--server-binary", required=True)
    parser.add_argument("--stubs", required=True)
    parser.add_argument("--rbplan", required=True, help="the rbplan CLI")
    parser.add_argument("--rbplan-sim", required=True)
    parser.add_argument("--rbplan-load", required=True)
    parser.add_argument("--node", default="node")
    args = parser.parse_args()
    os.environ["RBPLAN_PYTHON_STUBS"] = args.stubs
    sys.path.insert(0, args.stubs)
    import rbplan_client as rb

    def on_signal(signum, _frame):
        raise SystemExit(f"tls_clients_test: got signal {signum}")
    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)

    began = time.monotonic()
    pki = Pki()
    servers: List[Server] = []
    try:
        pki.make_ca("ca")
        pki.make_ca("other-ca")
        pki.make_cert("server", "ca")
        pki.make_cert("client", "ca")
        pki.make_cert("stranger", "other-ca")
        # No drain on SIGTERM: no load balancer to move away, and 3 s saved per server.
        tls_flags = ["--metrics-port=-1", "--workers=2", "--drain-delay=0s",
                     f"--tls-cert={pki.path('server.pem')}",
                     f"--tls-key={pki.path('server.key')}"]
        # Both started before either is waited for: they start side by side.
        tls = Server(args.server_binary, tls_flags, 30.0)
        servers.append(tls)
        mtls = Server(args.server_binary, tls_flags + [f"--tls-client-ca={pki.path('ca.pem')}"],
                      30.0)
        servers.append(mtls)
        tokens = pki.path("tokens.json")
        with open(tokens, "w") as file:
            json.dump({"tokens": [{"sha256": hashlib.sha256(TOKEN.encode()).hexdigest(),
                                   "principal": "fleet-a"}]}, file)
        tokened = Server(args.server_binary, tls_flags + [f"--auth-tokens={tokens}"], 30.0)
        servers.append(tokened)
        tls.wait_listening()
        mtls.wait_listening()
        tokened.wait_listening()
        checks = Checks(rb, args, pki, tls, mtls, tokened)
        named: List[Tuple[str, Callable[[], None]]] = [
            ("python: TLS channel built with the client's channel options",
             checks.python_secure_channel_options),
            ("python: TLS served with tls_ca; plaintext and the wrong CA refused",
             checks.python_tls),
            ("python: mutual TLS served with the client certificate, refused without",
             checks.python_mtls),
            ("python: unusable TLS arguments are ValueErrors naming them",
             checks.python_argument_errors),
            ("python: episode.py --tls-ca/--tls-cert/--tls-key", checks.python_example),
            ("node: rbplan_client.js tlsCa/tlsCert/tlsKey over TLS and mutual TLS",
             checks.node_client),
            ("node: episode.js --tls-ca/--tls-cert/--tls-key", checks.node_example),
            ("c++: rbplan --tls-ca health", checks.cli_health),
            ("c++: rbplan-sim --tls-ca plays an episode", checks.sim_episode),
            ("every client's example over TLS with a token; refused without",
             checks.examples_with_token),
        ]
        code = run_named_checks(named)
    finally:
        for server in servers:
            server.stop()
        pki.remove()
    print(f"tls_clients_test: {time.monotonic() - began:.1f} s", flush=True)
    return code


if __name__ == "__main__":
    sys.exit(main())
