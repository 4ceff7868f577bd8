#!/usr/bin/python3
"""The chaos run's history checker (scripts/chaos.py, check_history) flags what it must.

    chaos_check_test.py

A history that holds passes; the same history doctored passes no more:
a step row doubled, a step row lost, a session whose step read back is one
more (a step applied twice on the server) or one less (an acknowledged step
lost) than its robot confirmed, a session gone, an episode whose belief
differs from its undisturbed run at one step, a failed episode, an episode
with no undisturbed run. Also the step latencies read from rbplan-sim
--log_steps lines and the percentiles. No processes: the checker is a pure
function, and this is what shows that its comparison compares.
Prints "N passed, 0 failed" last.
"""

from __future__ import annotations

import copy
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, os.path.join(ROOT, "tests", "clients"))

from chaos import Episode, check_history, percentile, step_latencies  # noqa: E402
from script_checks import run_named_checks  # noqa: E402


def _step(number: int, mean_x: float, update: str = "applied") -> dict:
    # The columns check_history and strip() look at; the timings vary.
    return {"episode": "0", "step": str(number), "action": str(number % 3),
            "reward": "-1", "mean_x": f"{mean_x:.6f}", "plan_ms": "12.5",
            "call_ms": "30.1", "update": update}


def _episode(seed: int, steps: int, session: str, index: str = "0") -> Episode:
    rows = [dict(_step(k, 0.5 * k), episode=index) for k in range(1, steps + 1)]
    row = {"episode": index, "world_seed": str(seed), "steps": str(steps), "return": "-5",
           "wall_s": "1.5", "session": session, "retries": "0", "error": "", "outcome": "goal",
           "mean_plan_ms": "12.5"}
    return Episode(str(seed), row, rows)


def _history():
    """Two episodes as played under faults, their undisturbed runs (other
    sessions, other positions in their run, other timings) and the steps the
    three replicas read back."""
    played = [_episode(101, 5, "sessions/a"), _episode(102, 4, "sessions/b", index="1")]
    played[0].steps[2]["update"] = "replayed"  # a retry answered as a replay: fine
    played[0].steps[2]["call_ms"] = "1800.0"
    reference = {e.world_seed: e for e in (_episode(101, 5, "sessions/r1", index="7"),
                                           _episode(102, 4, "sessions/r2", index="8"))}
    for episode in reference.values():
        for step in episode.steps:
            step["plan_ms"] = "9.0"
    server = {"sessions/a": [5, 5, 5], "sessions/b": [4, 4, 4]}
    return played, reference, server


def a_history_that_holds_passes() -> None:
    played, reference, server = _history()
    verdict = check_history(played, reference, server)
    assert verdict.ok, verdict.problems
    assert (verdict.episodes, verdict.steps, verdict.replayed) == (2, 9, 1), verdict
    assert verdict.steps_lost == 0 and verdict.steps_doubled == 0, verdict


def a_doubled_step_row_is_flagged() -> None:
    played, reference, server = _history()
    played[0].steps.insert(2, copy.deepcopy(played[0].steps[1]))
    verdict = check_history(played, reference, server)
    assert not verdict.ok and verdict.steps_doubled == 1, verdict
    assert verdict.diverged, verdict


def a_lost_step_row_is_flagged() -> None:
    played, reference, server = _history()
    del played[1].steps[2]
    verdict = check_history(played, reference, server)
    assert not verdict.ok and verdict.steps_lost == 1, verdict


def a_step_applied_twice_on_the_server_is_flagged() -> None:
    # Every row as undisturbed, but the session is a step ahead on one
    # replica: an update applied twice.
    played, reference, server = _history()
    server["sessions/a"] = [5, 6, 5]
    verdict = check_history(played, reference, server)
    assert not verdict.ok and verdict.steps_doubled == 1 and verdict.steps_lost == 0, verdict


def an_acknowledged_step_lost_on_the_server_is_flagged() -> None:
    played, reference, server = _history()
    server["sessions/b"] = [3, 3, 3]
    verdict = check_history(played, reference, server)
    assert not verdict.ok and verdict.steps_lost == 1 and verdict.steps_doubled == 0, verdict


def a_session_gone_loses_all_its_steps() -> None:
    played, reference, server = _history()
    server["sessions/b"] = None
    verdict = check_history(played, reference, server)
    assert not verdict.ok and verdict.steps_lost == 4, verdict


def a_belief_that_differs_is_flagged_at_its_step() -> None:
    played, reference, server = _history()
    played[0].steps[3]["mean_x"] = "2.000001"
    verdict = check_history(played, reference, server)
    assert verdict.diverged and any("from step 4" in p for p in verdict.problems), verdict


def a_failed_episode_is_flagged() -> None:
    played, reference, server = _history()
    played[1].row["error"] = "UNAVAILABLE: episode 1: gave up after 40 retries"
    verdict = check_history(played, reference, server)
    assert not verdict.ok and verdict.failed, verdict


def an_episode_without_its_undisturbed_run_is_flagged() -> None:
    played, reference, server = _history()
    del reference["102"]
    verdict = check_history(played, reference, server)
    assert not verdict.ok and verdict.missing_reference, verdict


def latencies_are_read_from_the_log_lines() -> None:
    lines = [(10.0, "rbplan-sim: episode 0: session opened at step 0"),
             (10.1, "rbplan-sim: episode 0: step 1 confirmed (applied)"),
             (10.5, "rbplan-sim: episode 0: retry 1 of 40 in 100ms after UNAVAILABLE: x"),
             (12.1, "rbplan-sim: episode 0: step 2 confirmed (replayed)"),
             (12.2, "rbplan-sim: episode 0: step 2 confirmed (replayed) after 1 retry"),
             (20.0, "rbplan-sim: episode 1: session opened at step 0"),
             (20.3, "rbplan-sim: episode 1: step 1 confirmed (applied)")]
    intervals = step_latencies(lines)
    spans = [round(end - start, 3) for start, end in intervals]
    # The "after 1 retry" line repeats step 2's confirmation: it counts once.
    assert spans == [0.1, 2.0, 0.3], spans
    assert percentile([5, 1, 3, 2, 4], 50) == 3 and percentile([5, 1, 3, 2, 4], 99) == 5


if __name__ == "__main__":
    sys.exit(run_named_checks([
        ("a history that holds passes", a_history_that_holds_passes),
        ("a doubled step row is flagged", a_doubled_step_row_is_flagged),
        ("a lost step row is flagged", a_lost_step_row_is_flagged),
        ("a step applied twice on the server is flagged",
         a_step_applied_twice_on_the_server_is_flagged),
        ("an acknowledged step lost on the server is flagged",
         an_acknowledged_step_lost_on_the_server_is_flagged),
        ("a session gone loses all its steps", a_session_gone_loses_all_its_steps),
        ("a belief that differs is flagged at its step",
         a_belief_that_differs_is_flagged_at_its_step),
        ("a failed episode is flagged", a_failed_episode_is_flagged),
        ("an episode without its undisturbed run is flagged",
         an_episode_without_its_undisturbed_run_is_flagged),
        ("latencies are read from the log lines", latencies_are_read_from_the_log_lines),
    ]))
