#!/usr/bin/python3
"""Runs one client command against a freshly started rbplan-server.

    with_server.py --server-binary PATH [--server-arg=ARG ...] [--model-plugin SO ...]
                   [--expect REGEX ...] [--timeout SECONDS] -- COMMAND [ARGS ...]

Starts PATH --host 127.0.0.1 --port 0 (the OS picks a free loopback port),
reads "listening on HOST:PORT" from the server's first stdout line, runs
COMMAND with every "{address}" in its arguments replaced by HOST:PORT (also
exported as RBPLAN_SERVER), then stops the server with SIGTERM (SIGKILL if it
does not exit). The test passes when COMMAND exits 0 within the timeout and
its stdout matches every --expect regular expression (multi-line mode).

--model-plugin SO (repeatable) serves a model plug-in: the script copies each
SO into one fresh directory (the directory and the copies mode 0755, owned by
this user, as rbplan-server --model-plugin-dir requires of them; the build
tree's own files need not be), passes --model-plugin-dir=DIR and removes the
directory at the end.

Every wait is bounded, and the server gets PR_SET_PDEATHSIG so that it dies
with this script even when ctest kills the script on a timeout.
"""

from __future__ import annotations

import argparse
import ctypes
import os
import re
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from typing import List, Optional, Sequence

PR_SET_PDEATHSIG = 1
LISTENING = re.compile(r"listening on (\S+):(\d+)")


def die_with_parent() -> None:
    """In the server's child process: get SIGKILL when the launcher dies."""
    libc = ctypes.CDLL("libc.so.6", use_errno=True)
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)


class Server:
    """rbplan-server on a free loopback port, stopped by stop() or on exit.

    `host` is the address it listens on; `prefix` runs it through another
    command that execs it (e.g. `ip netns exec NAME`: the process is still
    the server's)."""

    def __init__(self, binary: str, extra_args: Sequence[str], startup_timeout: float,
                 host: str = "127.0.0.1", prefix: Sequence[str] = ()):
        command = [*prefix, binary, "--host", host, "--port", "0", *extra_args]
        print(f"with_server: starting {' '.join(command)}", flush=True)
        self.process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=None,
                                        stdin=subprocess.DEVNULL, preexec_fn=die_with_parent)
        self.startup_timeout = startup_timeout
        self.address = ""

    def wait_listening(self) -> None:
        """Reads the address; the caller stops the server whatever happens."""
        self.address = self._read_address(self.startup_timeout)
        # Keep reading the server's stdout so that a chatty server never blocks
        # on a full pipe; its lines go to our stdout for the test log.
        self._drain = threading.Thread(target=self._forward_stdout, daemon=True)
        self._drain.start()

    def _read_address(self, timeout: float) -> str:
        deadline = time.monotonic() + timeout
        pipe = self.process.stdout
        line = b""
        while not line.endswith(b"\n"):
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise RuntimeError(f"no 'listening on' line within {timeout} s")
            ready, _, _ = select.select([pipe], [], [], remaining)
            if not ready:
                continue
            chunk = os.read(pipe.fileno(), 1)
            if not chunk:
                code = self.process.poll()
                raise RuntimeError(f"server closed stdout before listening (exit {code})")
            line += chunk
        text = line.decode(errors="replace").strip()
        print(f"with_server: server says: {text}", flush=True)
        match = LISTENING.search(text)
        if not match:
            raise RuntimeError(f"first server line is not 'listening on HOST:PORT': {text!r}")
        return f"{match.group(1)}:{match.group(2)}"

    def _forward_stdout(self) -> None:
        for raw in iter(self.process.stdout.readline, b""):
            print(f"[server] {raw.decode(errors='replace').rstrip()}", flush=True)

    def freeze(self, timeout: float = 5.0) -> None:
        """SIGSTOP, then waits until every thread shows stopped in /proc.

        kill() returns before the last thread has stopped: one may still
        answer a call for a moment. Pair with thaw().
        """
        self.process.send_signal(signal.SIGSTOP)
        deadline = time.monotonic() + timeout
        tasks = f"/proc/{self.process.pid}/task"
        while time.monotonic() < deadline:
            states = []
            for task in os.listdir(tasks):
                try:
                    with open(os.path.join(tasks, task, "stat")) as stat:
                        # "tid (comm) state ...": comm may hold spaces.
                        states.append(stat.read().rsplit(")", 1)[1].split()[0])
                except (OSError, IndexError):
                    continue  # a thread that just ended
            if states and all(state in ("T", "t") for state in states):
                return
            time.sleep(0.005)

    def thaw(self) -> None:
        self.process.send_signal(signal.SIGCONT)

    def stop(self, grace: float = 10.0) -> Optional[int]:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=grace)
            except subprocess.TimeoutExpired:
                print(f"with_server: server ignored SIGTERM for {grace} s; killing", flush=True)
                self.process.kill()
                self.process.wait(timeout=grace)
        return self.process.returncode


