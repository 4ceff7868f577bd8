#!/usr/bin/python3
"""Plays one episode of the localization problem against an rbplan server.

The script is the "world": it holds the true state (ξ, η, θ), applies each
action the server plans with the scenario's control noise, and reports the
noisy range/bearing observation back (docs/ARCHITECTURE.md, The canonical
scenario). Each step is

    Plan -> apply the action in the world -> observe -> UpdateBelief(expected_step)

or, with --stream, the same loop over one Run stream.

    RBPLAN_PYTHON_STUBS=build/client/python /usr/bin/python3 \\
        client/python/examples/episode.py --server 127.0.0.1:50051 --steps 20

or, with the package installed (pip install client/python, docs/CLIENTS.md),
without --stubs: venv/bin/python client/python/examples/episode.py ...

Over TLS: --tls-ca CA.pem (and --tls-cert/--tls-key for mutual TLS), or --tls
for a server whose certificate the system's roots vouch for. With a token:
--token TOKEN (or $RBPLAN_TOKEN).

Prints one "step K: ..." line per step and a final "outcome: ..." line; exits
non-zero with "error: CODE: message" when a call fails.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import random
import sys
from typing import List, Optional, Sequence, Tuple

Point = Tuple[float, float]


def wrap_angle(angle: float) -> float:
    """The angle in (−π, π], as the server's model wraps bearings."""
    shifted = math.fmod(math.pi - angle, 2.0 * math.pi)
    if shifted < 0.0:
        shifted += 2.0 * math.pi
    return math.pi - shifted


@dataclasses.dataclass
class Scenario:
    """The numbers of the world; the defaults are the canonical problem's."""
    dt: float = 1.0
    landmarks: List[Point] = dataclasses.field(
        default_factory=lambda: [(-10.0, 0.0), (0.0, -10.0), (5.0, 5.0), (-5.0, 5.0)])
    range_noise_variance: float = 0.25
    bearing_noise_variance: float = 0.01
    control_noise_speed_mean: float = 1.0
    control_noise_turn_rate_mean: float = 1.0
    control_noise_variance: float = 0.1
    goal_center: Point = (0.0, 0.0)
    goal_radius: float = 1.0
    goal_reward: float = 100.0
    # (centre, radius) of each obstacle disc.
    obstacles: List[Tuple[Point, float]] = dataclasses.field(
        default_factory=lambda: [((-5.0, -5.0), 2.0)])
    obstacle_reward: float = -100.0
    state_cost: Tuple[float, float, float] = (0.01, 0.01, 0.0)
    action_cost: Tuple[float, float] = (0.01, 0.01)
    discount: float = 0.95
    initial_heading_mean: float = math.pi / 4.0
    initial_heading_stddev: float = 0.2
    initial_position_mean: Point = (-10.0, -10.0)
    # Row-major 2×2 covariance (xx, xy, yy).
    initial_position_covariance: Tuple[float, float, float] = (1.0, 0.0, 1.0)
    max_steps: int = 50

    @classmethod
    def from_session(cls, session) -> "Scenario":
        """The scenario in force on the server (Session.config has every field
        set); fields it leaves out keep the canonical values."""
        scenario = cls()
        proto = session.config.localization
        for name in ("dt", "range_noise_variance", "bearing_noise_variance",
                     "control_noise_speed_mean", "control_noise_turn_rate_mean",
                     "control_noise_variance", "goal_reward", "obstacle_reward", "discount",
                     "initial_heading_mean", "initial_heading_stddev", "max_steps"):
            if proto.HasField(name):
                setattr(scenario, name, getattr(proto, name))
        if proto.landmarks:
            scenario.landmarks = [(p.x, p.y) for p in proto.landmarks]
        if proto.HasField("goal"):
            scenario.goal_center = (proto.goal.center.x, proto.goal.center.y)
            if proto.goal.HasField("radius"):
                scenario.goal_radius = proto.goal.radius
        # The server always sends the list (no_obstacles when it is empty);
        # an unset entry field would be the canonical obstacle's.
        if proto.obstacles:
            scenario.obstacles = [
                ((d.center.x, d.center.y) if d.HasField("center") else (-5.0, -5.0),
                 d.radius if d.HasField("radius") else 2.0) for d in proto.obstacles]
        elif proto.no_obstacles:
            scenario.obstacles = []
        if proto.HasField("initial_position_mean"):
            scenario.initial_position_mean = (proto.initial_position_mean.x,
                                              proto.initial_position_mean.y)
        if proto.HasField("initial_position_covariance"):
            c = proto.initial_position_covariance
            scenario.initial_position_covariance = (c.xx, c.xy, c.yy)
        if proto.HasField("state_cost"):
            c = proto.state_cost
            scenario.state_cost = (c.xi if c.HasField("xi") else 0.01,
                                   c.eta if c.HasField("eta") else 0.01,
                                   c.theta if c.HasField("theta") else 0.0)
        if proto.HasField("action_cost"):
            c = proto.action_cost
            scenario.action_cost = (c.speed if c.HasField("speed") else 0.01,
                                    c.turn_rate if c.HasField("turn_rate") else 0.01)
        return scenario


