#!/usr/bin/python3
"""Several rbplan-server replicas behind HAProxy, sharing sessions in Redis.

    scripts/cluster.py --server-binary build/server/rbplan-server [--replicas 3]
                       [--port 50051] [--server-arg=--workers=1 ...]

Starts, as plain processes on loopback (the topology of
docker/compose.cluster.yaml and deploy/k8s, without containers):

- redis-server on a free port, append-only with an fsync per write, in a
  temporary folder (with --sentinels=N: a master, one replica of it and N
  redis-sentinel processes, each Redis append-only with an fsync per write);
- N rbplan-server replicas with --store=redis://127.0.0.1:PORT/0 (or
  redis-sentinel://...), each on a port of its own;
- HAProxy (docker/haproxy/rbplan.cfg) on --port, hashing on the
  x-rbplan-session header the clients send.

Prints "proxy on 127.0.0.1:PORT" once everything answers, then runs until
SIGINT or SIGTERM and stops it all. Point any client at the proxy:

    build/sim/rbplan-sim --server=127.0.0.1:50051 --episodes=5

The Cluster class is what the failover tests (tests/cluster) and the chaos
run (scripts/chaos.py) drive: kill and restart a replica, Redis or HAProxy,
fail the Redis master over, read a replica's metrics. Every wait is bounded;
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
from typing import Dict, List, Optional, Sequence, Union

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


def _kill_process(process: Optional[subprocess.Popen]) -> None:
    """SIGKILL, and reaped: nothing of it runs once this returns."""
    if process is not None and process.poll() is None:
        process.kill()
        process.wait(timeout=10)


def _stop_process(process: Optional[subprocess.Popen], grace: float = 10.0) -> None:
    """SIGTERM, and SIGKILL if it has not exited within `grace` seconds."""
    if process is None or process.poll() is not None:
        return
    process.terminate()
    try:
        process.wait(timeout=grace)
    except subprocess.TimeoutExpired:
        _kill_process(process)


class Redis:
    """redis-server on loopback, keeping its data in `folder` across restarts.

    `replicaof`: the port of a master on 127.0.0.1 this one replicates
    (start() can name another, after a failover)."""

    def __init__(self, folder: str, binary: str = "redis-server", bind: Sequence[str] = (),
                 replicaof: Optional[int] = None):
        self.binary = shutil.which(binary) or binary
        self.folder = folder
        # Addresses besides 127.0.0.1 (e.g. a network namespace's peer).
        self.bind = ["127.0.0.1", *bind]
        self.port = free_port()
        self.replicaof = replicaof
        self.process: Optional[subprocess.Popen] = None

    @property
    def url(self) -> str:
        """The --store URL of this server."""
        return f"redis://127.0.0.1:{self.port}/0"

    def start(self, timeout: float = 10.0, replicaof: Optional[int] = None) -> None:
        if replicaof is not None:
            self.replicaof = replicaof
        # Off loopback Redis' protected mode refuses a user without a
        # password: the extra addresses are the test's own namespaces.
        protected = ["--protected-mode", "no"] if len(self.bind) > 1 else []
        replica = ["--replicaof", "127.0.0.1", str(self.replicaof)] if self.replicaof else []
        # A replica that (re)joins is sent the data at once, not after the
        # 5 s Redis waits by default for others to share the transfer: with
        # one replica and writes that wait for it, that wait would be 5 s
        # more of refused writes after every failover.
        command = [self.binary, "--bind", *self.bind, *protected, "--port", str(self.port),
                   "--save", "", "--appendonly", "yes", "--appendfsync", "always",
                   "--repl-diskless-sync-delay", "0", *replica,
                   "--dir", self.folder, "--logfile", os.path.join(self.folder, "redis.log")]
        self.process = subprocess.Popen(command, stdin=subprocess.DEVNULL,
                                        stdout=subprocess.DEVNULL, preexec_fn=die_with_parent)
        wait_for_port(self.port, timeout, "redis-server", self.process)

    def command(self, *args: str, timeout: float = 5.0) -> str:
        """One command through redis-cli; its reply as text (an error: RuntimeError)."""
        return redis_cli(self.port, *args, timeout=timeout)

    def kill(self) -> None:
        """SIGKILL: what was acknowledged is in the append-only file."""
        _kill_process(self.process)

    def stop(self) -> None:
        _stop_process(self.process)


def redis_cli(port: int, *args: str, timeout: float = 5.0) -> str:
    result = subprocess.run(["redis-cli", "-h", "127.0.0.1", "-p", str(port), *args],
                            capture_output=True, text=True, timeout=timeout)
    if result.returncode != 0 or result.stdout.startswith(("ERR", "Could not connect")):
        raise RuntimeError(f"redis-cli -p {port} {' '.join(args)}: "
                           f"{result.stdout.strip()}{result.stderr.strip()}")
    return result.stdout


class Sentinel:
    """redis-sentinel (redis-server --sentinel) on loopback watching `master`.

    Its configuration file is written once and kept across restarts: a
    Sentinel rewrites it with what it learns (the replicas, the other
    Sentinels, failovers), and a restarted one must not forget that."""

    def __init__(self, folder: str, master_port: int, master_name: str = "mymaster",
                 quorum: int = 1, down_after_ms: int = 1000, failover_timeout_ms: int = 4000,
                 binary: str = "redis-server"):
        self.binary = shutil.which(binary) or binary
        self.folder = folder
        self.port = free_port()
        self.master_name = master_name
        self.config = os.path.join(folder, "sentinel.conf")
        os.makedirs(folder, exist_ok=True)
        with open(self.config, "w") as out:
            out.write(f"port {self.port}\nbind 127.0.0.1\ndir {folder}\n"
                      f"sentinel monitor {master_name} 127.0.0.1 {master_port} {quorum}\n"
                      # Down after a second without an answer; a failover
                      # may be tried again after 2 x failover-timeout.
                      f"sentinel down-after-milliseconds {master_name} {down_after_ms}\n"
                      f"sentinel failover-timeout {master_name} {failover_timeout_ms}\n")
        self.process: Optional[subprocess.Popen] = None

    def start(self, timeout: float = 10.0) -> None:
        command = [self.binary, self.config, "--sentinel", "--daemonize", "no",
                   "--logfile", os.path.join(self.folder, "sentinel.log")]
        self.process = subprocess.Popen(command, stdin=subprocess.DEVNULL,
                                        stdout=subprocess.DEVNULL, preexec_fn=die_with_parent)
        wait_for_port(self.port, timeout, "redis-sentinel", self.process)

    def master_port(self) -> Optional[int]:
        """The master's port as this Sentinel names it (None: it does not answer)."""
        try:
            reply = redis_cli(self.port, "SENTINEL", "get-master-addr-by-name",
                              self.master_name, timeout=2.0).split()
        except (RuntimeError, subprocess.TimeoutExpired):
            return None
        return int(reply[1]) if len(reply) == 2 else None

    def replica_ports(self) -> List[int]:
        try:
            reply = redis_cli(self.port, "SENTINEL", "replicas", self.master_name,
                              timeout=2.0).split()
        except (RuntimeError, subprocess.TimeoutExpired):
            return []
        # Flat field/value pairs per replica: the value after each "port".
        return [int(reply[i + 1]) for i, field in enumerate(reply[:-1]) if field == "port"]

    def kill(self) -> None:
        _kill_process(self.process)

    def stop(self) -> None:
        _stop_process(self.process)


