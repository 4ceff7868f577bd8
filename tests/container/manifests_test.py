#!/usr/bin/python3
"""Checks the deployment files against the real rbplan-server.

    /usr/bin/python3 tests/container/manifests_test.py SERVER CLI [--source-dir DIR]

SERVER is rbplan-server, CLI is rbplan (the command-line client), both from a
build tree. The files checked: docker/compose.cluster.yaml with
docker/haproxy/{rbplan,compose-servers}.cfg, and deploy/k8s/ (the files its
kustomization.yaml lists). Nothing is deployed and no container is started:

- every RBPLAN_* variable that reaches the server (the ConfigMap, the
  Deployment's container env, the compose replicas) names a flag that
  `SERVER --help` lists, the way docker/entrypoint.sh maps it
  (RBPLAN_MAX_SESSIONS -> --max_sessions), and its value parses as that
  flag's type (int, bool, duration, the store's forms);
- the real server, started through docker/entrypoint.sh with each of those
  environments (on a free loopback port, metrics off, the store in memory:
  nothing else is reached), accepts them, the entrypoint passes each one on,
  and the health service answers SERVING for every gRPC probe's service name
  (and NOT_FOUND for an unknown one); on SIGTERM the readiness service goes
  NOT_SERVING and the server exits 0 within the Pod's
  terminationGracePeriodSeconds / the replica's stop_grace_period;
- ports: container ports, probe ports, Service target ports, the ConfigMap's
  flags and compose's replica ports agree, and the replicas are those of
  compose-servers.cfg;
- terminationGracePeriodSeconds and stop_grace_period are at least
  drain_delay + shutdown_grace + 1 s (the ConfigMap's values, else the
  flags' defaults); PDB minAvailable < replicas; several replicas use a
  shared (Redis) store;
- the HAProxy files pass `haproxy -c` with compose's RBPLAN_PROXY_BIND.

Prints one line per check and closes with "manifests: N passed, N failed";
exits 1 if any failed. Needs PyYAML (Debian's python3-yaml) and haproxy;
kubectl, when present, also renders the kustomization.
"""

import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

try:
    import yaml
except ImportError:  # pragma: no cover - reported, not hidden
    print("manifests_test: needs PyYAML (apt-get install python3-yaml; scripts/install-deps.sh)",
          file=sys.stderr)
    sys.exit(1)

# The entrypoint's and the health check's own settings, never flags
# (docker/entrypoint.sh).
NOT_FLAGS = ("RBPLAN_ENTRYPOINT_", "RBPLAN_HEALTH_", "RBPLAN_TOKEN")
# Flags the test itself sets on the command line when it starts the server
# (the entrypoint lets a flag given there win over its variable).
OVERRIDES = ["--host=127.0.0.1", "--port=0", "--metrics_port=-1", "--store=memory"]
# docker/entrypoint.sh writes the server's address there; the image's
# rbplan-healthcheck reads it.
ADDR_FILE_DIR = "/tmp"

passed = 0
failed = 0


def check(ok, what, detail=""):
    global passed, failed
    if ok:
        passed += 1
        print(f"  ok   {what}")
    else:
        failed += 1
        print(f"  FAIL {what}" + (f": {detail}" if detail else ""))
    return ok


def section(title):
    print(f"== {title}")


# --- the server's flags --------------------------------------------------

DURATION = re.compile(r"^[-+]?(?:0|inf|(?:(?:\d+(?:\.\d*)?|\.\d+)(?:ns|us|µs|ms|s|m|h))+)$")
DURATION_PART = re.compile(r"(\d+(?:\.\d*)?|\.\d+)(ns|us|µs|ms|s|m|h)")
UNIT_SECONDS = {"ns": 1e-9, "us": 1e-6, "µs": 1e-6, "ms": 1e-3, "s": 1.0, "m": 60.0, "h": 3600.0}
BOOLS = {"true", "false", "t", "f", "yes", "no", "y", "n", "1", "0"}