class LocalizationWorld:
    """The true state and its dynamics (docs/ARCHITECTURE.md, The canonical scenario),
    as the server models it."""

    def __init__(self, scenario: Scenario, rng: random.Random):
        self.scenario = scenario
        self.rng = rng
        # The true start is drawn from the initial belief: θ ~ N(mean, sd²),
        # (ξ, η) ~ N(mean, Σ) through Σ's Cholesky factor.
        xx, xy, yy = scenario.initial_position_covariance
        l11 = math.sqrt(xx)
        l21 = xy / l11
        l22 = math.sqrt(max(yy - l21 * l21, 0.0))
        z1, z2 = rng.gauss(0.0, 1.0), rng.gauss(0.0, 1.0)
        self.xi = scenario.initial_position_mean[0] + l11 * z1
        self.eta = scenario.initial_position_mean[1] + l21 * z1 + l22 * z2
        self.theta = rng.gauss(scenario.initial_heading_mean, scenario.initial_heading_stddev)

    def state(self) -> Tuple[float, float, float]:
        return (self.xi, self.eta, self.theta)

    @staticmethod
    def _inside(point: Point, center: Point, radius: float) -> bool:
        return math.hypot(point[0] - center[0], point[1] - center[1]) <= radius

    def step(self, speed: float, turn_rate: float) -> Tuple[float, Optional[str]]:
        """Applies (v, ω) for dt; returns the reward and "goal"/"obstacle" or None."""
        s = self.scenario
        sd = math.sqrt(s.control_noise_variance)
        w_v = self.rng.gauss(s.control_noise_speed_mean, sd)
        w_omega = self.rng.gauss(s.control_noise_turn_rate_mean, sd)
        # The position moves along the heading held during the step; the
        # heading turns after (the same order as the model's exact predict).
        self.xi += s.dt * speed * w_v * math.cos(self.theta)
        self.eta += s.dt * speed * w_v * math.sin(self.theta)
        self.theta += s.dt * turn_rate * w_omega
        # The running reward −(s'ᵀΨs' + aᵀΦa) is charged on the state reached.
        reward = -(s.state_cost[0] * self.xi ** 2 + s.state_cost[1] * self.eta ** 2 +
                   s.state_cost[2] * self.theta ** 2 + s.action_cost[0] * speed ** 2 +
                   s.action_cost[1] * turn_rate ** 2)
        position = (self.xi, self.eta)
        # Obstacle first: where the discs overlap a collision is what happens.
        if any(self._inside(position, center, radius) for center, radius in s.obstacles):
            return reward + s.obstacle_reward, "obstacle"
        if self._inside(position, s.goal_center, s.goal_radius):
            return reward + s.goal_reward, "goal"
        return reward, None

    def observe(self) -> List[float]:
        """(ρ1, φ1, …, ρJ, φJ) with noise; bearings relative to the heading."""
        s = self.scenario
        observation: List[float] = []
        for lx, ly in s.landmarks:
            dx, dy = lx - self.xi, ly - self.eta
            rho = math.hypot(dx, dy) + self.rng.gauss(0.0, math.sqrt(s.range_noise_variance))
            phi = math.atan2(dy, dx) - self.theta + self.rng.gauss(
                0.0, math.sqrt(s.bearing_noise_variance))
            observation.extend((rho, wrap_angle(phi)))
        return observation


def fmt(values: Sequence[float]) -> str:
    return "(" + ", ".join(f"{v:.2f}" for v in values) + ")"


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--server", default="127.0.0.1:50051", help="host:port of rbplan-server")
    parser.add_argument("--steps", type=int, default=50, help="at most this many steps")
    parser.add_argument("--stubs", default=os.environ.get("RBPLAN_PYTHON_STUBS"),
                        help="folder of the generated Python stubs "
                             "(default: $RBPLAN_PYTHON_STUBS)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the world and the session")
    parser.add_argument("--particles", type=int, default=None, help="filter particles")
    parser.add_argument("--iterations", type=int, default=50, help="iteration cap per plan")
    parser.add_argument("--budget", type=float, default=1.0, help="time budget per plan, s")
    parser.add_argument("--timeout", type=float, default=30.0, help="deadline per call, s")
    parser.add_argument("--planner-preset", default=None,
                        help="planner preset: default or paper (the flags below override it)")
    parser.add_argument("--rollout-policy", default=None, choices=("random", "heuristic", "guided"),
                        help="rollout policy (default: the server's)")
    parser.add_argument("--leaf-value", default=None, choices=("rollout", "zero", "heuristic"),
                        help="how a new tree leaf is valued (default: the server's)")
    parser.add_argument("--condition-on-survival", default=None, choices=("true", "false"),
                        help="continue a step that may end the episode with the surviving mass")
    parser.add_argument("--stream", action="store_true",
                        help="use one Run stream instead of unary Plan/UpdateBelief calls")
    parser.add_argument("--tls", action="store_true",
                        help="connect with TLS, checking the server's certificate against the "
                             "system's roots (or --tls-ca); implied by the flags below")
    parser.add_argument("--tls-ca", default=None,
                        help="TLS: the CA bundle (PEM) the server's certificate must chain to")
    parser.add_argument("--tls-cert", default=None,
                        help="mutual TLS: this client's certificate chain (PEM), with --tls-key")
    parser.add_argument("--tls-key", default=None,
                        help="mutual TLS: the private key (PEM) of --tls-cert")
    parser.add_argument("--token", default=os.environ.get("RBPLAN_TOKEN"),
                        help="bearer token for a server with --auth-tokens "
                             "(default: $RBPLAN_TOKEN)")
    args = parser.parse_args(argv)
    if args.steps <= 0:
        parser.error("--steps must be > 0")
    return args


