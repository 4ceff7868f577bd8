'use strict';
// A small Node client for the rbplan planning service (rbplan.v1), on
// @grpc/grpc-js. The .proto files are loaded at run time from proto/ (or
// $RBPLAN_PROTO_DIR), so nothing is generated.
//
//   const { RbplanClient, sessionConfig } = require('./rbplan_client');
//   const client = new RbplanClient('127.0.0.1:50051');
//   const session = await client.createSession(sessionConfig({ particles: 100, seed: 7 }));
//   const plan = await client.plan(session.name, { maxIterations: 50 });
//
// Messages are plain objects with lowerCamelCase field names (as in proto3
// JSON), enums as their names, and 64-bit integers as decimal strings (a
// uint64 seed does not fit a JS number). Every call has a deadline and
// rejects with an RbplanError carrying the canonical status code.

const path = require('path');
const grpc = require('@grpc/grpc-js');
const protoLoader = require('@grpc/proto-loader');

const DEFAULT_TARGET = '127.0.0.1:50051';
const DEFAULT_PROTO_DIR = path.resolve(__dirname, '..', '..', 'proto');

const LOADER_OPTIONS = {
  keepCase: false,
  longs: String,
  enums: String,
  defaults: true,
  oneofs: true,
};

// Loads the contract; returns the rbplan.v1 and grpc.health.v1 namespaces.
function loadProtos(protoDir = process.env.RBPLAN_PROTO_DIR || DEFAULT_PROTO_DIR) {
  const definition = protoLoader.loadSync(
    ['rbplan/v1/planning_service.proto', 'grpc/health/v1/health.proto'],
    { ...LOADER_OPTIONS, includeDirs: [protoDir] });
  const loaded = grpc.loadPackageDefinition(definition);
  return { v1: loaded.rbplan.v1, health: loaded.grpc.health.v1 };
}

// grpc.status's numbers -> names ("NOT_FOUND", ...), as in every gRPC language.
const STATUS_NAMES = Object.fromEntries(
  Object.entries(grpc.status).map(([name, code]) => [code, name]));

class RbplanError extends Error {
  constructor(code, details, method = '') {
    const codeName = STATUS_NAMES[code] || 'UNKNOWN';
    super(`${codeName}: ${details}`);
    this.name = 'RbplanError';
    this.code = code;
    this.codeName = codeName;
    this.details = details;
    this.method = method;
  }

  static fromServiceError(error, method) {
    const code = typeof error.code === 'number' ? error.code : grpc.status.UNKNOWN;
    return new RbplanError(code, error.details || error.message || '', method);
  }
}

// A google.protobuf.Duration of `seconds`, kept to the nanosecond.
function duration(seconds) {
  const totalNanos = BigInt(Math.round(seconds * 1e9));
  const billion = 1000000000n;
  return { seconds: String(totalNanos / billion), nanos: Number(totalNanos % billion) };
}

function sessionName(idOrName) {
  return idOrName.startsWith('sessions/') ? idOrName : `sessions/${idOrName}`;
}

const FILTERS = { rbpf: 'FILTER_KIND_RBPF', sirpf: 'FILTER_KIND_SIRPF' };
const PLANNERS = {
  'rb-pomcpow': 'PLANNER_ALGORITHM_RB_POMCPOW',
  pomcpow: 'PLANNER_ALGORITHM_POMCPOW',
  'pomcpow-rb-sampled': 'PLANNER_ALGORITHM_POMCPOW_RB_SAMPLED',
  'rb-pomcp': 'PLANNER_ALGORITHM_RB_POMCP',
  pomcp: 'PLANNER_ALGORITHM_POMCP',
};
const ROLLOUT_POLICIES = {
  random: 'ROLLOUT_POLICY_RANDOM',
  heuristic: 'ROLLOUT_POLICY_HEURISTIC',
  guided: 'ROLLOUT_POLICY_GUIDED',
};
const LEAF_VALUES = {
  rollout: 'LEAF_VALUE_ROLLOUT',
  zero: 'LEAF_VALUE_ZERO',
  heuristic: 'LEAF_VALUE_HEURISTIC',
};

function lookup(table, what, value) {
  const found = table[String(value).toLowerCase().replace(/_/g, '-')];
  if (!found) throw new RbplanError(grpc.status.INVALID_ARGUMENT, `unknown ${what} "${value}"`);
  return found;
}