def duration_seconds(text):
    """An absl duration ("3s", "1m30s", "0", "inf") in seconds."""
    text = text.strip()
    if not DURATION.match(text):
        raise ValueError(f"not a duration: {text!r}")
    sign = -1.0 if text.startswith("-") else 1.0
    body = text.lstrip("+-")
    if body == "inf":
        return sign * float("inf")
    if body == "0":
        return 0.0
    return sign * sum(float(n) * UNIT_SECONDS[u] for n, u in DURATION_PART.findall(body))


def flag_type(default):
    """The flag's type, from how --help prints its default."""
    if default.startswith('"'):
        return "string"
    if default in ("true", "false"):
        return "bool"
    if re.fullmatch(r"-?\d+", default):
        return "int"
    if DURATION.match(default):
        return "duration"
    return "unknown"


def server_flags(server):
    """{flag: (type, default)} from `rbplan-server --help`."""
    out = subprocess.run([server, "--help"], capture_output=True, text=True, timeout=20)
    text = out.stdout + out.stderr
    flags = {}
    for name, default in re.findall(r"--(\w+) \(.*?\);\s+default: (.*?);", text, re.S):
        flags[name] = (flag_type(default), default.strip('"'))
    return flags


REDIS_STORE = re.compile(r"^redis://(\[[^\]]+\]|[^:/\[\]]+)(?::(\d+))?(?:/(\d+))?$")


def value_problem(flag, kind, value):
    """Why VALUE does not parse as a KIND flag, or None."""
    if kind == "int":
        return None if re.fullmatch(r"[-+]?\d+", value) else "not an integer"
    if kind == "bool":
        return None if value.lower() in BOOLS else "not a boolean"
    if kind == "duration":
        return None if DURATION.match(value) else "not a duration (e.g. 3s, 100ms, 1m)"
    if flag == "store":
        if value == "memory" or (value.startswith("sqlite:") and len(value) > 7):
            return None
        match = REDIS_STORE.match(value)
        if not match:
            return "not memory, sqlite:PATH or redis://HOST:PORT[/DB]"
        if match.group(2) and not 1 <= int(match.group(2)) <= 65535:
            return "Redis port out of range"
        return None
    return None


def check_environment(where, env, flags):
    """Every RBPLAN_* of ENV names a flag and parses as its type."""
    for name, value in sorted(env.items()):
        if not name.startswith("RBPLAN_") or name.startswith(NOT_FLAGS):
            continue
        flag = name[len("RBPLAN_"):].lower()
        if not check(flag in flags, f"{where}: {name} names --{flag}",
                     "rbplan-server --help lists no such flag"):
            continue
        kind = flags[flag][0]
        problem = value_problem(flag, kind, str(value))
        check(problem is None, f"{where}: {name}={value} parses as --{flag}'s {kind}", problem)


def setting(env, flags, flag):
    """The value the server gets for FLAG: ENV's variable, else the default."""
    return str(env.get("RBPLAN_" + flag.upper(), flags[flag][1]))


def longest_shutdown(env, flags):
    """drain_delay + shutdown_grace + 1 s, or None if one is no duration
    (reported by check_environment)."""
    try:
        return (duration_seconds(setting(env, flags, "drain_delay")) +
                duration_seconds(setting(env, flags, "shutdown_grace")) + 1.0)
    except ValueError:
        return None


# --- running the real server through the entrypoint ------------------------


