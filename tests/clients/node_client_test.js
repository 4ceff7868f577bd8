'use strict';
// The Node client's keepalive and Run-stream watchdog.
//
//   node node_client_test.js --server-binary PATH
//
// - the stubs' channels are built with the keepalive options (read back from
//   the channel the stub holds, not from what the client says it passes);
// - a Run step against a frozen server (SIGSTOP) rejects with
//   DEADLINE_EXCEEDED naming the step within about its deadline, and the step,
//   resent with the same expectedStep on a new stream once the server is back,
//   is answered (replayed if the first attempt had been applied);
// - keepalive closes the connection to a frozen server under a unary call with
//   a long deadline, so the call fails with UNAVAILABLE long before it.
//
// Starts its own rbplan-server (loopback, --port 0, metrics off), killed with
// this process. Prints "N passed, 0 failed" last.

const fs = require('fs');
const path = require('path');
const { spawn } = require('child_process');
const readline = require('readline');

const client = require(path.resolve(__dirname, '..', '..', 'client', 'node', 'rbplan_client.js'));

const { RbplanClient, sessionConfig } = client;
const OBSERVATION = [10.0, 0.785398, 10.0, -0.785398, 21.2132, 0.0, 15.8114, 0.463648];

function assert(condition, message) {
  if (!condition) throw new Error(`assertion failed: ${message}`);
}

function sleep(ms) {
  return new Promise((resolve) => setTimeout(resolve, ms));
}

function startServer(binary) {
  return new Promise((resolve, reject) => {
    const server = spawn(binary, ['--host', '127.0.0.1', '--port', '0', '--metrics-port=-1',
      '--workers=2'], { stdio: ['ignore', 'pipe', 'inherit'] });
    const timer = setTimeout(() => reject(new Error('no "listening on" line within 30 s')), 30000);
    const lines = readline.createInterface({ input: server.stdout });
    lines.once('line', (line) => {
      clearTimeout(timer);
      const match = /listening on (\S+):(\d+)/.exec(line);
      if (!match) reject(new Error(`first server line: ${line}`));
      else resolve({ process: server, address: `${match[1]}:${match[2]}` });
    });
    server.once('error', reject);
  });
}

// Every thread of the process stopped (/proc/PID/task/*/stat state T):
// kill() returns before the last one has, and it may still answer a call.
async function waitUntilStopped(pid, timeoutMs = 5000) {
  const until = Date.now() + timeoutMs;
  const tasks = `/proc/${pid}/task`;
  while (Date.now() < until) {
    const states = [];
    for (const task of fs.readdirSync(tasks)) {
      try {
        const stat = fs.readFileSync(`${tasks}/${task}/stat`, 'utf8');
        states.push(stat.slice(stat.lastIndexOf(')') + 1).trim().split(/\s+/)[0]);
      } catch (e) { /* a thread that just ended */ }
    }
    if (states.length > 0 && states.every((s) => s === 'T' || s === 't')) return;
    await sleep(5);
  }
}

// The error `fn` rejects with, or null; and how long it took, in s.
async function failureOf(fn) {
  const began = Date.now();
  let error = null;
  try {
    await fn();
  } catch (e) {
    error = e;
  }
  return { error, waited: (Date.now() - began) / 1000 };
}

// SIGSTOP while fn runs, SIGCONT after, whatever happens.
async function frozen(server, fn) {
  server.process.kill('SIGSTOP');
  await waitUntilStopped(server.process.pid);
  try {
    return await fn();
  } finally {
    server.process.kill('SIGCONT');
  }
}

async function channelOptionsArePassed() {
  const rb = new RbplanClient('127.0.0.1:1');
  try {
    const expected = {
      'grpc.keepalive_time_ms': 30000,
      'grpc.keepalive_timeout_ms': 10000,
      'grpc.keepalive_permit_without_calls': 0,
      'grpc.max_reconnect_backoff_ms': 10000,
      'grpc.max_receive_message_length': 64 << 20,
    };
    for (const stub of [rb.stub, rb.health]) {
      // grpc-js keeps the options it was given on the channel implementation.
      const channel = stub.getChannel();
      const options = channel.options || (channel.internalChannel && channel.internalChannel.options);
      assert(options, 'the channel exposes no options to check');
      for (const [key, value] of Object.entries(expected)) {
        assert(options[key] === value, `${key} = ${options[key]}, expected ${value}`);
      }
    }
    const off = client.channelOptions({ keepaliveTimeMs: 0 });
    assert(!('grpc.keepalive_time_ms' in off), 'keepaliveTimeMs 0 still sets keepalive');
  } finally {
    rb.close();
  }
}