// The canonical localization problem with only the given fields set; the
// server fills in everything else (config.proto documents each default).
// rolloutPolicy: random, heuristic, guided; leafValue: rollout, zero,
// heuristic; plannerPreset: default or paper (checked by the server; the
// other planner fields override the preset's values).
function sessionConfig({ filterKind, particles, planner, iterations, budgetSeconds, threads,
  seed, rolloutPolicy, leafValue, conditionOnSurvival, plannerPreset } = {}) {
  const config = { localization: {}, filter: {}, planner: {} };
  if (filterKind !== undefined) config.filter.kind = lookup(FILTERS, 'filter kind', filterKind);
  if (particles !== undefined) config.filter.particles = particles;
  if (planner !== undefined) config.planner.algorithm = lookup(PLANNERS, 'planner', planner);
  if (iterations !== undefined) config.planner.maxIterations = iterations;
  if (budgetSeconds !== undefined) config.planner.defaultBudget = duration(budgetSeconds);
  if (threads !== undefined) config.planner.threads = threads;
  if (rolloutPolicy !== undefined) {
    config.planner.rolloutPolicy = lookup(ROLLOUT_POLICIES, 'rollout policy', rolloutPolicy);
  }
  if (leafValue !== undefined) config.planner.leafValue = lookup(LEAF_VALUES, 'leaf value', leafValue);
  if (conditionOnSurvival !== undefined) config.planner.conditionOnSurvival = conditionOnSurvival;
  if (plannerPreset !== undefined) config.planner.preset = plannerPreset;
  if (seed !== undefined) config.seed = String(seed);
  return config;
}

// The client side of the Run stream: one step in, one response out.
class RunStream {
  constructor(call) {
    this.call = call;
    this.waiting = [];   // resolvers of steps sent and not answered yet
    this.buffered = [];  // answers that came before anyone asked
    this.error = null;
    this.ended = false;
    this.stepCount = 0;
    this.session = null;
    this.firstPlan = null;
    call.on('data', (response) => {
      const next = this.waiting.shift();
      if (next) next.resolve(response); else this.buffered.push(response);
    });
    call.on('error', (error) => {
      this.error = RbplanError.fromServiceError(error, 'Run');
      for (const pending of this.waiting.splice(0)) pending.reject(this.error);
    });
    call.on('end', () => {
      this.ended = true;
      const closed = new RbplanError(grpc.status.INTERNAL,
        'the server closed the Run stream without answering', 'Run');
      for (const pending of this.waiting.splice(0)) pending.reject(this.error || closed);
    });
  }

  next() {
    if (this.buffered.length > 0) return Promise.resolve(this.buffered.shift());
    if (this.error) return Promise.reject(this.error);
    if (this.ended) {
      return Promise.reject(new RbplanError(grpc.status.FAILED_PRECONDITION,
        'the Run stream is closed', 'Run'));
    }
    return new Promise((resolve, reject) => this.waiting.push({ resolve, reject }));
  }

  async start(start) {
    this.call.write({ start });
    const first = await this.next();
    this.session = first.session;
    this.firstPlan = first.plan;
    this.stepCount = Number(first.session.step);
    return first;
  }

  // Reports the action taken and the observation; resolves to {update, plan}.
  async step(action, observation, { budgetSeconds, maxIterations, checkStep = true } = {}) {
    const step = { action, observation };
    if (checkStep) step.expectedStep = String(this.stepCount);
    if (budgetSeconds !== undefined) step.budget = duration(budgetSeconds);
    if (maxIterations !== undefined) step.maxIterations = String(maxIterations);
    if (this.error) throw this.error;
    this.call.write({ step });
    const response = await this.next();
    if (response.update) this.stepCount = Number(response.update.step);
    return response;
  }

  // Half-closes and waits for the server to end the stream.
  close() {
    if (this.ended || this.error) return Promise.resolve();
    return new Promise((resolve, reject) => {
      this.call.once('end', resolve);
      this.call.once('error', (error) => reject(RbplanError.fromServiceError(error, 'Run')));
      this.call.end();
    });
  }

  cancel() { this.call.cancel(); }
}

class RbplanClient {
  constructor(target = DEFAULT_TARGET, { defaultTimeoutMs = 30000, streamTimeoutMs = 3600000,
    token, protoDir, credentials } = {}) {
    const { v1, health } = loadProtos(protoDir);
    this.v1 = v1;
    const channelCredentials = credentials || grpc.credentials.createInsecure();
    const channelOptions = { 'grpc.max_receive_message_length': 64 << 20 };
    this.stub = new v1.PlanningService(target, channelCredentials, channelOptions);
    this.health = new health.Health(target, channelCredentials, channelOptions);
    this.defaultTimeoutMs = defaultTimeoutMs;
    this.streamTimeoutMs = streamTimeoutMs;
    this.token = token;
  }

