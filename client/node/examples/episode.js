#!/usr/bin/env node
'use strict';
// Plays one episode of the localization problem against an rbplan server.
//
// The script is the "world": it holds the true state (ξ, η, θ), applies each
// planned action with the scenario's control noise and reports the noisy
// range/bearing observation back (docs/ARCHITECTURE.md, The canonical
// scenario). Each step is
//   Plan -> apply the action in the world -> observe -> UpdateBelief(expectedStep)
// or, with --stream, the same loop over one Run stream.
//
//   node client/node/examples/episode.js --server 127.0.0.1:50051 --steps 20
//
// From the installed package (client/node/pack.sh, npm install the tarball):
//   node node_modules/rbplan-client/examples/episode.js --server 127.0.0.1:50051
//
// Over TLS: --tls-ca CA.pem (and --tls-cert/--tls-key for mutual TLS), or
// --tls for a server whose certificate the system's roots vouch for. With a
// token: --token TOKEN (or $RBPLAN_TOKEN).
//
// Prints one "step K: ..." line per step and a final "outcome: ..." line;
// exits non-zero with "error: CODE: message" when a call fails.

const path = require('path');
const { parseArgs } = require('util');
const { RbplanClient, RbplanError, duration, sessionConfig } =
  require(path.join(__dirname, '..', 'rbplan_client.js'));