async function stepWatchdog(server) {
  const rb = new RbplanClient(server.address, { defaultTimeoutMs: 10000, stepTimeoutMs: 1000 });
  try {
    const stream = await rb.run({
      create: { sessionConfig: sessionConfig({ particles: 50, seed: 4 }) }, maxIterations: '10',
    });
    const name = stream.session.name;
    const first = await stream.step(stream.firstPlan.action, OBSERVATION, { maxIterations: 10 });
    assert(Number(first.update.step) === 1, `first step ${first.update.step}`);
    const action = first.plan.action;
    await frozen(server, async () => {
      const { error, waited } = await failureOf(
        () => stream.step(action, OBSERVATION, { maxIterations: 10 }));
      console.log(`watchdog: ${error && error.codeName} after ${waited.toFixed(2)} s`);
      assert(error !== null, 'a step against a frozen server was answered');
      assert(error.codeName === 'DEADLINE_EXCEEDED', `${error}`);
      assert(error.message.includes('Run(step 2, expectedStep 1)'), error.message);
      assert(waited < 3.0, `waited ${waited} s with a 1 s step deadline`);
    });
    // Back: the same step with the same expectedStep on a new stream. The
    // cancelled stream may hold the session for a moment.
    const until = Date.now() + 10000;
    let resumed = null;
    while (resumed === null) {
      try {
        resumed = await rb.run({ name, maxIterations: '1' });
      } catch (e) {
        if (e.codeName !== 'FAILED_PRECONDITION' || Date.now() > until) throw e;
        await sleep(100);
      }
    }
    const at = Number(resumed.session.step);
    assert(at === 1 || at === 2, `session at step ${at}`);
    const answer = await resumed.step(action, OBSERVATION, { maxIterations: 10, expectedStep: 1 });
    assert(Number(answer.update.step) === 2, `answer step ${answer.update.step}`);
    assert(answer.update.replayed === (at === 2), `replayed ${answer.update.replayed} at ${at}`);
    await resumed.close();
    await rb.deleteSession(name);
  } finally {
    rb.close();
  }
}

async function keepaliveNoticesAFrozenServer(server) {
  const rb = new RbplanClient(server.address, { defaultTimeoutMs: 60000, keepaliveTimeMs: 1000,
    keepaliveTimeoutMs: 1000 });
  try {
    const session = await rb.createSession(sessionConfig({ particles: 50, seed: 5 }));
    await frozen(server, async () => {
      const { error, waited } = await failureOf(() => rb.getSession(session.name));
      console.log(`keepalive: ${error && error.codeName} after ${waited.toFixed(2)} s`);
      assert(error !== null, 'a call to a frozen server was answered');
      assert(error.codeName === 'UNAVAILABLE', `${error}`);
      assert(waited < 15.0, `waited ${waited} s (keepalive 1 s + 1 s, deadline 60 s)`);
    });
    // Cleaned up by a client with the default keepalive: a 1 s timeout is too
    // short for a server catching up after the freeze on a busy machine.
    const cleaner = new RbplanClient(server.address, { defaultTimeoutMs: 30000 });
    try {
      await cleaner.waitForReady(30000);
      await cleaner.deleteSession(session.name);
    } finally {
      cleaner.close();
    }
  } finally {
    rb.close();
  }
}

// listModels: the served models in name order; each listed scenarioField,
// set to an empty message, opens a session with the listed actions and
// observation size.
async function listModels(server) {
  const rb = new RbplanClient(server.address, { defaultTimeoutMs: 30000 });
  try {
    const models = await rb.listModels();
    const names = models.map((model) => model.name);
    assert(names.join() === [...names].sort().join(), `names ${names}`);
    for (const expected of ['localization', 'search_rescue']) {
      assert(names.includes(expected), `${expected} not in ${names}`);
    }
    const { version } = await rb.getServerInfo();
    for (const model of models) {
      assert(model.source === 'built-in', `${model.name}: source ${model.source}`);
      assert(model.version === version, `${model.name}: version ${model.version}`);
      const config = sessionConfig({ particles: 20, seed: 2 });
      delete config.localization;
      const field = model.scenarioField.replace(/_([a-z])/g, (_, letter) => letter.toUpperCase());
      config[field] = model.scenarioField === 'named' ? { model: model.name } : {};
      const session = await rb.createSession(config);
      try {
        const actions = session.actions.map((action) => action.name);
        assert(actions.join() === model.actionNames.join(),
          `${model.name}: actions ${actions}, listed ${model.actionNames}`);
        assert(session.observationDim === model.observationDim,
          `${model.name}: observation size ${session.observationDim}, `
          + `listed ${model.observationDim}`);
      } finally {
        await rb.deleteSession(session.name);
      }
    }
    const localization = models[names.indexOf('localization')];
    assert(localization.sampledStateDim === 1 && localization.analyticStateDim === 2,
      `localization: s^pi ${localization.sampledStateDim}, `
      + `s^alpha ${localization.analyticStateDim}`);
  } finally {
    rb.close();
  }
}

async function main() {
  const index = process.argv.indexOf('--server-binary');
  if (index < 0 || !process.argv[index + 1]) {
    console.error('usage: node node_client_test.js --server-binary PATH');
    return 2;
  }
  const server = await startServer(process.argv[index + 1]);
  // The server goes with this process, however it ends.
  process.on('exit', () => { try { server.process.kill('SIGKILL'); } catch (e) { /* gone */ } });
  let passed = 0;
  let failed = 0;
  const checks = [
    ['channel options are passed', () => channelOptionsArePassed()],
    ['listModels lists what createSession takes', () => listModels(server)],
    ['Run step watchdog on a frozen server', () => stepWatchdog(server)],
    ['keepalive notices a frozen server', () => keepaliveNoticesAFrozenServer(server)],
  ];
  for (const [name, check] of checks) {
    try {
      await check();
      console.log(`ok: ${name}`);
      passed += 1;
    } catch (error) {
      console.log(`FAILED: ${name}: ${error && error.stack ? error.stack : error}`);
      failed += 1;
    }
  }
  server.process.kill('SIGCONT');
  server.process.kill('SIGTERM');
  await new Promise((resolve) => {
    const timer = setTimeout(() => { server.process.kill('SIGKILL'); resolve(); }, 10000);
    server.process.once('exit', () => { clearTimeout(timer); resolve(); });
  });
  console.log(`${passed} passed, ${failed} failed`);
  return failed === 0 ? 0 : 1;
}

main().then((code) => { process.exitCode = code; }, (error) => {
  console.error(error);
  process.exitCode = 1;
});
