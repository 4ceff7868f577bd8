'use strict';
// A small Node client for the rbplan planning service (rbplan.v1), on
// @grpc/grpc-js. The .proto files are loaded at run time (from the package's
// own proto/ once installed, the repository's proto/ in a checkout, or
// $RBPLAN_PROTO_DIR), so nothing is generated.
//
//   const { RbplanClient, sessionConfig } = require('./rbplan_client');
//   const client = new RbplanClient('127.0.0.1:50051');
//   const session = await client.createSession(sessionConfig({ particles: 100, seed: 7 }));
//   // or a model served by name (e.g. a plug-in), with its parameters:
//   // sessionConfig({ model: 'light-dark', parameters: { dimension: 3 }, particles: 100 })
//   const plan = await client.plan(session.name, { maxIterations: 50 });
//
// Messages are plain objects with lowerCamelCase field names (as in proto3
// JSON), enums as their names, and 64-bit integers as decimal strings (a
// uint64 seed does not fit a JS number). Every call has a deadline and
// rejects with an RbplanError carrying the canonical status code. Every
// message of a Run stream has one too (stepTimeoutMs): a step not answered in
// time cancels the stream and rejects with DEADLINE_EXCEEDED naming the step.
// The channel pings the server while calls are in flight (keepalive, see
// channelOptions), so a dead connection fails the calls instead of hanging
// them.
//
// TLS (docs/CLIENTS.md): new RbplanClient(target, { tlsCa: 'ca.pem' }) checks
// the server's certificate against that CA bundle; { tls: true } against the
// system's roots; tlsCert and tlsKey (both or neither) add this client's
// certificate for a server that asks for one (mutual TLS). Without any of
// them the channel is plaintext.

const fs = require('fs');
const path = require('path');
const grpc = require('@grpc/grpc-js');
const protoLoader = require('@grpc/proto-loader');

const DEFAULT_TARGET = '127.0.0.1:50051';
// This package's version, the project's (the versions.consistent test keeps
// package.json equal to project(rbplan VERSION) in CMakeLists.txt).
const { version: VERSION } = require('./package.json');
// The request header naming the session a call is about ("sessions/{id}"),
// sent with every call on a session so that a proxy in front of several
// replicas can keep one session on one replica (docs/SCALING.md).
const SESSION_HEADER = 'x-rbplan-session';
// The package made by client/node/pack.sh carries the contract in proto/;
// a checkout has it two folders up.
const DEFAULT_PROTO_DIR = fs.existsSync(path.join(__dirname, 'proto', 'rbplan', 'v1'))
  ? path.join(__dirname, 'proto')
  : path.resolve(__dirname, '..', '..', 'proto');

// Keepalive (docs/CLIENTS.md): a ping every 30 s while calls are in flight,
// none without calls, and the connection dropped when a ping is not
// acknowledged within 10 s. (grpc-js has no grpc.http2.max_pings_without_data:
// it pings every 30 s for as long as a call is open, so a stream the server
// sends nothing on for 2 minutes collects ping strikes on a server with
// default enforcement; the server's keepalive flags are meant to match.)
const KEEPALIVE_TIME_MS = 30000;
const KEEPALIVE_TIMEOUT_MS = 10000;
// Longest wait between two reconnection attempts (gRPC's default: 120 s).
const MAX_RECONNECT_BACKOFF_MS = 10000;

// The @grpc/grpc-js channel options RbplanClient builds its stubs with;
// keepaliveTimeMs 0 turns keepalive off.
function channelOptions({ maxReceiveMessageBytes = 64 << 20, keepaliveTimeMs = KEEPALIVE_TIME_MS,
  keepaliveTimeoutMs = KEEPALIVE_TIMEOUT_MS } = {}) {
  const options = {
    'grpc.max_receive_message_length': maxReceiveMessageBytes,
    'grpc.max_reconnect_backoff_ms': MAX_RECONNECT_BACKOFF_MS,
  };
  if (keepaliveTimeMs > 0) {
    options['grpc.keepalive_time_ms'] = keepaliveTimeMs;
    options['grpc.keepalive_timeout_ms'] = keepaliveTimeoutMs;
    options['grpc.keepalive_permit_without_calls'] = 0;
  }
  return options;
}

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

