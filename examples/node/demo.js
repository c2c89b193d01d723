#!/usr/bin/env node
'use strict';
// Four calls of gearrattle-server from Node.js, one JSON line printed for each:
//
//   node demo.js --server 127.0.0.1:50051
//
//   steady    the paper's case alpha = 0.5 with linear damping
//   simulate  0.05 s of x(t) sampled every 1 ms, streamed in chunks
//   sweep     the load ratio over 0.5, 1.25 and 2, nonlinear damping
//   invalid   a damping ratio of -0.1: INVALID_ARGUMENT, with the field the server names
//
// Exits 0 when every call went as described (the invalid one rejected), 1 otherwise.

const client = require('./gearrattle_client');

function serverAddress(argv) {
  const at = argv.indexOf('--server');
  if (at >= 0 && argv[at + 1]) return argv[at + 1];
  return process.env.GEARRATTLE_SERVER || '127.0.0.1:50051';
}

function print(call, result) {
  console.log(JSON.stringify({call, ...result}));
}

async function main() {
  const stub = client.connect(serverAddress(process.argv.slice(2)));
  try {
    print('steady', client.steadySummary(
        await client.steadyState(stub, {loadRatio: 0.5, damping: 'linear'})));

    print('simulate', client.simulateSummary(
        await client.simulate(stub, {loadRatio: 0.5}, {tEndS: 0.05, sampleDtS: 1e-3})));

    const points = await client.sweep(stub, 'load_ratio', [0.5, 1.25, 2], {loadRatio: 0.5});
    print('sweep', {points: points.map(client.pointSummary)});

    try {
      await client.steadyState(stub, {loadRatio: 0.5, gearPair: {damping_ratio: -0.1}});
      print('invalid', {error: 'the server accepted a damping ratio of -0.1'});
      return 1;
    } catch (error) {
      print('invalid', client.describeError(error));
    }
    return 0;
  } finally {
    stub.close();
  }
}

main().then((code) => { process.exitCode = code; }, (error) => {
  console.error(`gearrattle node demo: ${error.stack || error}`);
  process.exitCode = 1;
});
