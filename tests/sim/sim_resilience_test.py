#!/usr/bin/python3
"""rbplan-sim against a server that freezes and one that restarts.

    sim_resilience_test.py --rbplan-sim PATH --server-binary PATH --stubs DIR [--only NAME]

Manages its own rbplan-server processes (loopback, metrics off):

- frozen: SIGSTOP the server in the middle of an episode for a few seconds,
  then SIGCONT. rbplan-sim's watchdog (Run mode) or call deadline (unary
  mode) must fire within about the step deadline, the step be retried and the
  episode resumed on the same session with expected_step, and the run end
  with every step in the CSV exactly once and equal to an uninterrupted run.
- restarted: kill -9 the server in the middle of an episode and start a new
  one on the same port. rbplan-sim retries, finds the session gone, writes
  the steps it played and the failed episode's row, and plays the remaining
  episodes against the new server.
- restarted on SQLite: the same with --store=sqlite:FILE and the new server
  on the same file. Nothing is lost: rbplan-sim resumes the episode on its
  session and the run equals an undisturbed one, step for step (actions,
  beliefs, rewards), every world step applied once.

The moment is chosen by watching the server's sessions (ListSessions through
the Python client): a session at step >= 3 is an episode under way. Every
wait is bounded. Prints "N passed, 0 failed" last.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import socket
import subprocess
import sys
import threading
import time
from typing import Dict, List, Optional, Tuple

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tests", "clients"))
sys.path.insert(0, os.path.join(ROOT, "tests", "support"))
sys.path.insert(0, os.path.join(ROOT, "client", "python"))

import resilience_harness  # noqa: E402
from with_server import Server, die_with_parent  # noqa: E402  (the shared launcher)

STEP_DEADLINE_S = 1.0
# Columns that differ between two runs of the same episodes: timings, the
# session's name, and how an update was confirmed.
VARYING = {"plan_ms", "call_ms", "mean_plan_ms", "wall_s", "session", "update", "retries"}
# An iteration cap makes the episodes repeatable; this one makes a plan take
# some tens of ms, so that an episode lasts long enough to be caught.
SIM_FLAGS = ["--iterations=6000", "--particles=50", "--progress=false",
             f"--deadline={STEP_DEADLINE_S:g}s", "--max_retries=12",
             "--retry_initial_backoff=100ms", "--retry_max_backoff=1s"]


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def read_csv(path: str) -> List[Dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def strip(rows: List[Dict[str, str]]) -> List[Dict[str, str]]:
    return [{k: v for k, v in row.items() if k not in VARYING} for row in rows]


class SimProcess:
    """rbplan-sim in the background; its stderr lines kept with their arrival time."""

    def __init__(self, binary: str, server: str, workdir: str, name: str, flags: List[str]):
        self.steps_csv = os.path.join(workdir, f"{name}_steps.csv")
        self.episodes_csv = os.path.join(workdir, f"{name}_episodes.csv")
        command = [binary, f"--server={server}", f"--steps_csv={self.steps_csv}",
                   f"--episodes_csv={self.episodes_csv}", *flags]
        print(f"running {' '.join(command)}", flush=True)
        # PR_SET_PDEATHSIG: a sim must not outlive the test that started it.
        self.process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                        stdin=subprocess.DEVNULL, text=True,
                                        preexec_fn=die_with_parent)
        self.lines: List[Tuple[float, str]] = []
        self._stdout: List[str] = []
        self._lock = threading.Lock()
        # Both pipes are read by threads, so that neither fills up and every
        # stderr line gets the time it arrived.
        self._readers = [threading.Thread(target=self._read_stderr, daemon=True),
                         threading.Thread(target=self._read_stdout, daemon=True)]
        for reader in self._readers:
            reader.start()

    def _read_stderr(self) -> None:
        for line in self.process.stderr:
            with self._lock:
                self.lines.append((time.monotonic(), line.rstrip("\n")))

    def _read_stdout(self) -> None:
        for line in self.process.stdout:
            self._stdout.append(line)

    @property
    def stdout(self) -> str:
        return "".join(self._stdout)

    def wait(self, timeout: float) -> int:
        try:
            self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise AssertionError(f"rbplan-sim did not finish within {timeout} s")
        for reader in self._readers:
            reader.join(timeout=10)
        return self.process.returncode

    def stderr_lines(self) -> List[Tuple[float, str]]:
        with self._lock:
            return list(self.lines)

    def stderr_text(self) -> str:
        return "\n".join(line for _, line in self.stderr_lines())

    def kill(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait(timeout=10)


def wait_for_episode_under_way(address: str, timeout: float = 60.0, min_step: int = 3) -> str:
    """The name of a session at step >= min_step (an episode in the middle)."""
    import rbplan_client as rb
    deadline = time.monotonic() + timeout
    with rb.RbplanClient(address, default_timeout=2.0) as client:
        while time.monotonic() < deadline:
            try:
                for session in client.list_all_sessions():
                    if session.step >= min_step:
                        return session.name
            except rb.RbplanError:
                pass
            time.sleep(0.01)
    raise AssertionError(f"no session reached step {min_step} within {timeout} s")


def check_episodes(steps: List[Dict[str, str]], episodes: List[Dict[str, str]],
                   discount: float = 0.95) -> None:
    """Each episode's steps are 1..n, exactly once, and add up to its returns."""
    for e in episodes:
        mine = [s for s in steps if s["episode"] == e["episode"]]
        assert [int(s["step"]) for s in mine] == list(range(1, int(e["steps"]) + 1)), (
            e, [s["step"] for s in mine])
        rewards = [float(s["reward"]) for s in mine]
        assert math.isclose(sum(rewards), float(e["return"]), rel_tol=1e-9, abs_tol=1e-9), e
        discounted = sum(r * discount ** k for k, r in enumerate(rewards))
        assert math.isclose(discounted, float(e["discounted_return"]), rel_tol=1e-9,
                            abs_tol=1e-9), e