class PluginDirectory:
    """A fresh directory (mode 0755) holding 0755 copies of model plug-ins, for
    rbplan-server --model-plugin-dir; remove() deletes it."""

    def __init__(self, plugins: Sequence[str]):
        self.path = tempfile.mkdtemp(prefix="rbplan-plugins-")
        os.chmod(self.path, 0o755)
        for plugin in plugins:
            if not os.path.isfile(plugin):
                self.remove()
                raise RuntimeError(f"model plug-in {plugin} is missing")
            target = os.path.join(self.path, os.path.basename(plugin))
            shutil.copyfile(plugin, target)
            os.chmod(target, 0o755)

    def server_arg(self) -> str:
        return f"--model-plugin-dir={self.path}"

    def remove(self) -> None:
        shutil.rmtree(self.path, ignore_errors=True)


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--server-binary", required=True)
    parser.add_argument("--server-arg", action="append", default=[],
                        help="extra server argument (repeatable; use --server-arg=--flag=value)")
    parser.add_argument("--model-plugin", action="append", default=[],
                        help="a model plug-in (.so) to serve, copied into a fresh 0755 "
                             "directory passed as --model-plugin-dir (repeatable)")
    parser.add_argument("--expect", action="append", default=[],
                        help="regex the client's stdout must match (repeatable)")
    parser.add_argument("--timeout", type=float, default=120.0, help="client time limit, s")
    parser.add_argument("--startup-timeout", type=float, default=30.0)
    parser.add_argument("command", nargs=argparse.REMAINDER)
    args = parser.parse_args(argv)
    if args.command and args.command[0] == "--":
        args.command = args.command[1:]
    if not args.command:
        parser.error("no client command given after --")
    return args


def check_output(stdout: str, expectations: List[str]) -> List[str]:
    return [pattern for pattern in expectations
            if not re.search(pattern, stdout, flags=re.MULTILINE)]


def main(argv: Sequence[str]) -> int:
    args = parse_args(argv)
    if not os.access(args.server_binary, os.X_OK):
        print(f"with_server: FAIL: server binary {args.server_binary} is missing", flush=True)
        return 1

    # ctest stops a test with SIGTERM (or SIGKILL) on timeout; turn SIGTERM
    # into an exception so that the finally below still stops the server.
    def on_signal(signum, _frame):
        raise SystemExit(f"with_server: got signal {signum}")
    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)

    server: Optional[Server] = None
    plugins: Optional[PluginDirectory] = None
    try:
        server_args = list(args.server_arg)
        if args.model_plugin:
            plugins = PluginDirectory(args.model_plugin)
            server_args.append(plugins.server_arg())
        server = Server(args.server_binary, server_args, args.startup_timeout)
        server.wait_listening()
        command = [part.replace("{address}", server.address) for part in args.command]
        env = dict(os.environ, RBPLAN_SERVER=server.address)
        print(f"with_server: running {' '.join(command)}", flush=True)
        try:
            result = subprocess.run(command, env=env, stdin=subprocess.DEVNULL,
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                    timeout=args.timeout, text=True)
        except subprocess.TimeoutExpired as expired:
            print(expired.stdout or "", end="")
            print(expired.stderr or "", end="", file=sys.stderr)
            print(f"with_server: FAIL: client did not finish within {args.timeout} s")
            return 1
        print(result.stdout, end="", flush=True)
        print(result.stderr, end="", file=sys.stderr, flush=True)
        if result.returncode != 0:
            print(f"with_server: FAIL: client exited with {result.returncode}")
            return 1
        missing = check_output(result.stdout, args.expect)
        if missing:
            for pattern in missing:
                print(f"with_server: FAIL: client output has no match for {pattern!r}")
            return 1
        print("with_server: PASS", flush=True)
        return 0
    except RuntimeError as error:
        print(f"with_server: FAIL: {error}", flush=True)
        return 1
    finally:
        if server is not None:
            code = server.stop()
            print(f"with_server: server exited with {code}", flush=True)
        if plugins is not None:
            plugins.remove()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