class SentinelRedis:
    """A Redis master, one replica of it and `sentinels` Sentinels (quorum: a
    majority), each Redis append-only with an fsync per write, as docs/SCALING.md
    ("Redis for production") runs them. `url` is the --store URL naming the
    Sentinels; fail_over() kills the master, waits for the Sentinels to promote
    the replica and starts the old master again as the new one's replica, so
    that a later failover is possible."""

    MASTER_NAME = "mymaster"

    def __init__(self, folder: str, sentinels: int = 3, binary: str = "redis-server"):
        self.servers = [Redis(os.path.join(folder, f"redis-{k}"), binary) for k in "ab"]
        for server in self.servers:
            os.makedirs(server.folder, exist_ok=True)
        self.servers[1].replicaof = self.servers[0].port
        self.master = 0  # index in servers
        self.sentinels = [Sentinel(os.path.join(folder, f"sentinel-{i}"), self.servers[0].port,
                                   self.MASTER_NAME, quorum=sentinels // 2 + 1, binary=binary)
                          for i in range(sentinels)]

    @property
    def url(self) -> str:
        ports = ",".join(f"127.0.0.1:{s.port}" for s in self.sentinels)
        return f"redis-sentinel://{ports}/{self.MASTER_NAME}/0"

    @property
    def port(self) -> int:
        """The master's port."""
        return self.servers[self.master].port

    @property
    def replica(self) -> Redis:
        return self.servers[1 - self.master]

    def start(self, timeout: float = 30.0) -> None:
        for server in self.servers:
            server.start()
        for sentinel in self.sentinels:
            sentinel.start()
        self.wait_replicated(timeout)

    def wait_replicated(self, timeout: float) -> float:
        """Until the replica is in sync with the master and every Sentinel
        that runs names the master and knows the replica: until a failover
        can promote it. Returns when (monotonic) the replica was first seen
        in sync: from then on writes that wait for a replica are acknowledged."""
        deadline = time.monotonic() + timeout
        master, replica = self.servers[self.master], self.replica
        synced: Optional[float] = None
        while time.monotonic() < deadline:
            try:
                linked = "master_link_status:up" in replica.command("INFO", "replication")
            except (RuntimeError, subprocess.TimeoutExpired):
                linked = False
            if linked and synced is None:
                synced = time.monotonic()
            running = [s for s in self.sentinels if s.process and s.process.poll() is None]
            # A Sentinel learns of a replica from the master's INFO, asked
            # every 10 s: this part of the wait is the Sentinels'.
            if linked and all(s.master_port() == master.port and
                              replica.port in s.replica_ports() for s in running):
                return synced
            time.sleep(0.1)
        views = [(s.port, s.master_port(), s.replica_ports()) for s in self.sentinels
                 if s.process and s.process.poll() is None]
        try:
            link = " ".join(line for line in replica.command("INFO", "replication").split()
                            if line.startswith(("role", "master_port", "master_link_status")))
        except (RuntimeError, subprocess.TimeoutExpired) as error:
            link = str(error)
        raise RuntimeError(f"the replica on port {replica.port} did not sync with the master "
                           f"on {master.port} (or the Sentinels did not see it) in {timeout:.0f} "
                           f"s: the replica says {link}; the Sentinels (port, master, replicas) "
                           f"{views}")

    def fail_over(self, timeout: float = 30.0) -> Dict[str, float]:
        """SIGKILL the master; returns once the Sentinels have promoted the
        replica ("promoted_s"), the old master, started again as its replica,
        is in sync ("resynced_s") and the Sentinels know it ("known_s"), all
        seconds from the kill, bounded by `timeout`."""
        started = time.monotonic()
        old = self.servers[self.master]
        new = self.replica
        old.kill()
        deadline = started + timeout
        while True:
            names = [s.master_port() for s in self.sentinels
                     if s.process and s.process.poll() is None]
            try:
                promoted = new.command("ROLE").split()[:1] == ["master"]
            except (RuntimeError, subprocess.TimeoutExpired):
                promoted = False
            if promoted and names and all(port == new.port for port in names):
                break
            if time.monotonic() > deadline:
                raise RuntimeError(f"Sentinel did not promote the replica on {new.port} "
                                   f"within {timeout} s (Sentinels name {names})")
            time.sleep(0.05)
        promoted_s = time.monotonic() - started
        self.master = 1 - self.master
        # As the new master's replica from its first moment: it never
        # serves as a master with what it had.
        old.start(replicaof=new.port)
        synced = self.wait_replicated(max(deadline - time.monotonic(), 5.0))
        return {"promoted_s": promoted_s, "resynced_s": synced - started,
                "known_s": time.monotonic() - started}

    def kill(self) -> None:
        for process in (*self.sentinels, *self.servers):
            process.kill()

    def stop(self) -> None:
        for process in (*self.sentinels, *self.servers):
            process.stop()


class Cluster:
    """Redis, `replicas` rbplan-server processes and HAProxy in front.

    On loopback by default. The partition tests (tests/cluster/partition_test.py)
    put replica i in a network namespace: it listens on replica_hosts[i], is
    started through replica_prefixes[i] (`ip netns exec NAME`), reaches Redis
    at store_urls[i], and Redis also binds redis_bind. `sentinels` > 0: Redis
    is a SentinelRedis (a master, a replica and that many Sentinels; the
    replicas' --store names the Sentinels) instead of one redis-server;
    `backends`: the addresses HAProxy sends replica i's calls
    to, when not the replica's own (a fault-injecting proxy in front of it)."""

    def __init__(self, server_binary: str, replicas: int = 3, proxy_port: int = 0,
                 server_args: Sequence[str] = (), haproxy: str = "haproxy",
                 redis_server: str = "redis-server", quiet: bool = True,
                 replica_hosts: Sequence[str] = (),
                 replica_prefixes: Sequence[Sequence[str]] = (),
                 store_urls: Sequence[str] = (), redis_bind: Sequence[str] = (),
                 sentinels: int = 0,
                 backends: Sequence[str] = ()):
        if replicas < 1:
            raise ValueError("replicas: must be >= 1")
        self.folder = tempfile.mkdtemp(prefix="rbplan-cluster-")
        self.server_binary = server_binary
        self.server_args = list(server_args)
        self.haproxy = shutil.which(haproxy) or haproxy
        self.quiet = quiet
        self.redis: Union[Redis, SentinelRedis] = (
            SentinelRedis(self.folder, sentinels, redis_server) if sentinels > 0
            else Redis(self.folder, redis_server, redis_bind))
        self.backends = list(backends)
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
            self.start_proxy()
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
        return self.redis.url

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
        if replica is not None:
            _kill_process(replica.process)
        self.replicas[index] = None

    def replica_metric(self, index: int, name: str) -> float:
        """The value of an unlabelled metric on one replica's /metrics."""
        url = f"http://{self.replica_hosts[index]}:{self.metrics_ports[index]}/metrics"
        with urllib.request.urlopen(url, timeout=5) as response:
            for line in response.read().decode().splitlines():
                if line.startswith(name + " ") or line.startswith(name + "{}"):
                    return float(line.split()[-1])
        raise KeyError(f"{name} not in {url}")

    def backend_address(self, index: int) -> str:
        return self.backends[index] if index < len(self.backends) else self.replica_address(index)

    def kill_proxy(self) -> None:
        """SIGKILL HAProxy: every client connection through it is cut."""
        _kill_process(self.proxy)

    def start_proxy(self) -> None:
        servers = os.path.join(self.folder, "servers.cfg")
        with open(servers, "w") as out:
            out.write("backend replicas from rbplan\n")
            for index in range(len(self.replica_ports)):
                out.write(f"  server replica{index + 1} {self.backend_address(index)}\n")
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
            _stop_process(self.proxy)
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
    parser.add_argument("--sentinels", type=int, default=0,
                        help="0: one redis-server; N: a master, a replica and N Sentinels")
    args = parser.parse_args()

    stop = []

    def on_signal(_signum, _frame):
        stop.append(True)
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)

    cluster = Cluster(args.server_binary, args.replicas, args.port, args.server_arg,
                      quiet=False, sentinels=args.sentinels)
    cluster.start()
    try:
        for index in range(args.replicas):
            print(f"replica {index + 1} on {cluster.replica_address(index)}", flush=True)
        print(f"redis on 127.0.0.1:{cluster.redis.port} (--store={cluster.redis.url})",
              flush=True)
        print(f"proxy on {cluster.proxy_address}", flush=True)
        while not stop:
            time.sleep(0.2)
    finally:
        cluster.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