def check_resumed(sim: "SimProcess", reference: "SimProcess", session: str) -> None:
    """The interrupted run equals the uninterrupted one and kept its session."""
    steps, episodes = read_csv(sim.steps_csv), read_csv(sim.episodes_csv)
    ref_steps, ref_episodes = read_csv(reference.steps_csv), read_csv(reference.episodes_csv)
    assert [e["error"] for e in episodes] == ["", ""], episodes
    assert sum(int(e["retries"]) for e in episodes) >= 1, episodes
    check_episodes(steps, episodes)
    # Resumed, not restarted: the very episodes of the uninterrupted run,
    # each world step played and applied once (the session's seed makes a
    # belief applied twice, or a step skipped, show in every later row).
    assert strip(steps) == strip(ref_steps), "the interrupted run's steps differ"
    assert strip(episodes) == strip(ref_episodes), (episodes, ref_episodes)
    assert {s["update"] for s in steps} <= {"applied", "replayed"}, steps
    # The resumed episode kept its session.
    assert session in {e["session"] for e in episodes}, (session, episodes)


def frozen_server(args: argparse.Namespace, workdir: str, mode: str) -> None:
    server = Server(args.server_binary, ["--metrics-port=-1", "--workers=2"], 30.0)
    sim: Optional[SimProcess] = None
    stopped = False
    try:
        server.wait_listening()
        flags = [*SIM_FLAGS, f"--mode={mode}", "--episodes=2", "--seed=70"]
        reference = SimProcess(args.rbplan_sim, server.address, workdir, f"ref_{mode}", flags)
        code = reference.wait(timeout=120)
        assert code == 0, (code, reference.stderr_text())

        sim = SimProcess(args.rbplan_sim, server.address, workdir, f"frozen_{mode}", flags)
        session = wait_for_episode_under_way(server.address)
        frozen_at = time.monotonic()
        stopped = True
        server.freeze()
        print(f"SIGSTOP with {session} under way", flush=True)
        time.sleep(3 * STEP_DEADLINE_S)
        server.thaw()
        stopped = False
        code = sim.wait(timeout=120)
        stderr = sim.stderr_text()
        print(stderr, flush=True)
        assert code == 0, (code, stderr)

        # The watchdog fired within about the step deadline (generously: 3x).
        retries = [(t, line) for t, line in sim.stderr_lines() if ": retry 1 of " in line]
        assert retries, stderr
        waited = retries[0][0] - frozen_at
        print(f"first retry {waited:.2f} s after SIGSTOP (step deadline {STEP_DEADLINE_S} s)",
              flush=True)
        assert 0.0 < waited < 3 * STEP_DEADLINE_S, waited
        assert "DEADLINE_EXCEEDED" in retries[0][1], retries[0]
        assert " after " in stderr and ("confirmed" in stderr or "open at step" in stderr), stderr

        check_resumed(sim, reference, session)
    finally:
        if stopped:
            server.thaw()
        if sim is not None:
            sim.kill()
        server.stop()


