#!/usr/bin/python3
"""Writes the seed inputs of request_fuzzer and text_fuzzer (committed in
fuzz/corpus): typical and edge-case requests of every rbplan.v1 message,
each prefixed by the byte that selects its message in request_fuzzer.cc,
and quadrature and --store specs for text_fuzzer.

    RBPLAN_PYTHON_STUBS=build/client/python /usr/bin/python3 fuzz/make_request_seeds.py
"""
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.environ.get("RBPLAN_PYTHON_STUBS", os.path.join(ROOT, "build", "client",
                                                                        "python")))
from rbplan.v1 import config_pb2, planning_service_pb2 as pb  # noqa: E402


def write(folder, name, data: bytes):
    with open(os.path.join(ROOT, "fuzz", "corpus", folder, name), "wb") as out:
        out.write(data)


def request(name, selector, message):
    write("request_fuzzer", name, bytes([selector]) + message.SerializeToString())


def main():
    request("create_default", 0, pb.CreateSessionRequest())
    small = pb.CreateSessionRequest(session_id="robot-1")
    small.session_config.filter.kind = config_pb2.FILTER_KIND_RBPF
    small.session_config.filter.particles = 20
    small.session_config.planner.max_iterations = 30
    small.session_config.seed = 7
    request("create_rbpf_small", 0, small)
    sir = pb.CreateSessionRequest()
    sir.session_config.filter.kind = config_pb2.FILTER_KIND_SIRPF
    sir.session_config.filter.particles = 40
    sir.session_config.planner.algorithm = config_pb2.PLANNER_ALGORITHM_POMCP
    request("create_sirpf_pomcp", 0, sir)
    preset = pb.CreateSessionRequest()
    preset.session_config.planner.preset = "paper"
    preset.session_config.filter.particles = 10
    request("create_paper_preset", 0, preset)
    obstacle = pb.CreateSessionRequest()
    disc = obstacle.session_config.localization.obstacles.add()
    disc.center.x = 2.0
    disc.center.y = 1.0
    disc.radius = 0.5
    obstacle.session_config.filter.particles = 12
    request("create_obstacle", 0, obstacle)
    update = pb.UpdateBeliefRequest(name="sessions/robot-1", action=1, expected_step=0,
                                    observation=[5.0, 0.1, 5.2, 1.0, 4.8, -1.2, 6.0, 2.9])
    request("update_valid", 1, update)
    request("update_short", 1, pb.UpdateBeliefRequest(name="sessions/robot-1", action=0,
                                                      expected_step=0, observation=[1.0]))
    request("update_nan", 1, pb.UpdateBeliefRequest(
        name="sessions/robot-1", action=2, expected_step=3,
        observation=[float("nan"), 0.0, float("inf"), 0.0, -7.0, 100.0, 1e308, -1e-308]))
    plan = pb.PlanRequest(name="sessions/robot-1", max_iterations=50, tree_depth=2)
    plan.budget.nanos = 20_000_000
    request("plan_budget", 2, plan)
    request("plan_negative", 2, pb.PlanRequest(name="sessions/x", max_iterations=-1,
                                               tree_depth=-5))
    request("belief", 3, pb.GetBeliefRequest(name="sessions/robot-1/belief"))
    run = pb.RunRequest()
    run.start.create.session_config.filter.particles = 10
    run.start.max_iterations = 10
    request("run_start", 4, run)
    step = pb.RunRequest()
    step.step.action = 1
    step.step.observation.extend([1.0] * 8)
    step.step.expected_step = 0
    request("run_step", 4, step)
    request("list", 5, pb.ListSessionsRequest(page_size=2, page_token="c2Vzc2lvbnMvYQ=="))
    request("get", 6, pb.GetSessionRequest(name="sessions/robot-1"))
    request("delete", 7, pb.DeleteSessionRequest(name="sessions/robot-1"))
    # A string field that is not UTF-8 (the walker's case), by hand.
    write("request_fuzzer", "get_bad_utf8", bytes([6]) + b"\x0a\x05sess\xff")

    for i, spec in enumerate(["mean", "mc:64", "gh:3", "smolyak:2", "smolyak(3)",
                              "gauss-hermite(3)", "", "gh:-1", "mc:99999999999", "smolyak:",
                              "cubature", "auto:3", "auto(41)"]):
        write("text_fuzzer", f"quadrature_{i}", bytes([0]) + spec.encode())
    for i, store in enumerate(["memory", "sqlite:/tmp/s.db", "redis://127.0.0.1:6379/0",
                               "redis://[::1]:7000", "redis://h:0", "sqlite:", "redis://[::1"]):
        write("text_fuzzer", f"store_{i}", bytes([1]) + store.encode())
    for i, argv in enumerate([b"--max-sessions=5\0--tls-ca\0ca.pem", b"--\0--not-a-flag",
                              b"-x\0---y=\0--a-b-c=d-e", b""]):
        write("text_fuzzer", f"argv_{i}", bytes([2]) + argv)
    for i, value in enumerate(["plan", "step", "run", "json", "100", "2s", "0", "unary", "-1"]):
        write("text_fuzzer", f"load_{i}", bytes([3]) + value.encode())
    for i, value in enumerate(["rbpf", "sirpf", "rb-pomcpow", "guided", "heuristic", "x"]):
        write("text_fuzzer", f"session_{i}", bytes([4]) + value.encode())


if __name__ == "__main__":
    main()
