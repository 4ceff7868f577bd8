#!/usr/bin/python3
"""Several rbplan-server replicas behind HAProxy, sharing sessions in Redis.

    scripts/cluster.py --server-binary build/server/rbplan-server [--replicas 3]
                       [--port 50051] [--server-arg=--workers=1 ...]

Starts, as plain processes on loopback (the topology of
docker/compose.cluster.yaml and deploy/k8s, without containers):

- redis-server on a free port, append-only with an fsync per write, in a
  temporary folder;
- N rbplan-server replicas with --store=redis://127.0.0.1:PORT/0, each on a
  port of its own;
- HAProxy (docker/haproxy/rbplan.cfg) on --port, hashing on the
  x-rbplan-session header the clients send.

Prints "proxy on 127.0.0.1:PORT" once everything answers, then runs until
SIGINT or SIGTERM and stops it all. Point any client at the proxy:

    build/sim/rbplan-sim --server=127.0.0.1:50051 --episodes=5

The Cluster class is what the failover tests (tests/cluster) drive: kill and
restart a replica or Redis, read a replica's metrics. Every wait is bounded;
children get PR_SET_PDEATHSIG, so they die with this process.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from typing import List, Optional, Sequence

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "tests", "clients"))

from with_server import Server, die_with_parent  # noqa: E402  (the shared launcher)

HAPROXY_CONFIG = os.path.join(ROOT, "docker", "haproxy", "rbplan.cfg")


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_port(port: int, timeout: float, what: str,
                  process: Optional[subprocess.Popen] = None) -> None:
    """Returns once 127.0.0.1:port takes a connection (or `process` exits: an error)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process is not None and process.poll() is not None:
            raise RuntimeError(f"{what} exited with {process.returncode} before listening")
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                return
        except OSError:
            time.sleep(0.05)
    raise RuntimeError(f"{what} did not listen on port {port} within {timeout} s")


class Redis:
    """redis-server on loopback, keeping its data in `folder` across restarts."""

    def __init__(self, folder: str, binary: str = "redis-server", bind: Sequence[str] = ()):
        self.binary = shutil.which(binary) or binary
        self.folder = folder
        # Addresses besides 127.0.0.1 (e.g. a network namespace's peer).
        self.bind = ["127.0.0.1", *bind]
        self.port = free_port()
        self.process: Optional[subprocess.Popen] = None

    def start(self, timeout: float = 10.0) -> None:
        # Off loopback Redis' protected mode refuses a user without a
        # password: the extra addresses are the test's own namespaces.
        protected = ["--protected-mode", "no"] if len(self.bind) > 1 else []
        command = [self.binary, "--bind", *self.bind, *protected, "--port", str(self.port),
                   "--save", "", "--appendonly", "yes", "--appendfsync", "always",
                   "--dir", self.folder, "--logfile", os.path.join(self.folder, "redis.log")]
        self.process = subprocess.Popen(command, stdin=subprocess.DEVNULL,
                                        stdout=subprocess.DEVNULL, preexec_fn=die_with_parent)
        wait_for_port(self.port, timeout, "redis-server", self.process)

    def kill(self) -> None:
        """SIGKILL: what was acknowledged is in the append-only file."""
        if self.process is not None and self.process.poll() is None:
            self.process.kill()
            self.process.wait(timeout=10)

    def stop(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=10)