class Server:
    """rbplan-server started by docker/entrypoint.sh with a given environment."""

    def __init__(self, label, env, server, entrypoint, workdir):
        self.label = label
        self.addr = None
        self.command_line = ""
        bin_dir = workdir / "bin"
        bin_dir.mkdir(exist_ok=True)
        link = bin_dir / "rbplan-server"
        if not link.exists():
            link.symlink_to(os.path.abspath(server))
        safe = re.sub(r"\W", "_", label)
        self.stdout_path = workdir / f"{safe}.out"
        self.stderr_path = workdir / f"{safe}.err"
        # Only the environment under test (plus what a shell needs): nothing
        # of the caller's RBPLAN_* leaks in.
        full_env = {"PATH": f"{bin_dir}:/usr/bin:/bin", "HOME": str(workdir), "LC_ALL": "C"}
        full_env.update({k: str(v) for k, v in env.items()})
        full_env["RBPLAN_ENTRYPOINT_DEBUG"] = "1"
        full_env["RBPLAN_HEALTH_ADDR_FILE"] = str(workdir / f"{safe}.addr")
        self.process = subprocess.Popen(
            ["/bin/sh", str(entrypoint)] + OVERRIDES,
            env=full_env, stdin=subprocess.DEVNULL,
            stdout=open(self.stdout_path, "w"), stderr=open(self.stderr_path, "w"))

    def wait_listening(self, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            text = self.stdout_path.read_text()
            match = re.search(r"^listening on (\S+)$", text, re.M)
            if match:
                self.addr = match.group(1)
                break
            if self.process.poll() is not None:
                break
            time.sleep(0.05)
        match = re.search(r"^rbplan-entrypoint: exec (.*)$", self.stderr_path.read_text(), re.M)
        self.command_line = match.group(1) if match else ""
        return self.addr is not None

    def stderr(self):
        lines = [line for line in self.stderr_path.read_text().splitlines()
                 if line and not line.startswith("rbplan-entrypoint: exec ")]
        return " | ".join(lines)[-600:]

    def stop(self):
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()


def health(cli, addr, service):
    """What `rbplan health SERVICE` prints (SERVING, NOT_SERVING), or the error."""
    args = [cli, f"--server={addr}", "--deadline=5s", "--output=text", "health"]
    if service:
        args.append(service)
    out = subprocess.run(args, capture_output=True, text=True, timeout=15)
    if out.returncode != 0:
        return "error: " + (out.stderr.strip() or f"exit {out.returncode}")
    return out.stdout.strip()


def exercise_servers(configs, flags, server, cli, entrypoint, workdir):
    """CONFIGS: [(label, env, probe services, stop budget seconds)]."""
    servers = []
    for label, env, _, _ in configs:
        servers.append(Server(label, env, server, entrypoint, workdir))
    try:
        live = []
        for srv, (label, env, services, budget) in zip(servers, configs):
            if not check(srv.wait_listening(15), f"{label}: the server starts with this environment",
                         srv.stderr()):
                continue
            passed_on = set(srv.command_line.split())
            missing = [f"--{name[len('RBPLAN_'):].lower()}={value}" for name, value in env.items()
                       if name.startswith("RBPLAN_") and not name.startswith(NOT_FLAGS)
                       and f"--{name[len('RBPLAN_'):].lower()}" not in
                       {o.split("=")[0] for o in OVERRIDES}
                       and f"--{name[len('RBPLAN_'):].lower()}={value}" not in passed_on]
            check(not missing, f"{label}: the entrypoint passes every variable on as a flag",
                  f"missing {missing} in: {srv.command_line}")
            for service in services:
                status = health(cli, srv.addr, service)
                check(status == "SERVING",
                      f"{label}: health {service or '(server)'!s} answers SERVING", status)
            status = health(cli, srv.addr, "rbplan.v1.NoSuchService")
            check(status.startswith("error:") and "NOT_FOUND" in status,
                  f"{label}: health of an unknown service is NOT_FOUND (the check can fail)",
                  status)
            live.append((srv, services, budget))
        # Stop them together: the drain delay runs in parallel.
        started = time.monotonic()
        for srv, _, _ in live:
            srv.process.send_signal(signal.SIGTERM)
        time.sleep(0.3)
        for srv, services, _ in live:
            readiness = [s for s in services if s] or [""]
            status = health(cli, srv.addr, readiness[0])
            check(status == "NOT_SERVING",
                  f"{srv.label}: after SIGTERM health {readiness[0] or '(server)'} is NOT_SERVING "
                  "(the readiness probe fails while it drains)", status)
        for srv, _, budget in live:
            try:
                code = srv.process.wait(timeout=max(0.0, budget - (time.monotonic() - started)))
                took = time.monotonic() - started
                check(code == 0, f"{srv.label}: exits 0 {took:.1f} s after SIGTERM "
                      f"(budget {budget:g} s)", f"exit {code}; {srv.stderr()}")
            except subprocess.TimeoutExpired:
                check(False, f"{srv.label}: exits within {budget:g} s of SIGTERM", "still running")
    finally:
        for srv in servers:
            srv.stop()


# --- files ---------------------------------------------------------------


def load_k8s(k8s_dir):
    kustomization = yaml.safe_load((k8s_dir / "kustomization.yaml").read_text())
    resources = kustomization.get("resources", [])
    listed = set(resources)
    on_disk = {p.name for p in k8s_dir.glob("*.yaml")} - {"kustomization.yaml"}
    check(on_disk <= listed, "deploy/k8s: kustomization.yaml lists every manifest",
          f"not listed: {sorted(on_disk - listed)}")
    objects = []
    for name in resources:
        path = k8s_dir / name
        if not check(path.is_file(), f"deploy/k8s: {name} exists"):
            continue
        for doc in yaml.safe_load_all(path.read_text()):
            if doc:
                objects.append(doc)
    return objects


def by_kind(objects, kind):
    return [o for o in objects if o.get("kind") == kind]


def matches(selector, labels):
    return bool(selector) and all(labels.get(k) == v for k, v in selector.items())


def resolve_port(target, ports):
    """A Service's targetPort (a name or a number) -> the containerPort."""
    for port in ports:
        if target == port.get("name") or target == port.get("containerPort"):
            return port.get("containerPort")
    return None


def memory_mib(quantity):
    units = {"Ki": 1 / 1024, "Mi": 1, "Gi": 1024, "Ti": 1024 * 1024,
             "k": 1e3 / 2**20, "M": 1e6 / 2**20, "G": 1e9 / 2**20}
    match = re.fullmatch(r"(\d+(?:\.\d+)?)([KMGT]i|[kMG])?", str(quantity))
    if not match:
        return None
    return float(match.group(1)) * (units[match.group(2)] if match.group(2) else 1 / 2**20)


def cpu_cores(quantity):
    text = str(quantity)
    return float(text[:-1]) / 1000 if text.endswith("m") else float(text)


def check_k8s(objects, flags, source):
    section("deploy/k8s")
    configmaps = {o["metadata"]["name"]: o for o in by_kind(objects, "ConfigMap")}
    deployments = by_kind(objects, "Deployment")
    services = by_kind(objects, "Service")
    pdbs = by_kind(objects, "PodDisruptionBudget")
    for kind, found in (("ConfigMap", configmaps), ("Deployment", deployments),
                        ("Service", services), ("PodDisruptionBudget", pdbs)):
        check(bool(found), f"a {kind}")
    if not deployments:
        return None
    deployment = deployments[0]
    spec = deployment["spec"]
    pod = spec["template"]["spec"]
    pod_labels = spec["template"]["metadata"].get("labels", {})
    check(matches(spec["selector"].get("matchLabels"), pod_labels),
          "Deployment: its selector matches its pod labels")
    containers = [c for c in pod["containers"] if c.get("image", "").startswith("rbplan")]
    if not check(len(containers) == 1, "Deployment: one rbplan container"):
        return None
    container = containers[0]

    # The environment the server gets: envFrom ConfigMaps, then env.
    env = {}
    for source_ref in container.get("envFrom", []):
        name = source_ref.get("configMapRef", {}).get("name")
        if check(name in configmaps, f"Deployment: envFrom names the ConfigMap {name}"):
            env.update({k: str(v) for k, v in configmaps[name].get("data", {}).items()})
    for item in container.get("env", []):
        if "value" in item:
            env[item["name"]] = str(item["value"])
        else:
            check(not item["name"].startswith("RBPLAN_"),
                  f"Deployment: {item['name']} has a literal value the test can check")
    check(any(k.startswith("RBPLAN_") for k in env), "Deployment: the server gets RBPLAN_* settings")
    check_environment("k8s", env, flags)

    replicas = spec.get("replicas", 1)
    store = setting(env, flags, "store")
    check(replicas == 1 or store.startswith("redis://"),
          f"k8s: {replicas} replicas share a store ({store})",
          "several replicas need --store=redis://...")
    host = setting(env, flags, "host") if "RBPLAN_HOST" in env else "0.0.0.0"  # the image's
    check(host not in ("127.0.0.1", "localhost", "::1", "[::1]"),
          f"k8s: the server listens on {host}, reachable by the kubelet's probes and the Services")

    # Ports. The image sets RBPLAN_PORT=50051 (docker/Dockerfile); the metrics
    # port is the flag's default unless set.
    grpc_port = int(env.get("RBPLAN_PORT", "50051"))
    metrics_port = int(setting(env, flags, "metrics_port"))
    ports = container.get("ports", [])
    named = {p.get("name"): p.get("containerPort") for p in ports}
    check(named.get("grpc") == grpc_port, f"Deployment: containerPort grpc is --port {grpc_port}",
          f"grpc: {named.get('grpc')}")
    check(named.get("metrics") == metrics_port,
          f"Deployment: containerPort metrics is --metrics_port {metrics_port}",
          f"metrics: {named.get('metrics')}")
    annotations = spec["template"]["metadata"].get("annotations", {})
    if "prometheus.io/port" in annotations:
        check(int(annotations["prometheus.io/port"]) == metrics_port,
              "Deployment: the prometheus.io/port annotation is the metrics port")

    probe_services = []
    for kind in ("readinessProbe", "livenessProbe"):
        probe = container.get(kind)
        if not check(bool(probe and "grpc" in probe), f"Deployment: a gRPC {kind}"):
            continue
        grpc = probe["grpc"]
        check(grpc.get("port") == grpc_port, f"Deployment: {kind} asks port {grpc_port}",
              f"port {grpc.get('port')}")
        probe_services.append(grpc.get("service", ""))
    if len(probe_services) == 2:
        check(probe_services[1] == "", "Deployment: liveness asks for the server as a whole (\"\")")

    # Shutdown.
    needed = longest_shutdown(env, flags)
    grace = pod.get("terminationGracePeriodSeconds", 30)
    check(needed is not None and grace >= needed,
          f"Deployment: terminationGracePeriodSeconds {grace} >= drain_delay + shutdown_grace + 1 s "
          f"= {needed if needed is None else format(needed, 'g')} s")
    check(not container.get("lifecycle", {}).get("preStop"),
          "Deployment: no preStop hook (the server's --drain_delay does the draining)")

    # Security: the image's user, read-only root, /tmp writable.
    user = re.search(r"^USER (\d+):(\d+)", (source / "docker/Dockerfile").read_text(), re.M)
    security = {**pod.get("securityContext", {}), **container.get("securityContext", {})}
    if check(user is not None, "docker/Dockerfile: a numeric USER"):
        check(security.get("runAsUser") == int(user.group(1)) and
              security.get("runAsGroup") == int(user.group(2)),
              f"Deployment: runs as the image's user {user.group(1)}:{user.group(2)}",
              f"{security.get('runAsUser')}:{security.get('runAsGroup')}")
    check(security.get("runAsNonRoot") is True, "Deployment: runAsNonRoot")
    check(container.get("securityContext", {}).get("readOnlyRootFilesystem") is True,
          "Deployment: readOnlyRootFilesystem")
    volumes = {v["name"]: v for v in pod.get("volumes", [])}
    tmp = [m for m in container.get("volumeMounts", []) if m.get("mountPath") == ADDR_FILE_DIR]
    check(bool(tmp) and "emptyDir" in volumes.get(tmp[0]["name"], {}),
          "Deployment: an emptyDir on /tmp (the entrypoint writes its address file there)")
    check(pod.get("enableServiceLinks") is False,
          "Deployment: enableServiceLinks false (a Service named rbplan-* would inject "
          "RBPLAN_*_SERVICE_HOST, which the entrypoint would pass on as an unknown flag)")

    # Resources against the server's own limits.
    resources = container.get("resources", {})
    limit = memory_mib(resources.get("limits", {}).get("memory", ""))
    budget = float(setting(env, flags, "session_memory_budget_mib"))
    if check(limit is not None, "Deployment: a memory limit"):
        check(budget < limit, f"k8s: --session_memory_budget_mib {budget:g} < the memory limit "
              f"{limit:g} MiB (sessions are refused before the pod is OOM-killed)")
    cpu = resources.get("limits", {}).get("cpu") or resources.get("requests", {}).get("cpu")
    if cpu is not None:
        workers = int(setting(env, flags, "workers"))
        check(0 < workers <= max(1, round(cpu_cores(cpu) + 0.499)),
              f"k8s: --workers {workers} fits the pod's {cpu} CPUs "
              "(0 would mean one per core of the node)")

    # Services.
    for service in services:
        name = service["metadata"]["name"]
        sspec = service["spec"]
        check(matches(sspec.get("selector"), pod_labels), f"Service {name}: selects the pods")
        for port in sspec.get("ports", []):
            target = resolve_port(port.get("targetPort", port.get("port")), ports)
            check(target is not None, f"Service {name}: port {port.get('name')} targets "
                  f"a container port ({port.get('targetPort')} -> {target})")
            if port.get("name") == "grpc":
                check(port.get("port") == grpc_port and target == grpc_port,
                      f"Service {name}: grpc is port {grpc_port}")
            if port.get("name") == "metrics":
                check(target == metrics_port, f"Service {name}: metrics reaches {metrics_port}")
    kinds = {(s["spec"].get("type", "ClusterIP"), s["spec"].get("clusterIP") == "None")
             for s in services}
    check(("ClusterIP", False) in kinds, "a ClusterIP Service")
    check(("ClusterIP", True) in kinds, "a headless Service (clusterIP: None)")

    for pdb in pdbs:
        pspec = pdb["spec"]
        check(matches(pspec.get("selector", {}).get("matchLabels"), pod_labels),
              f"PodDisruptionBudget {pdb['metadata']['name']}: selects the pods")
        minimum = pspec.get("minAvailable")
        if isinstance(minimum, str) and minimum.endswith("%"):
            minimum = -(-replicas * int(minimum[:-1]) // 100)
        check(isinstance(minimum, int) and minimum < replicas,
              f"PodDisruptionBudget: minAvailable {pspec.get('minAvailable')} < replicas {replicas}")

    grace_budget = float(grace)
    return ("k8s ConfigMap", env, probe_services, grace_budget)


def compose_env(service):
    env = service.get("environment", {}) or {}
    if isinstance(env, list):
        env = dict(item.split("=", 1) for item in env)
    return {k: "" if v is None else str(v) for k, v in env.items()}


def runs_server(service):
    """A service that runs rbplan-server: the rbplan image with its entrypoint."""
    if not str(service.get("image", "")).startswith("rbplan:"):
        return False
    if "entrypoint" in service:
        return False
    command = service.get("command") or []
    if isinstance(command, str):
        command = command.split()
    return not command or str(command[0]).startswith("-")


def haproxy_servers(path):
    """[(name, host, port)] of the `server` lines of an HAProxy file."""
    found = []
    for line in path.read_text().splitlines():
        match = re.match(r"\s*server\s+(\S+)\s+(\S+):(\d+)", line)
        if match:
            found.append((match.group(1), match.group(2), int(match.group(3))))
    return found


def check_compose(path, flags, source):
    section(str(path.relative_to(source)))
    compose = yaml.safe_load(path.read_text())
    services = compose.get("services", {})
    replicas = {name: s for name, s in services.items() if runs_server(s)}
    check(len(replicas) >= 2, f"compose: several rbplan-server replicas ({sorted(replicas)})")
    configs = []
    grpc_ports = {}
    all_ports = []
    redis = services.get("redis", {})
    redis_command = [str(c) for c in redis.get("command", [])]

    def option(command, name):
        return command[command.index(name) + 1] if name in command[:-1] else None

    check(option(redis_command, "--appendonly") == "yes" and
          option(redis_command, "--appendfsync") == "always",
          "compose: Redis with --appendonly yes --appendfsync always")
    data = [v for v in redis.get("volumes", []) if str(v).split(":")[0] in
            (compose.get("volumes") or {})]
    check(bool(data), "compose: Redis keeps its data in a named volume")
    redis_port = int(option(redis_command, "--port") or 6379)

    for name, service in sorted(replicas.items()):
        env = compose_env(service)
        check_environment(f"compose {name}", env, flags)
        check(service.get("network_mode") == "host", f"compose {name}: host networking")
        host = setting(env, flags, "host") if "RBPLAN_HOST" in env else "0.0.0.0"
        port = int(env.get("RBPLAN_PORT", "50051"))
        metrics = int(setting(env, flags, "metrics_port"))
        grpc_ports[name] = (host, port)
        all_ports += [port, metrics]
        store = setting(env, flags, "store")
        match = REDIS_STORE.match(store)
        check(bool(match) and match.group(1) == "127.0.0.1" and
              int(match.group(2) or 6379) == redis_port,
              f"compose {name}: the store is the redis service ({store})")
        check(env.get("RBPLAN_HEALTH_ADDR") == f"{host}:{port}",
              f"compose {name}: RBPLAN_HEALTH_ADDR is its own {host}:{port}",
              str(env.get("RBPLAN_HEALTH_ADDR")))
        test = (service.get("healthcheck") or {}).get("test", [])
        check("rbplan-healthcheck" in " ".join(map(str, test)),
              f"compose {name}: health check by rbplan-healthcheck")
        try:
            stop = duration_seconds(str(service.get("stop_grace_period", "10s")))
        except ValueError:
            stop = 0.0
        needed = longest_shutdown(env, flags)
        check(needed is not None and stop >= needed,
              f"compose {name}: stop_grace_period {stop:g} s >= drain_delay + shutdown_grace + 1 s "
              f"= {needed if needed is None else format(needed, 'g')} s")
        configs.append((f"compose {name}", env, ["", "rbplan.v1.PlanningService"], stop))
    check(len(all_ports) == len(set(all_ports)), "compose: every replica has ports of its own",
          str(all_ports))

    # HAProxy: its files, mounted read-only, and its replicas.
    proxies = {n: s for n, s in services.items()
               if "haproxy" in " ".join(map(str, s.get("command", [])))}
    if not check(len(proxies) == 1, "compose: one HAProxy service"):
        return configs
    proxy = next(iter(proxies.values()))
    bind = compose_env(proxy).get("RBPLAN_PROXY_BIND", "")
    check(bool(bind), f"compose: HAProxy has RBPLAN_PROXY_BIND ({bind})")
    mounts = {}
    for volume in proxy.get("volumes", []):
        parts = str(volume).split(":")
        check(len(parts) == 3 and "ro" in parts[2].split(","),
              f"compose: {parts[0]} is mounted read-only")
        mounts[parts[1]] = (path.parent / parts[0]).resolve()
    command = [str(c) for c in proxy.get("command", [])]
    files = [command[i + 1] for i, c in enumerate(command[:-1]) if c == "-f"]
    local = [mounts.get(f) for f in files]
    check(len(files) == 2 and all(p is not None and p.is_file() for p in local),
          f"compose: HAProxy loads the two mounted files ({files})")
    if len(files) == 2 and all(local):
        check(local[0].name == "rbplan.cfg", "compose: rbplan.cfg comes first (the defaults)")
        haproxy = shutil.which("haproxy")
        if check(haproxy is not None, "haproxy is installed (scripts/install-deps.sh)"):
            out = subprocess.run([haproxy, "-c"] + sum((["-f", str(p)] for p in local), []),
                                 capture_output=True, text=True, timeout=20,
                                 env={**os.environ, "RBPLAN_PROXY_BIND": bind})
            alerts = [line for line in (out.stdout + out.stderr).splitlines() if "ALERT" in line]
            check(out.returncode == 0, f"haproxy -c accepts {' + '.join(p.name for p in local)} "
                  f"with RBPLAN_PROXY_BIND={bind}", " | ".join(alerts)[-500:])
        listed = haproxy_servers(local[1])
        check(sorted((h, p) for _, h, p in listed) == sorted(grpc_ports.values()),
              f"compose: the replicas' ports are those of {local[1].name}",
              f"cfg {sorted((h, p) for _, h, p in listed)} vs compose {sorted(grpc_ports.values())}")
        check(bind.rsplit(":", 1)[-1] not in {str(p) for p in all_ports},
              "compose: HAProxy's port is none of the replicas'")
    sim = services.get("sim")
    if check(sim is not None, "compose: the sim client"):
        check(compose_env(sim).get("RBPLAN_SERVER") == bind,
              f"compose sim: plays against the proxy ({bind})")
    return configs


def check_kustomize(k8s_dir, objects):
    kubectl = shutil.which("kubectl")
    if kubectl is None:
        print("  skip kubectl kustomize (no kubectl)")
        return
    try:
        out = subprocess.run([kubectl, "kustomize", str(k8s_dir)], capture_output=True, text=True,
                             timeout=20)
    except subprocess.TimeoutExpired:
        print("  skip kubectl kustomize (timed out)")
        return
    if check(out.returncode == 0, "kubectl kustomize renders deploy/k8s", out.stderr.strip()):
        rendered = [d for d in yaml.safe_load_all(out.stdout) if d]
        check(len(rendered) == len(objects),
              f"kubectl kustomize: {len(rendered)} objects, as the files hold")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("server", help="rbplan-server binary")
    parser.add_argument("cli", help="rbplan (CLI) binary")
    parser.add_argument("--source-dir", type=Path, default=Path(__file__).resolve().parents[2],
                        help="the repository root (default: two levels above this file)")
    args = parser.parse_args()
    source = args.source_dir.resolve()
    started = time.monotonic()

    section("rbplan-server --help")
    flags = server_flags(args.server)
    check(len(flags) >= 20 and {"port", "drain_delay", "shutdown_grace", "store"} <= set(flags),
          f"--help lists the server's flags ({len(flags)})")
    unknown = sorted(f for f, (kind, _) in flags.items() if kind == "unknown")
    check(not unknown, "every flag's type is known from its default", str(unknown))

    k8s_dir = source / "deploy/k8s"
    objects = load_k8s(k8s_dir)
    configs = []
    k8s_config = check_k8s(objects, flags, source)
    if k8s_config:
        configs.append(k8s_config)
    check_kustomize(k8s_dir, objects)
    configs += check_compose(source / "docker/compose.cluster.yaml", flags, source)
    # A client's bearer token in the server's environment (one shell for
    # both) is no server flag: the server must start all the same.
    configs.append(("entrypoint with the clients' RBPLAN_TOKEN set",
                    {"RBPLAN_TOKEN": "a-client-token", "RBPLAN_WORKERS": "1"}, [""], 10.0))

    section("the real server, through docker/entrypoint.sh")
    with tempfile.TemporaryDirectory(prefix="rbplan-manifests-") as tmp:
        exercise_servers(configs, flags, args.server, args.cli, source / "docker/entrypoint.sh",
                         Path(tmp))

    print(f"({time.monotonic() - started:.1f} s)")
    print(f"manifests: {passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
