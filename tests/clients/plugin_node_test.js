'use strict';
// The Node client on a model plug-in (issue 27, item 3).
//
//   node plugin_node_test.js --server HOST:PORT
//
// Run by with_server.py --model-plugin=<the light-dark example>, which serves
// it. Checks, through client/node/rbplan_client.js only:
// - listModels() lists light-dark as a plug-in (version 1.0.0, field
//   "named") with its parameter schema (dimension, an integer in [2, 12]);
// - sessionConfig({ model: 'light-dark', parameters: { dimension: 3 } })
//   opens a session of it: 3 observation values, 7 actions, the parameters
//   in force (read back with fromStruct);
// - updateBelief() with a flat observation of 3 values, plan(), getBelief()
//   (each particle samples x1 and carries x2..x3 as a Gaussian);
// - a Run stream of two steps on a new light-dark session;
// - refusals: dimension 13 is INVALID_ARGUMENT naming
//   session_config.named.parameters.dimension, an observation of the wrong
//   length names the expected count, and parameters without a model throw
//   before any call.
// Prints "N passed, 0 failed" last.

const path = require('path');

const rb = require(path.resolve(__dirname, '..', '..', 'client', 'node', 'rbplan_client.js'));

const DIMENSION = 3;
const PLUS_X1 = 1;
const OBSERVATION = [3.0, 2.1, 1.9];

function assert(condition, message) {
  if (!condition) throw new Error(`assertion failed: ${message}`);
}

function config(parameters) {
  return rb.sessionConfig({
    model: 'light-dark', parameters, particles: 50, iterations: 50, seed: 5,
  });
}

async function expectRefusal(promise, codeName, says) {
  try {
    await promise;
  } catch (error) {
    assert(error instanceof rb.RbplanError, `not an RbplanError: ${error}`);
    assert(error.codeName === codeName, `code ${error.codeName}: ${error.message}`);
    assert(error.details.includes(says), `"${says}" not in: ${error.details}`);
    return;
  }
  throw new Error(`accepted; expected ${codeName} saying "${says}"`);
}

async function main() {
  const args = process.argv.slice(2);
  const at = args.indexOf('--server');
  if (at < 0 || !args[at + 1]) throw new Error('usage: plugin_node_test.js --server HOST:PORT');
  const client = new rb.RbplanClient(args[at + 1]);
  await client.waitForReady(20000);

  const checks = [
    ['listModels lists the plug-in with its schema', async () => {
      const models = Object.fromEntries((await client.listModels()).map((m) => [m.name, m]));
      const lightDark = models['light-dark'];
      assert(lightDark, `models: ${Object.keys(models)}`);
      assert(lightDark.source === 'plug-in', `source ${lightDark.source}`);
      assert(lightDark.version === '1.0.0', `version ${lightDark.version}`);
      assert(lightDark.scenarioField === 'named', `field ${lightDark.scenarioField}`);
      assert(lightDark.actionNames[0] === 'declare', `actions ${lightDark.actionNames}`);
      const dimension = lightDark.parameters.find((p) => p.name === 'dimension');
      assert(dimension && dimension.minimum === 2 && dimension.maximum === 12 && dimension.integer,
        `dimension ${JSON.stringify(dimension)}`);
      assert(models.localization.source === 'built-in', 'localization is built in');
    }],
    ['createSession, updateBelief, plan, getBelief on light-dark', async () => {
      const session = await client.createSession(config({ dimension: DIMENSION }));
      assert(session.observationDim === DIMENSION, `observationDim ${session.observationDim}`);
      const names = session.actions.map((a) => a.name);
      assert(names.length === 2 * DIMENSION + 1 && names[1] === '+x1', `actions ${names}`);
      assert(session.config.scenario === 'named', `scenario ${session.config.scenario}`);
      assert(session.config.named.model === 'light-dark', 'model in force');
      const inForce = rb.fromStruct(session.config.named.parameters);
      assert(inForce.dimension === DIMENSION && 'light' in inForce,
        `parameters ${JSON.stringify(inForce)}`);

      const update = await client.updateBelief(session.name, PLUS_X1, OBSERVATION,
        session.step);
      assert(Number(update.step) === 1, `step ${update.step}`);
      const plan = await client.plan(session.name, { maxIterations: 50 });
      assert(plan.action >= 0 && plan.action < 2 * DIMENSION + 1, `action ${plan.action}`);
      assert(plan.actionName === names[plan.action], `actionName ${plan.actionName}`);
      const belief = await client.getBelief(session.name);
      assert(belief.particles.length === 50, `particles ${belief.particles.length}`);
      for (const particle of belief.particles) {
        assert(particle.sampled.length === 1, `sampled ${particle.sampled}`);
        assert(particle.mean.length === DIMENSION - 1, `mean ${particle.mean}`);
        assert(particle.covariance.length === (DIMENSION - 1) ** 2, 'covariance');
      }
      await client.deleteSession(session.name);
    }],
    ['a Run stream of two steps on light-dark', async () => {
      const stream = await client.run({
        create: { sessionConfig: config({ dimension: DIMENSION }) },
        maxIterations: '30', deleteOnClose: true,
      });
      assert(stream.session.observationDim === DIMENSION, 'stream session observationDim');
      assert(stream.session.config.named.model === 'light-dark', 'stream session model');
      let { action } = stream.firstPlan;
      for (const step of [1, 2]) {
        const response = await stream.step(action, OBSERVATION, { maxIterations: 30 });
        assert(Number(response.update.step) === step, `update step ${response.update.step}`);
        assert(response.update.belief.particles === 50, 'belief particles');
        ({ action } = response.plan);
        assert(action >= 0 && action < 2 * DIMENSION + 1, `plan action ${action}`);
      }
      assert(stream.stepCount === 2, `stepCount ${stream.stepCount}`);
      await stream.close();
    }],
    ['bad parameters and observations refused naming the field', async () => {
      await expectRefusal(client.createSession(config({ dimension: 13 })), 'INVALID_ARGUMENT',
        'session_config.named.parameters.dimension');
      const session = await client.createSession(config({ dimension: 2 }));
      await expectRefusal(client.updateBelief(session.name, PLUS_X1, [3.0], 0),
        'INVALID_ARGUMENT', 'expected 2 values');
      assert(Number((await client.getSession(session.name)).step) === 0, 'still step 0');
      await client.deleteSession(session.name);
      let threw = false;
      try {
        rb.sessionConfig({ parameters: { dimension: 3 } });
      } catch (error) {
        threw = error instanceof rb.RbplanError && error.codeName === 'INVALID_ARGUMENT';
      }
      assert(threw, 'parameters without a model');
    }],
  ];

  let passed = 0;
  let failed = 0;
  for (const [name, check] of checks) {
    try {
      await check();
      console.log(`ok: ${name}`);
      passed += 1;
    } catch (error) {
      console.log(`FAILED: ${name}: ${error.stack || error}`);
      failed += 1;
    }
  }
  client.close();
  console.log(`${passed} passed, ${failed} failed`);
  return failed === 0 ? 0 : 1;
}

main().then((code) => { process.exitCode = code; }, (error) => {
  console.log(`FAILED: ${error.stack || error}`);
  process.exitCode = 1;
});