// mulberry32: a small seeded generator, so that an episode can be replayed.
function makeRng(seed) {
  let state = seed >>> 0;
  const uniform = () => {
    state = (state + 0x6d2b79f5) >>> 0;
    let t = state;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
  // Box–Muller; 1 − u keeps the logarithm's argument in (0, 1].
  const gauss = (mean, stddev) => {
    const u = 1 - uniform();
    const v = uniform();
    return mean + stddev * Math.sqrt(-2 * Math.log(u)) * Math.cos(2 * Math.PI * v);
  };
  return { uniform, gauss };
}

// The angle in (−π, π], as the server's model wraps bearings.
function wrapAngle(angle) {
  let shifted = (Math.PI - angle) % (2 * Math.PI);
  if (shifted < 0) shifted += 2 * Math.PI;
  return Math.PI - shifted;
}

// The canonical problem's numbers, overridden by what the server reports in
// Session.config (which has every field set to the value in force).
function scenarioFrom(session) {
  const s = {
    dt: 1, landmarks: [[-10, 0], [0, -10], [5, 5], [-5, 5]],
    rangeNoiseVariance: 0.25, bearingNoiseVariance: 0.01,
    controlNoiseSpeedMean: 1, controlNoiseTurnRateMean: 1, controlNoiseVariance: 0.1,
    goal: { center: [0, 0], radius: 1 }, goalReward: 100,
    obstacles: [{ center: [-5, -5], radius: 2 }], obstacleReward: -100,
    stateCost: [0.01, 0.01, 0], actionCost: [0.01, 0.01], discount: 0.95,
    initialHeadingMean: Math.PI / 4, initialHeadingStddev: 0.2,
    initialPositionMean: [-10, -10], initialPositionCovariance: [1, 0, 1], maxSteps: 50,
  };
  const p = (session.config && session.config.localization) || {};
  const has = (field) => p[field] !== undefined && p[field] !== null;
  for (const field of ['dt', 'rangeNoiseVariance', 'bearingNoiseVariance',
    'controlNoiseSpeedMean', 'controlNoiseTurnRateMean', 'controlNoiseVariance', 'goalReward',
    'obstacleReward', 'discount', 'initialHeadingMean', 'initialHeadingStddev', 'maxSteps']) {
    if (has(field)) s[field] = Number(p[field]);
  }
  if (p.landmarks && p.landmarks.length > 0) s.landmarks = p.landmarks.map((l) => [l.x, l.y]);
  // Unset parts of a disc keep `into`'s values.
  const readDisc = (disc, into) => {
    if (disc.center) into.center = [disc.center.x, disc.center.y];
    if (disc.radius !== undefined && disc.radius !== null) into.radius = disc.radius;
    return into;
  };
  if (has('goal')) readDisc(p.goal, s.goal);
  // The server always sends the list (noObstacles when it is empty); an unset
  // entry field would be the canonical obstacle's.
  if (p.obstacles && p.obstacles.length > 0) {
    s.obstacles = p.obstacles.map((d) => readDisc(d, { center: [-5, -5], radius: 2 }));
  } else if (p.noObstacles) {
    s.obstacles = [];
  }
  if (has('initialPositionMean')) {
    s.initialPositionMean = [p.initialPositionMean.x, p.initialPositionMean.y];
  }
  if (has('initialPositionCovariance')) {
    const c = p.initialPositionCovariance;
    s.initialPositionCovariance = [c.xx, c.xy, c.yy];
  }
  const pick = (value, fallback) => (value === undefined || value === null ? fallback : value);
  if (has('stateCost')) {
    s.stateCost = [pick(p.stateCost.xi, 0.01), pick(p.stateCost.eta, 0.01),
      pick(p.stateCost.theta, 0)];
  }
  if (has('actionCost')) {
    s.actionCost = [pick(p.actionCost.speed, 0.01), pick(p.actionCost.turnRate, 0.01)];
  }
  return s;
}

class LocalizationWorld {
  constructor(scenario, rng) {
    this.s = scenario;
    this.rng = rng;
    // The true start is drawn from the initial belief (Cholesky of Σ).
    const [xx, xy, yy] = scenario.initialPositionCovariance;
    const l11 = Math.sqrt(xx);
    const l21 = xy / l11;
    const l22 = Math.sqrt(Math.max(yy - l21 * l21, 0));
    const z1 = rng.gauss(0, 1);
    const z2 = rng.gauss(0, 1);
    this.xi = scenario.initialPositionMean[0] + l11 * z1;
    this.eta = scenario.initialPositionMean[1] + l21 * z1 + l22 * z2;
    this.theta = rng.gauss(scenario.initialHeadingMean, scenario.initialHeadingStddev);
  }

  state() { return [this.xi, this.eta, this.theta]; }

  // Applies (v, ω) for dt; returns [reward, 'goal' | 'obstacle' | null].
  step(speed, turnRate) {
    const s = this.s;
    const sd = Math.sqrt(s.controlNoiseVariance);
    const wV = this.rng.gauss(s.controlNoiseSpeedMean, sd);
    const wOmega = this.rng.gauss(s.controlNoiseTurnRateMean, sd);
    // Position moves along the heading held during the step; it turns after.
    this.xi += s.dt * speed * wV * Math.cos(this.theta);
    this.eta += s.dt * speed * wV * Math.sin(this.theta);
    this.theta += s.dt * turnRate * wOmega;
    // The running reward −(s'ᵀΨs' + aᵀΦa) is charged on the state reached.
    const reward = -(s.stateCost[0] * this.xi ** 2 + s.stateCost[1] * this.eta ** 2 +
      s.stateCost[2] * this.theta ** 2 + s.actionCost[0] * speed ** 2 +
      s.actionCost[1] * turnRate ** 2);
    const inside = (disc) => Math.hypot(this.xi - disc.center[0], this.eta - disc.center[1]) <=
      disc.radius;
    // Obstacle first: where the discs overlap a collision is what happens.
    if (s.obstacles.some(inside)) return [reward + s.obstacleReward, 'obstacle'];
    if (inside(s.goal)) return [reward + s.goalReward, 'goal'];
    return [reward, null];
  }

  // (ρ1, φ1, …, ρJ, φJ) with noise; bearings relative to the heading.
  observe() {
    const observation = [];
    for (const [lx, ly] of this.s.landmarks) {
      const dx = lx - this.xi;
      const dy = ly - this.eta;
      const rho = Math.hypot(dx, dy) + this.rng.gauss(0, Math.sqrt(this.s.rangeNoiseVariance));
      const phi = Math.atan2(dy, dx) - this.theta +
        this.rng.gauss(0, Math.sqrt(this.s.bearingNoiseVariance));
      observation.push(rho, wrapAngle(phi));
    }
    return observation;
  }
}

const fmt = (values) => `(${values.map((v) => Number(v).toFixed(2)).join(', ')})`;

function reportStep(step, plan, world, update, reward) {
  console.log(`step ${step}: action ${plan.action} ${plan.actionName} ` +
    `${fmt(plan.actionParameters)} | true ${fmt(world.state())} | belief ` +
    `${fmt(update.belief.mean)} ESS ${update.normalizedEss.toFixed(2)} | reward ` +
    `${reward.toFixed(2)}`);
}

function reportOutcome(outcome, steps, total, name) {
  console.log(`outcome: ${outcome || 'timeout'} after ${steps} steps, discounted return ` +
    `${total.toFixed(2)}, session ${name}`);
}

async function unaryEpisode(client, config, args) {
  const session = await client.createSession(config);
  try {
    const scenario = scenarioFrom(session);
    const world = new LocalizationWorld(scenario, makeRng(args.seed));
    console.log(`session ${session.name}: start ${fmt(world.state())}, ` +
      `${session.actions.length} actions`);
    const steps = Math.min(args.steps, scenario.maxSteps);
    let expectedStep = Number(session.step);
    let total = 0;
    let discount = 1;
    let outcome = null;
    let step = 0;
    while (step < steps && !outcome) {
      step += 1;
      const plan = await client.plan(session.name,
        { budgetSeconds: args.budget, maxIterations: args.iterations });
      let reward;
      [reward, outcome] = world.step(plan.actionParameters[0], plan.actionParameters[1]);
      total += discount * reward;
      discount *= scenario.discount;
      const update = await client.updateBelief(session.name, plan.action, world.observe(),
        expectedStep);
      expectedStep = Number(update.step);
      reportStep(step, plan, world, update, reward);
    }
    reportOutcome(outcome, step, total, session.name);
  } finally {
    await client.deleteSession(session.name);
  }
}

async function streamEpisode(client, config, args) {
  const stream = await client.run({
    create: { sessionConfig: config }, budget: duration(args.budget),
    maxIterations: String(args.iterations), deleteOnClose: true,
  });
  try {
    const { session } = stream;
    const scenario = scenarioFrom(session);
    const world = new LocalizationWorld(scenario, makeRng(args.seed));
    console.log(`session ${session.name}: start ${fmt(world.state())}, ` +
      `${session.actions.length} actions (Run stream)`);
    const steps = Math.min(args.steps, scenario.maxSteps);
    let plan = stream.firstPlan;
    let total = 0;
    let discount = 1;
    let outcome = null;
    let step = 0;
    while (step < steps && !outcome) {
      step += 1;
      let reward;
      [reward, outcome] = world.step(plan.actionParameters[0], plan.actionParameters[1]);
      total += discount * reward;
      discount *= scenario.discount;
      const response = await stream.step(plan.action, world.observe(),
        { budgetSeconds: args.budget, maxIterations: args.iterations });
      reportStep(step, plan, world, response.update, reward);
      plan = response.plan;
    }
    reportOutcome(outcome, step, total, session.name);
    await stream.close();
  } catch (error) {
    stream.cancel();
    throw error;
  }
}

function parseCommandLine(argv) {
  const { values } = parseArgs({
    args: argv,
    options: {
      server: { type: 'string', default: '127.0.0.1:50051' },
      steps: { type: 'string', default: '50' },
      seed: { type: 'string', default: '1' },
      particles: { type: 'string' },
      iterations: { type: 'string', default: '50' },
      budget: { type: 'string', default: '1.0' },
      timeout: { type: 'string', default: '30' },
      'planner-preset': { type: 'string' },
      'rollout-policy': { type: 'string' },
      'leaf-value': { type: 'string' },
      'condition-on-survival': { type: 'string' },
      stream: { type: 'boolean', default: false },
      tls: { type: 'boolean', default: false },
      'tls-ca': { type: 'string' },
      'tls-cert': { type: 'string' },
      'tls-key': { type: 'string' },
      token: { type: 'string', default: process.env.RBPLAN_TOKEN },
      help: { type: 'boolean', default: false },
    },
  });
  if (values.help) {
    console.log('usage: episode.js [--server HOST:PORT] [--steps N] [--seed N] [--particles N]' +
      ' [--iterations N] [--budget SECONDS] [--timeout SECONDS] [--planner-preset default|paper]' +
      ' [--rollout-policy random|heuristic|guided] [--leaf-value rollout|zero|heuristic]' +
      ' [--condition-on-survival true|false] [--stream] [--tls] [--tls-ca PEM]' +
      ' [--tls-cert PEM --tls-key PEM] [--token TOKEN]');
    process.exit(0);
  }
  const integer = (name) => {
    const value = Number(values[name]);
    if (!Number.isInteger(value) || value <= 0) throw new Error(`--${name} must be a positive integer`);
    return value;
  };
  const positive = (name) => {
    const value = Number(values[name]);
    if (!(value > 0)) throw new Error(`--${name} must be > 0`);
    return value;
  };
  const survival = values['condition-on-survival'];
  if (survival !== undefined && survival !== 'true' && survival !== 'false') {
    throw new Error('--condition-on-survival must be true or false');
  }
  return {
    server: values.server,
    plannerPreset: values['planner-preset'],
    rolloutPolicy: values['rollout-policy'],
    leafValue: values['leaf-value'],
    conditionOnSurvival: survival === undefined ? undefined : survival === 'true',
    steps: integer('steps'),
    seed: integer('seed'),
    particles: values.particles === undefined ? undefined : integer('particles'),
    iterations: integer('iterations'),
    budget: positive('budget'),
    timeoutMs: positive('timeout') * 1000,
    stream: values.stream,
    tls: values.tls,
    tlsCa: values['tls-ca'],
    tlsCert: values['tls-cert'],
    tlsKey: values['tls-key'],
    token: values.token,
  };
}

async function main() {
  let args;
  try {
    args = parseCommandLine(process.argv.slice(2));
  } catch (error) {
    console.error(`error: ${error.message}`);
    return 2;
  }
  let client;
  let config;
  try {
    client = new RbplanClient(args.server, { defaultTimeoutMs: args.timeoutMs, tls: args.tls,
      tlsCa: args.tlsCa, tlsCert: args.tlsCert, tlsKey: args.tlsKey, token: args.token });
    config = sessionConfig({ particles: args.particles, iterations: args.iterations,
      budgetSeconds: args.budget, seed: args.seed, plannerPreset: args.plannerPreset,
      rolloutPolicy: args.rolloutPolicy, leafValue: args.leafValue,
      conditionOnSurvival: args.conditionOnSurvival });
  } catch (error) {
    if (client) client.close();
    console.error(`error: ${error.message}`);
    return 2;
  }
  try {
    const info = await client.getServerInfo();
    console.log(`server ${info.version} (${info.apiPackage})`);
    if (args.stream) await streamEpisode(client, config, args);
    else await unaryEpisode(client, config, args);
    return 0;
  } catch (error) {
    if (error instanceof RbplanError) console.error(`error: ${error.codeName}: ${error.details}`);
    else console.error(`error: ${error.stack || error}`);
    return 1;
  } finally {
    client.close();
  }
}

main().then((code) => { process.exitCode = code; });