def restarted_server(args: argparse.Namespace, workdir: str, mode: str) -> None:
    port = free_port()
    server_flags = [f"--port={port}", "--metrics-port=-1", "--workers=2"]
    first = Server(args.server_binary, server_flags, 30.0)
    second: Optional[Server] = None
    sim: Optional[SimProcess] = None
    try:
        first.wait_listening()
        flags = [*SIM_FLAGS, f"--mode={mode}", "--episodes=3", "--seed=80"]
        sim = SimProcess(args.rbplan_sim, first.address, workdir, f"restart_{mode}", flags)
        session = wait_for_episode_under_way(first.address)
        first.process.kill()  # SIGKILL: no drain, the in-memory sessions are gone
        first.process.wait(timeout=10)
        print(f"killed the server with {session} under way", flush=True)
        time.sleep(0.5)
        second = Server(args.server_binary, server_flags, 30.0)
        second.wait_listening()
        assert second.address == first.address, (first.address, second.address)
        code = sim.wait(timeout=180)
        stderr = sim.stderr_text()
        print(stderr, flush=True)
        # An episode failed, so the exit status says so; the run went on.
        assert code == 1, (code, stderr)
        assert "is gone from the server" in stderr, stderr
        assert "1 of 3 episodes failed" in stderr, stderr

        steps, episodes = read_csv(sim.steps_csv), read_csv(sim.episodes_csv)
        assert [int(e["episode"]) for e in episodes] == [0, 1, 2], episodes
        failed = [e for e in episodes if e["outcome"] == "failed"]
        assert len(failed) == 1, episodes
        lost = failed[0]
        assert lost["session"] == session, (lost, session)
        assert lost["error"].startswith("NOT_FOUND: episode "), lost
        assert int(lost["retries"]) >= 1, lost
        assert int(lost["steps"]) >= 3, lost
        for e in episodes:
            if e is not lost:
                assert e["outcome"] in ("goal", "obstacle", "step-limit"), e
                assert e["error"] == "", e
        # Every step played is in the CSV, once: the failed episode's too,
        # the last one perhaps never confirmed (then its belief is unknown).
        check_episodes(steps, episodes)
        lost_steps = [s for s in steps if s["episode"] == lost["episode"]]
        assert all(s["update"] in ("applied", "replayed") for s in lost_steps[:-1]), lost_steps
        if lost_steps[-1]["update"] == "unconfirmed":
            assert lost_steps[-1]["mean_x"] == "nan", lost_steps[-1]
        # The episodes after it ran on the new server.
        later = [e for e in episodes if int(e["episode"]) > int(lost["episode"])]
        assert all(e["outcome"] != "failed" for e in later), later
    finally:
        if sim is not None:
            sim.kill()
        for server in (second, first):
            if server is not None:
                server.stop()


def restarted_durable_server(args: argparse.Namespace, workdir: str, mode: str) -> None:
    port = free_port()
    database = os.path.join(workdir, f"sessions_{mode}.db")
    server_flags = [f"--port={port}", "--metrics-port=-1", "--workers=2",
                    f"--store=sqlite:{database}"]
    flags = [*SIM_FLAGS, f"--mode={mode}", "--episodes=2", "--seed=90"]
    # The undisturbed run, on a server of its own (in memory).
    reference_server = Server(args.server_binary, ["--metrics-port=-1", "--workers=2"], 30.0)
    try:
        reference_server.wait_listening()
        reference = SimProcess(args.rbplan_sim, reference_server.address, workdir,
                               f"durable_ref_{mode}", flags)
        code = reference.wait(timeout=120)
        assert code == 0, (code, reference.stderr_text())
    finally:
        reference_server.stop()

    first = Server(args.server_binary, server_flags, 30.0)
    second: Optional[Server] = None
    sim: Optional[SimProcess] = None
    try:
        first.wait_listening()
        sim = SimProcess(args.rbplan_sim, first.address, workdir, f"durable_{mode}", flags)
        session = wait_for_episode_under_way(first.address)
        first.process.kill()  # SIGKILL: only what is in the file is left
        first.process.wait(timeout=10)
        print(f"killed the server with {session} under way", flush=True)
        time.sleep(0.5)
        second = Server(args.server_binary, server_flags, 30.0)
        second.wait_listening()
        code = sim.wait(timeout=180)
        stderr = sim.stderr_text()
        print(stderr, flush=True)
        assert code == 0, (code, stderr)
        assert ": retry 1 of " in stderr, stderr

        check_resumed(sim, reference, session)
    finally:
        if sim is not None:
            sim.kill()
        for server in (second, first):
            if server is not None:
                server.stop()


def checks(args: argparse.Namespace, workdir: str) -> resilience_harness.Checks:
    return [
        ("frozen server, run mode", lambda: frozen_server(args, workdir, "run")),
        ("frozen server, unary mode", lambda: frozen_server(args, workdir, "unary")),
        ("restarted server, run mode", lambda: restarted_server(args, workdir, "run")),
        ("restarted server, unary mode", lambda: restarted_server(args, workdir, "unary")),
        ("restarted server on SQLite, run mode",
         lambda: restarted_durable_server(args, workdir, "run")),
        ("restarted server on SQLite, unary mode",
         lambda: restarted_durable_server(args, workdir, "unary")),
    ]


if __name__ == "__main__":
    sys.exit(resilience_harness.main("sim_resilience_test", checks))
