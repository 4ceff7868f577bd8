#!/usr/bin/python3
"""The deadline-less flood (issue 12): how long another caller is held back.

Starts rbplan-server (--workers=2), creates --flood sessions, fires one Plan
per session with a --budget budget and *no deadline* (or --flood-deadline),
then, while the flood is queued, times a victim's CreateSession, UpdateBelief
and Plan, each with a --victim-deadline deadline, from a client on its own
connection (--victim-connection=own; "shared": on the flood's). Prints each call's status and latency and the flood's
outcome (answered / refused). Not run by CI: a measurement, its numbers go to
docs/PERFORMANCE.md.

  RBPLAN_PYTHON_STUBS=build/client/python /usr/bin/python3 scripts/measure_flood.py \
      --server-binary build/server/rbplan-server
"""
import argparse
import os
import subprocess
import sys
import time

sys.path.insert(0, os.environ.get("RBPLAN_PYTHON_STUBS", "build/client/python"))
import grpc  # noqa: E402
from rbplan.v1 import config_pb2, planning_service_pb2 as pb, planning_service_pb2_grpc  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--server-binary", required=True)
    parser.add_argument("--flood", type=int, default=100)
    parser.add_argument("--budget", type=float, default=2.0)
    parser.add_argument("--victim-deadline", type=float, default=5.0)
    parser.add_argument("--flood-deadline", type=float, default=0.0,
                        help="seconds; 0: the flood's plans have no deadline")
    parser.add_argument("--victim-connection", choices=["own", "shared"], default="own")
    parser.add_argument("--server-arg", action="append", default=[])
    args = parser.parse_args()
    server = subprocess.Popen([args.server_binary, "--port=0", "--metrics-port=-1", "--workers=2",
                               *args.server_arg], stdout=subprocess.PIPE, text=True)
    try:
        address = server.stdout.readline().split()[-1]
        channel = grpc.insecure_channel(address)
        stub = planning_service_pb2_grpc.PlanningServiceStub(channel)
        names = [stub.CreateSession(pb.CreateSessionRequest(), timeout=30).name
                 for _ in range(args.flood)]
        # The server shares its workers fairly between connections: a channel
        # of its own (not gRPC's shared subchannel) is another client.
        victim_channel = channel if args.victim_connection == "shared" else grpc.insecure_channel(
            address, options=[("grpc.use_local_subchannel_pool", 1)])
        victim_stub = planning_service_pb2_grpc.PlanningServiceStub(victim_channel)
        victim = victim_stub.CreateSession(pb.CreateSessionRequest(), timeout=30).name
        seconds = int(args.budget)
        nanos = int(round((args.budget - seconds) * 1e9))
        flood = []
        for name in names:
            request = pb.PlanRequest(name=name)
            request.budget.seconds, request.budget.nanos = seconds, nanos
            flood.append(stub.Plan.future(request, timeout=args.flood_deadline or None))
        time.sleep(0.2)

        def timed(label, call):
            start = time.monotonic()
            try:
                call()
                status = "OK"
            except grpc.RpcError as error:
                status = f"{error.code().name}: {error.details()[:90]}"
            print(f"victim {label}: {1e3 * (time.monotonic() - start):8.1f} ms  {status}")

        observation = [10.0, 0.5, 10.0, 0.5, 15.0, 0.5, 15.0, 0.5]
        deadline = args.victim_deadline
        timed("CreateSession", lambda: victim_stub.CreateSession(pb.CreateSessionRequest(), timeout=deadline))
        timed("UpdateBelief", lambda: victim_stub.UpdateBelief(pb.UpdateBeliefRequest(
            name=victim, action=0, observation=observation, expected_step=0), timeout=deadline))
        plan = pb.PlanRequest(name=victim)
        plan.budget.nanos = 50_000_000
        timed("Plan 50ms", lambda: victim_stub.Plan(plan, timeout=deadline))
        answered = refused = 0
        start = time.monotonic()
        for future in flood:
            try:
                future.result(timeout=max(1.0, 1.2 * args.flood * args.budget))
                answered += 1
            except grpc.RpcError as error:
                refused += error.code() == grpc.StatusCode.RESOURCE_EXHAUSTED
        print(f"flood: {answered} answered, {refused} refused at once, "
              f"drained in {time.monotonic() - start:.1f} s")
    finally:
        server.terminate()
        server.wait(timeout=60)
    return 0


if __name__ == "__main__":
    sys.exit(main())