// The observation fields of an UpdateBeliefRequest or RunStep: values, or a
// search_rescue landmark observation ({ readings, detections }).
function observationFields(observation) {
  if (Array.isArray(observation) || ArrayBuffer.isView(observation)) {
    return { observation: Array.from(observation) };
  }
  return {
    landmarkObservation: {
      readings: observation.readings || [], detections: observation.detections || [],
    },
  };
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

// The bytes of the PEM file `file`; RbplanError(INVALID_ARGUMENT) naming
// `option` when it cannot be read or is not PEM.
function readPem(option, file) {
  if (typeof file !== 'string' || file === '') {
    throw new RbplanError(grpc.status.INVALID_ARGUMENT,
      `${option}: expected the path of a PEM file, got ${JSON.stringify(file)}`);
  }
  let data;
  try {
    data = fs.readFileSync(file);
  } catch (error) {
    throw new RbplanError(grpc.status.INVALID_ARGUMENT,
      `${option}: cannot read "${file}": ${error.code || error.message}`);
  }
  if (!data.includes('-----BEGIN ')) {
    throw new RbplanError(grpc.status.INVALID_ARGUMENT,
      `${option}: "${file}" is not a PEM file (no -----BEGIN line)`);
  }
  return data;
}

// TLS channel credentials from PEM files, read now; null (plaintext) when no
// option asks for TLS. tlsCa: the CA bundle the server's certificate must
// chain to (unset: the system's roots); tlsCert and tlsKey, both or neither:
// this client's certificate chain and private key (mutual TLS); tls: true
// turns TLS on with the system's roots (any file implies it). Throws
// RbplanError(INVALID_ARGUMENT) naming the option when a file cannot be used
// or only one of tlsCert and tlsKey is given. null and undefined are unset.
function tlsCredentials({ tlsCa, tlsCert, tlsKey, tls = false } = {}) {
  if ((tlsCert == null) !== (tlsKey == null)) {
    throw new RbplanError(grpc.status.INVALID_ARGUMENT, tlsCert == null
      ? 'tlsKey: needs tlsCert (its certificate)'
      : 'tlsCert: needs tlsKey (its private key)');
  }
  if (!tls && tlsCa == null && tlsCert == null) return null;
  const ca = tlsCa == null ? null : readPem('tlsCa', tlsCa);
  const cert = tlsCert == null ? null : readPem('tlsCert', tlsCert);
  const key = tlsKey == null ? null : readPem('tlsKey', tlsKey);
  return grpc.credentials.createSsl(ca, key, cert);
}

// A google.protobuf.Struct in the loader's object form ({ fields: { key:
// { numberValue: 3 } } }) from a plain object of numbers, booleans,
// strings, null, arrays and objects; the form a NamedScenario's parameters
// take on the wire (grpc-js does not read plain JSON objects for a Struct).
function toStruct(object) {
  const fields = {};
  for (const [key, value] of Object.entries(object || {})) fields[key] = toValue(value);
  return { fields };
}

function toValue(value) {
  if (value === null || value === undefined) return { nullValue: 'NULL_VALUE' };
  if (typeof value === 'number') return { numberValue: value };
  if (typeof value === 'boolean') return { boolValue: value };
  if (typeof value === 'string') return { stringValue: value };
  if (Array.isArray(value)) return { listValue: { values: value.map(toValue) } };
  return { structValue: toStruct(value) };
}

// The plain object of a Struct as a response carries it (e.g.
// session.config.named.parameters): { dimension: 3, light: 5, ... }.
function fromStruct(struct) {
  const object = {};
  for (const [key, value] of Object.entries((struct && struct.fields) || {})) {
    object[key] = fromValue(value);
  }
  return object;
}

function fromValue(value) {
  switch (value.kind) {
    case 'numberValue': return value.numberValue;
    case 'boolValue': return value.boolValue;
    case 'stringValue': return value.stringValue;
    case 'listValue': return (value.listValue.values || []).map(fromValue);
    case 'structValue': return fromStruct(value.structValue);
    default: return null;
  }
}

// The canonical localization problem with only the given fields set; the
// server fills in everything else (config.proto documents each default).
// rolloutPolicy: random, heuristic, guided; leafValue: rollout, zero,
// heuristic; plannerPreset: default or paper (checked by the server; the
// other planner fields override the preset's values).
//
// model names a model served by name instead (listModels' scenarioField
// "named", e.g. a plug-in such as 'light-dark'): the scenario is then
// SessionConfig.named with parameters (a plain object of numbers, the
// model's ModelParameter names) as NamedScenario.parameters; unset ones take
// the model's defaults and the server checks them against its schema
// (INVALID_ARGUMENT naming session_config.named.parameters.NAME). parameters
// without model throws RbplanError(INVALID_ARGUMENT).
function sessionConfig({ filterKind, particles, planner, iterations, budgetSeconds, threads,
  seed, rolloutPolicy, leafValue, conditionOnSurvival, plannerPreset, model,
  parameters } = {}) {
  let config;
  if (model !== undefined) {
    config = { named: { model, parameters: toStruct(parameters) }, filter: {}, planner: {} };
  } else if (parameters !== undefined) {
    throw new RbplanError(grpc.status.INVALID_ARGUMENT,
      'parameters: only a model served by name (model) takes parameters');
  } else {
    config = { localization: {}, filter: {}, planner: {} };
  }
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

// The client side of the Run stream: one step in, one response out. Each
// answer must come within stepTimeoutMs (0: only the stream's deadline);
// if not, the stream is cancelled and the step rejects with
// DEADLINE_EXCEEDED. The step may or may not have been applied: send it
// again with the same expectedStep on a new stream (start { name }), and the
// server replays an applied step instead of applying it twice.
class RunStream {
  constructor(call, { stepTimeoutMs = 0 } = {}) {
    this.call = call;
    this.stepTimeoutMs = stepTimeoutMs;
    this.waiting = [];   // resolvers of steps sent and not answered yet
    this.buffered = [];  // answers that came before anyone asked
    this.error = null;
    this.ended = false;
    this.stepCount = 0;
    this.session = null;
    this.firstPlan = null;
    call.on('data', (response) => {
      const next = this.waiting.shift();
      if (next) {
        clearTimeout(next.timer);
        next.resolve(response);
      } else {
        this.buffered.push(response);
      }
    });
    call.on('error', (error) => {
      // After the watchdog cancelled the call, its error stays the stream's.
      if (!this.error) this.error = RbplanError.fromServiceError(error, 'Run');
      this.rejectWaiting(this.error);
    });
    call.on('end', () => {
      this.ended = true;
      const closed = new RbplanError(grpc.status.INTERNAL,
        'the server closed the Run stream without answering', 'Run');
      this.rejectWaiting(this.error || closed);
    });
  }

  rejectWaiting(error) {
    for (const pending of this.waiting.splice(0)) {
      clearTimeout(pending.timer);
      pending.reject(error);
    }
  }

  next(what, timeoutMs) {
    if (this.buffered.length > 0) return Promise.resolve(this.buffered.shift());
    if (this.error) return Promise.reject(this.error);
    if (this.ended) {
      return Promise.reject(new RbplanError(grpc.status.FAILED_PRECONDITION,
        'the Run stream is closed', 'Run'));
    }
    return new Promise((resolve, reject) => {
      const pending = { resolve, reject, timer: null };
      if (timeoutMs > 0) {
        // The watchdog: no answer in time cancels the whole stream.
        pending.timer = setTimeout(() => {
          this.error = new RbplanError(grpc.status.DEADLINE_EXCEEDED,
            `${what}: no answer within ${timeoutMs} ms (the step deadline); the Run stream was `
            + 'cancelled', 'Run');
          this.rejectWaiting(this.error);
          this.call.cancel();
        }, timeoutMs);
      }
      this.waiting.push(pending);
    });
  }

  async start(start) {
    this.call.write({ start });
    const first = await this.next('Run(start)', this.stepTimeoutMs);
    this.session = first.session;
    this.firstPlan = first.plan;
    this.stepCount = Number(first.session.step);
    return first;
  }

  // Reports the action taken and the observation; resolves to {update, plan}.
  // expectedStep is sent when checkStep (default: stepCount; give the step a
  // resent step was first sent with). timeoutMs bounds this step's answer
  // (default: the stream's stepTimeoutMs).
  async step(action, observation, { budgetSeconds, maxIterations, checkStep = true, expectedStep,
    timeoutMs } = {}) {
    const step = { action, ...observationFields(observation) };
    const expected = expectedStep === undefined ? this.stepCount : Number(expectedStep);
    if (checkStep) step.expectedStep = String(expected);
    if (budgetSeconds !== undefined) step.budget = duration(budgetSeconds);
    if (maxIterations !== undefined) step.maxIterations = String(maxIterations);
    if (this.error) throw this.error;
    this.call.write({ step });
    const what = checkStep
      ? `Run(step ${expected + 1}, expectedStep ${expected})`
      : `Run(step ${this.stepCount + 1})`;
    const response = await this.next(what, timeoutMs === undefined ? this.stepTimeoutMs : timeoutMs);
    if (response.update) this.stepCount = Number(response.update.step);
    return response;
  }

  // Half-closes and waits (at most the step deadline) for the server to end
  // the stream.
  close() {
    if (this.ended || this.error) return Promise.resolve();
    return new Promise((resolve, reject) => {
      let timer = null;
      if (this.stepTimeoutMs > 0) {
        timer = setTimeout(() => {
          this.error = new RbplanError(grpc.status.DEADLINE_EXCEEDED,
            `Run(close): the stream did not end within ${this.stepTimeoutMs} ms (the step `
            + 'deadline); it was cancelled', 'Run');
          this.call.cancel();
          reject(this.error);
        }, this.stepTimeoutMs);
      }
      this.call.once('end', () => { clearTimeout(timer); resolve(); });
      this.call.once('error', (error) => {
        clearTimeout(timer);
        reject(this.error || RbplanError.fromServiceError(error, 'Run'));
      });
      this.call.end();
    });
  }

  cancel() { this.call.cancel(); }
}

class RbplanClient {
  constructor(target = DEFAULT_TARGET, { defaultTimeoutMs = 30000, streamTimeoutMs = 3600000,
    stepTimeoutMs = 30000, token, protoDir, credentials, keepaliveTimeMs = KEEPALIVE_TIME_MS,
    keepaliveTimeoutMs = KEEPALIVE_TIMEOUT_MS, tlsCa, tlsCert, tlsKey, tls = false } = {}) {
    // tlsCa, tlsCert, tlsKey, tls: see tlsCredentials(); none of them: plaintext.
    const tlsAsked = tls || tlsCa != null || tlsCert != null || tlsKey != null;
    if (credentials && tlsAsked) {
      throw new RbplanError(grpc.status.INVALID_ARGUMENT,
        'credentials: the tls options cannot apply to credentials given ready-made; build them '
        + 'with tlsCredentials()');
    }
    const channelCredentials = credentials
      || tlsCredentials({ tlsCa, tlsCert, tlsKey, tls })
      || grpc.credentials.createInsecure();
    const { v1, health } = loadProtos(protoDir);
    this.v1 = v1;
    // What the stubs' channels are built with.
    this.channelOptions = channelOptions({ keepaliveTimeMs, keepaliveTimeoutMs });
    this.stub = new v1.PlanningService(target, channelCredentials, this.channelOptions);
    this.health = new health.Health(target, channelCredentials, this.channelOptions);
    this.defaultTimeoutMs = defaultTimeoutMs;
    this.streamTimeoutMs = streamTimeoutMs;
    this.stepTimeoutMs = stepTimeoutMs;
    this.token = token;
  }

  // The call's metadata, with SESSION_HEADER naming `session` when there is
  // one (a belief's name routes as its session's).
  metadata(session = '') {
    const metadata = new grpc.Metadata();
    if (this.token) metadata.set('authorization', `Bearer ${this.token}`);
    if (session) metadata.set(SESSION_HEADER, session.replace(/\/belief$/, ''));
    return metadata;
  }

  unary(stub, method, request, timeoutMs, session = '') {
    const deadline = Date.now() + (timeoutMs === undefined ? this.defaultTimeoutMs : timeoutMs);
    return new Promise((resolve, reject) => {
      stub[method](request, this.metadata(session), { deadline }, (error, response) => {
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

  // The server's version and API package: { version: '0.1.0', apiPackage: 'rbplan.v1' }.
  getServerInfo({ timeoutMs } = {}) {
    return this.unary(this.stub, 'GetServerInfo', {}, timeoutMs);
  }

  // Resolves to the served models in name order, each { name, version, source,
  // scenarioField, description, sampledStateDim, analyticStateDim,
  // observationDim, actionNames, parameters }. scenarioField is the proto
  // field's name ("search_rescue"); a config object here spells it in
  // lowerCamelCase (searchRescue).
  async listModels({ timeoutMs } = {}) {
    const response = await this.unary(this.stub, 'ListModels', {}, timeoutMs);
    return response.models;
  }

  createSession(config = sessionConfig(), { sessionId = '', timeoutMs } = {}) {
    return this.unary(this.stub, 'CreateSession', { sessionConfig: config, sessionId },
      timeoutMs, sessionId ? sessionName(sessionId) : '');
  }

  getSession(name, { timeoutMs } = {}) {
    return this.unary(this.stub, 'GetSession', { name: sessionName(name) }, timeoutMs,
      sessionName(name));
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
    await this.unary(this.stub, 'DeleteSession', { name: sessionName(name) }, timeoutMs,
      sessionName(name));
  }

  // One filter step; expectedStep (the session's step before it) makes retries
  // safe. `observation`: the values (localization, a named or plug-in model:
  // its session's observationDim numbers), or for a search_rescue
  // session { readings: [{ landmark, range, bearing }], detections:
  // [{ landmark, detected }] } (docs/SEARCH_AND_RESCUE.md, The wire).
  updateBelief(name, action, observation, expectedStep, { timeoutMs } = {}) {
    return this.unary(this.stub, 'UpdateBelief', {
      name: sessionName(name), action, ...observationFields(observation),
      expectedStep: String(expectedStep),
    }, timeoutMs, sessionName(name));
  }

  plan(name, { budgetSeconds, maxIterations, treeDepth, timeoutMs } = {}) {
    const request = { name: sessionName(name) };
    if (budgetSeconds !== undefined) request.budget = duration(budgetSeconds);
    if (maxIterations !== undefined) request.maxIterations = String(maxIterations);
    if (treeDepth !== undefined) request.treeDepth = treeDepth;
    return this.unary(this.stub, 'Plan', request, timeoutMs, request.name);
  }

  getBelief(name, { timeoutMs } = {}) {
    let full = sessionName(name);
    if (!full.endsWith('/belief')) full += '/belief';
    return this.unary(this.stub, 'GetBelief', { name: full }, timeoutMs, full);
  }

  // Opens a Run stream (start is a RunStart); resolves once the first
  // response (session and first plan) is in. timeoutMs covers the whole
  // stream, stepTimeoutMs each answer.
  async run(start, { timeoutMs, stepTimeoutMs } = {}) {
    const deadline = Date.now() + (timeoutMs === undefined ? this.streamTimeoutMs : timeoutMs);
    let session = '';
    if (start.create) session = start.create.sessionId ? sessionName(start.create.sessionId) : '';
    else if (start.name) session = sessionName(start.name);
    const stream = new RunStream(this.stub.Run(this.metadata(session), { deadline }), {
      stepTimeoutMs: stepTimeoutMs === undefined ? this.stepTimeoutMs : stepTimeoutMs,
    });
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
  DEFAULT_TARGET, KEEPALIVE_TIME_MS, KEEPALIVE_TIMEOUT_MS, MAX_RECONNECT_BACKOFF_MS, RbplanClient,
  RbplanError, RunStream, SESSION_HEADER, VERSION, channelOptions, duration, fromStruct,
  loadProtos, sessionConfig, sessionName, tlsCredentials, toStruct,
};