def main(argv: Sequence[str]) -> int:
    args = parse_args(argv)
    if args.stubs:
        # In a checkout: rbplan_client sits one folder up, the stubs are
        # wherever the build put them.
        sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
        os.environ["RBPLAN_PYTHON_STUBS"] = args.stubs
        import rbplan_client as rb  # after the paths are set
    else:
        import rbplan as rb  # the installed package (pip install client/python)

    survival = None if args.condition_on_survival is None else args.condition_on_survival == "true"
    config = rb.session_config(particles=args.particles, iterations=args.iterations,
                               budget=args.budget, seed=args.seed,
                               planner_preset=args.planner_preset,
                               rollout_policy=args.rollout_policy, leaf_value=args.leaf_value,
                               condition_on_survival=survival)
    try:
        client = rb.RbplanClient(args.server, default_timeout=args.timeout, tls=args.tls,
                                 tls_ca=args.tls_ca, tls_cert=args.tls_cert,
                                 tls_key=args.tls_key, token=args.token)
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    try:
        with client:
            info = client.get_server_info()
            print(f"server {info.version} ({info.api_package})", flush=True)
            if args.stream:
                return run_stream_episode(rb, client, config, args)
            return run_unary_episode(client, config, args)
    except rb.RbplanError as error:
        print(f"error: {error.code_name}: {error.message}", file=sys.stderr)
        return 1


def report_step(step: int, plan, world: LocalizationWorld, update, reward: float) -> None:
    print(f"step {step}: action {plan.action} {plan.action_name} {fmt(plan.action_parameters)}"
          f" | true {fmt(world.state())} | belief {fmt(update.belief.mean)}"
          f" ESS {update.normalized_ess:.2f} | reward {reward:.2f}", flush=True)


def report_outcome(outcome: Optional[str], steps: int, total: float, name: str) -> None:
    print(f"outcome: {outcome or 'timeout'} after {steps} steps,"
          f" discounted return {total:.2f}, session {name}", flush=True)


def run_unary_episode(client, config, args) -> int:
    session = client.create_session(config)
    try:
        scenario = Scenario.from_session(session)
        world = LocalizationWorld(scenario, random.Random(args.seed))
        print(f"session {session.name}: start {fmt(world.state())}, "
              f"{len(session.actions)} actions", flush=True)
        steps = min(args.steps, scenario.max_steps)
        expected_step = session.step
        total, discount, outcome, step = 0.0, 1.0, None, 0
        for step in range(1, steps + 1):
            plan = client.plan(session.name, budget=args.budget, max_iterations=args.iterations)
            speed, turn_rate = plan.action_parameters[0], plan.action_parameters[1]
            reward, outcome = world.step(speed, turn_rate)
            total += discount * reward
            discount *= scenario.discount
            update = client.update_belief(session.name, plan.action, world.observe(),
                                          expected_step=expected_step)
            expected_step = update.step
            report_step(step, plan, world, update, reward)
            if outcome:
                break
        report_outcome(outcome, step, total, session.name)
        return 0
    finally:
        client.delete_session(session.name)


def run_stream_episode(rb, client, config, args) -> int:
    start = rb.pb.RunStart(create=rb.pb.CreateSessionRequest(session_config=config),
                           budget=rb.duration(args.budget), max_iterations=args.iterations,
                           delete_on_close=True)
    with client.run(start) as stream:
        session = stream.session
        scenario = Scenario.from_session(session)
        world = LocalizationWorld(scenario, random.Random(args.seed))
        print(f"session {session.name}: start {fmt(world.state())}, "
              f"{len(session.actions)} actions (Run stream)", flush=True)
        steps = min(args.steps, scenario.max_steps)
        plan = stream.first_plan
        total, discount, outcome, step = 0.0, 1.0, None, 0
        for step in range(1, steps + 1):
            reward, outcome = world.step(plan.action_parameters[0], plan.action_parameters[1])
            total += discount * reward
            discount *= scenario.discount
            response = stream.step(plan.action, world.observe(), budget=args.budget,
                                   max_iterations=args.iterations)
            report_step(step, plan, world, response.update, reward)
            plan = response.plan
            if outcome:
                break
        report_outcome(outcome, step, total, session.name)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