class Cluster:
    """Redis, `replicas` rbplan-server processes and HAProxy in front.

    On loopback by default. The partition tests (tests/cluster/partition_test.py)
    put replica i in a network namespace: it listens on replica_hosts[i], is
    started through replica_prefixes[i] (`ip netns exec NAME`), reaches Redis
    at store_urls[i], and Redis also binds redis_bind."""

    def __init__(self, server_binary: str, replicas: int = 3, proxy_port: int = 0,
                 server_args: Sequence[str] = (), haproxy: str = "haproxy",
                 redis_server: str = "redis-server", quiet: bool = True,
                 replica_hosts: Sequence[str] = (),
                 replica_prefixes: Sequence[Sequence[str]] = (),
                 store_urls: Sequence[str] = (), redis_bind: Sequence[str] = ()):
        if replicas < 1:
            raise ValueError("replicas: must be >= 1")
        self.folder = tempfile.mkdtemp(prefix="rbplan-cluster-")
        self.server_binary = server_binary
        self.server_args = list(server_args)
        self.haproxy = shutil.which(haproxy) or haproxy
        self.quiet = quiet
        self.redis = Redis(self.folder, redis_server, redis_bind)
        self.replica_hosts = list(replica_hosts) or ["127.0.0.1"] * replicas
        self.replica_prefixes = [list(p) for p in replica_prefixes] or [[]] * replicas
        self.store_urls = list(store_urls)
        self.replica_ports = [free_port() for _ in range(replicas)]
        self.metrics_ports = [free_port() for _ in range(replicas)]
        self.replicas: List[Optional[Server]] = [None] * replicas
        self.proxy_port = proxy_port or free_port()
        self.proxy: Optional[subprocess.Popen] = None

    @property
    def proxy_address(self) -> str:
        return f"127.0.0.1:{self.proxy_port}"

    def replica_address(self, index: int) -> str:
        return f"{self.replica_hosts[index]}:{self.replica_ports[index]}"

    def start(self) -> None:
        try:
            self.redis.start()
            for index in range(len(self.replicas)):
                self.start_replica(index)
            self._start_proxy()
        except BaseException:
            self.stop()
            raise

    def replica_flags(self, index: int) -> List[str]:
        return [f"--port={self.replica_ports[index]}",
                f"--metrics-port={self.metrics_ports[index]}",
                f"--store={self.store_url(index)}", *self.server_args]

    def store_url(self, index: int) -> str:
        if index < len(self.store_urls):
            return self.store_urls[index]
        return f"redis://127.0.0.1:{self.redis.port}/0"

    def start_replica(self, index: int) -> None:
        replica = Server(self.server_binary, self.replica_flags(index), 30.0,
                         host=self.replica_hosts[index], prefix=self.replica_prefixes[index])
        if self.quiet:
            # Its stdout still read (a full pipe would block it), not shown.
            replica._forward_stdout = lambda: [  # type: ignore[assignment]
                None for _ in iter(replica.process.stdout.readline, b"")]
        replica.wait_listening()
        self.replicas[index] = replica

    def kill_replica(self, index: int) -> None:
        """SIGKILL: no drain, nothing of it left but what is in Redis."""
        replica = self.replicas[index]
        if replica is not None and replica.process.poll() is None:
            replica.process.kill()
            replica.process.wait(timeout=10)
        self.replicas[index] = None

    def replica_metric(self, index: int, name: str) -> float:
        """The value of an unlabelled metric on one replica's /metrics."""
        url = f"http://{self.replica_hosts[index]}:{self.metrics_ports[index]}/metrics"
        with urllib.request.urlopen(url, timeout=5) as response:
            for line in response.read().decode().splitlines():
                if line.startswith(name + " ") or line.startswith(name + "{}"):
                    return float(line.split()[-1])
        raise KeyError(f"{name} not in {url}")

    def _start_proxy(self) -> None:
        servers = os.path.join(self.folder, "servers.cfg")
        with open(servers, "w") as out:
            out.write("backend replicas from rbplan\n")
            for index in range(len(self.replica_ports)):
                out.write(f"  server replica{index + 1} {self.replica_address(index)}\n")
        environment = dict(os.environ, RBPLAN_PROXY_BIND=self.proxy_address)
        check = subprocess.run([self.haproxy, "-c", "-q", "-f", HAPROXY_CONFIG, "-f", servers],
                               env=environment, capture_output=True, text=True, timeout=30)
        if check.returncode != 0:
            raise RuntimeError(f"haproxy -c: {check.stdout}{check.stderr}")
        # -db: stay in the foreground; -W: master-worker, so that SIGTERM
        # stops it cleanly.
        self.proxy = subprocess.Popen(
            [self.haproxy, "-db", "-W", "-f", HAPROXY_CONFIG, "-f", servers], env=environment,
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL if self.quiet else None,
            preexec_fn=die_with_parent)
        wait_for_port(self.proxy_port, 10.0, "haproxy", self.proxy)

    def stop(self) -> None:
        # Interrupted (a SIGTERM turned into SystemExit while it waits), it
        # still removes its folder; what is still running gets its
        # PR_SET_PDEATHSIG when this process ends.
        try:
            if self.proxy is not None and self.proxy.poll() is None:
                self.proxy.terminate()
                try:
                    self.proxy.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    self.proxy.kill()
            for index, replica in enumerate(self.replicas):
                if replica is not None:
                    replica.stop()
                    self.replicas[index] = None
            self.redis.stop()
        finally:
            shutil.rmtree(self.folder, ignore_errors=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--server-binary", default=os.path.join(ROOT, "build", "server",
                                                                "rbplan-server"))
    parser.add_argument("--replicas", type=int, default=3)
    parser.add_argument("--port", type=int, default=50051, help="the proxy's port")
    parser.add_argument("--server-arg", action="append", default=[],
                        help="a flag for every replica, e.g. --server-arg=--workers=1")
    args = parser.parse_args()

    stop = []

    def on_signal(_signum, _frame):
        stop.append(True)
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)

    cluster = Cluster(args.server_binary, args.replicas, args.port, args.server_arg,
                      quiet=False)
    cluster.start()
    try:
        for index in range(args.replicas):
            print(f"replica {index + 1} on {cluster.replica_address(index)}", flush=True)
        print(f"redis on 127.0.0.1:{cluster.redis.port}", flush=True)
        print(f"proxy on {cluster.proxy_address}", flush=True)
        while not stop:
            time.sleep(0.2)
    finally:
        cluster.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