  metadata() {
    const metadata = new grpc.Metadata();
    if (this.token) metadata.set('authorization', `Bearer ${this.token}`);
    return metadata;
  }

  unary(stub, method, request, timeoutMs) {
    const deadline = Date.now() + (timeoutMs === undefined ? this.defaultTimeoutMs : timeoutMs);
    return new Promise((resolve, reject) => {
      stub[method](request, this.metadata(), { deadline }, (error, response) => {
        if (error) reject(RbplanError.fromServiceError(error, method));
        else resolve(response);
      });
    });
  }

  waitForReady(timeoutMs) {
    return new Promise((resolve, reject) => {
      this.stub.waitForReady(Date.now() + timeoutMs, (error) => {
        if (error) reject(new RbplanError(grpc.status.DEADLINE_EXCEEDED, error.message));
        else resolve();
      });
    });
  }

  // Resolves to the ServingStatus name ("SERVING", ...).
  async checkHealth(service = '', { timeoutMs } = {}) {
    const response = await this.unary(this.health, 'Check', { service }, timeoutMs);
    return response.status;
  }

  createSession(config = sessionConfig(), { sessionId = '', timeoutMs } = {}) {
    return this.unary(this.stub, 'CreateSession', { sessionConfig: config, sessionId },
      timeoutMs);
  }

  getSession(name, { timeoutMs } = {}) {
    return this.unary(this.stub, 'GetSession', { name: sessionName(name) }, timeoutMs);
  }

  listSessions({ pageSize = 0, pageToken = '', timeoutMs } = {}) {
    return this.unary(this.stub, 'ListSessions', { pageSize, pageToken }, timeoutMs);
  }

  // Every page in name order, at most maxSessions sessions.
  async listAllSessions({ maxSessions = 100000, timeoutMs } = {}) {
    const sessions = [];
    let pageToken = '';
    while (sessions.length < maxSessions) {
      const page = await this.listSessions({ pageToken, timeoutMs });
      sessions.push(...page.sessions.slice(0, maxSessions - sessions.length));
      if (!page.nextPageToken || page.sessions.length === 0) break;
      pageToken = page.nextPageToken;
    }
    return sessions;
  }

  async deleteSession(name, { timeoutMs } = {}) {
    await this.unary(this.stub, 'DeleteSession', { name: sessionName(name) }, timeoutMs);
  }

  // One filter step; expectedStep (the session's step before it) makes retries safe.
  updateBelief(name, action, observation, expectedStep, { timeoutMs } = {}) {
    return this.unary(this.stub, 'UpdateBelief', {
      name: sessionName(name), action, observation, expectedStep: String(expectedStep),
    }, timeoutMs);
  }

  plan(name, { budgetSeconds, maxIterations, treeDepth, timeoutMs } = {}) {
    const request = { name: sessionName(name) };
    if (budgetSeconds !== undefined) request.budget = duration(budgetSeconds);
    if (maxIterations !== undefined) request.maxIterations = String(maxIterations);
    if (treeDepth !== undefined) request.treeDepth = treeDepth;
    return this.unary(this.stub, 'Plan', request, timeoutMs);
  }

  getBelief(name, { timeoutMs } = {}) {
    let full = sessionName(name);
    if (!full.endsWith('/belief')) full += '/belief';
    return this.unary(this.stub, 'GetBelief', { name: full }, timeoutMs);
  }

  // Opens a Run stream (start is a RunStart); resolves once the first
  // response (session and first plan) is in. The timeout covers the stream.
  async run(start, { timeoutMs } = {}) {
    const deadline = Date.now() + (timeoutMs === undefined ? this.streamTimeoutMs : timeoutMs);
    const stream = new RunStream(this.stub.Run(this.metadata(), { deadline }));
    try {
      await stream.start(start);
    } catch (error) {
      stream.cancel();
      throw error;
    }
    return stream;
  }

  close() {
    this.stub.close();
    this.health.close();
  }
}

module.exports = {
  DEFAULT_TARGET, RbplanClient, RbplanError, RunStream, duration, loadProtos, sessionConfig,
  sessionName,
};
