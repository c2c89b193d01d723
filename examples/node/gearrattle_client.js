'use strict';
// A small Node.js client of gearrattle-server. Everything this example knows about the
// gearrattle.v1 API (message and field names, enum values, where results sit in a
// response) is in this file, so that a change of the API is a change here only; demo.js
// calls the functions below and prints what they return.
//
// The .proto files are loaded at run time from the repository's proto/ folder (or
// $GEARRATTLE_PROTO_ROOT), as any outside user would load them: no generated code.

const path = require('node:path');
const grpc = require('@grpc/grpc-js');
const protoLoader = require('@grpc/proto-loader');
const protobuf = require('protobufjs');

const DEFAULT_PROTO_ROOT = path.join(__dirname, '..', '..', 'proto');

// keepCase: field names as the .proto spells them (snake_case); enums as their names;
// 64-bit integers as JS numbers (indices and counts stay far below 2^53); oneofs: the
// name of the member that is set, e.g. response.payload === 'chunk'.
const LOADER_OPTIONS = {keepCase: true, enums: String, longs: Number, defaults: true, oneofs: true};

const STATUS_DETAILS_KEY = 'grpc-status-details-bin';
const BAD_REQUEST_TYPE = 'type.googleapis.com/google.rpc.BadRequest';

function protoRoot() {
  return process.env.GEARRATTLE_PROTO_ROOT || DEFAULT_PROTO_ROOT;
}

// A GearRattle client on a plaintext channel (the server has no TLS unless configured).
function connect(address) {
  const definition = protoLoader.loadSync('gearrattle/v1/gearrattle.proto',
                                          {...LOADER_OPTIONS, includeDirs: [protoRoot()]});
  const api = grpc.loadPackageDefinition(definition).gearrattle.v1;
  return new api.GearRattle(address, grpc.credentials.createInsecure());
}

const DAMPING = {nonlinear: 'DAMPING_LAW_NONLINEAR', linear: 'DAMPING_LAW_LINEAR'};

// ModelSpec of the paper's case: every input at its default but the load ratio (the
// loading given as forces) and the damping law ('nonlinear' or 'linear'); extra
// gear-pair fields may be given.
function model({loadRatio, damping = 'nonlinear', gearPair = {}}) {
  return {loading: {forces: {load_ratio: loadRatio}}, damping: DAMPING[damping],
          gear_pair: gearPair};
}

// 'load_ratio' -> 'SWEEP_PARAMETER_LOAD_RATIO': the sweep parameters are an enum whose
// value names are the parameters' names (Describe lists them).
function sweepParameter(name) {
  return 'SWEEP_PARAMETER_' + name.toUpperCase();
}

function deadline(seconds) {
  return new Date(Date.now() + seconds * 1000);
}

// SteadyState: resolves with the response message.
function steadyState(client, spec, {timeoutS = 60} = {}) {
  return new Promise((resolve, reject) => {
    client.SteadyState({model: model(spec)}, {deadline: deadline(timeoutS)},
                       (error, response) => (error ? reject(error) : resolve(response)));
  });
}

// The result of a SteadyState response as plain values: the orbit's metrics and its
// Floquet multipliers ([re, im] pairs, largest modulus first) with the stability verdict.
function steadySummary(response) {
  const result = response.result;
  return {
    outcome: result.outcome,
    status: result.metrics.status,
    multiplicity: result.multiplicity,
    x_max_m: result.metrics.x_max_m,
    x_min_m: result.metrics.x_min_m,
    a_rms_m_s2: result.metrics.a_rms_m_s2,
    floquet_multipliers: result.floquet_multipliers.map((mu) => [mu.re, mu.im]),
    stable: result.stable,
    cache_hit: response.cache_hit,
  };
}

// Simulate: a stream of a header, chunks of columnar samples, and a summary. Resolves
// with what the stream carried; rejects if the chunks do not follow each other.
function simulate(client, spec, {tEndS, sampleDtS, timeoutS = 60}) {
  const request = {model: model(spec), t_end_s: tEndS, sample_dt_s: sampleDtS,
                   channels: ['CHANNEL_X']};
  return new Promise((resolve, reject) => {
    const call = client.Simulate(request, {deadline: deadline(timeoutS)});
    const result = {header: null, chunks: 0, samples: 0, x_m: [], summary: null};
    call.on('data', (message) => {
      if (message.payload === 'header') {
        result.header = message.header;
      } else if (message.payload === 'chunk') {
        const chunk = message.chunk;
        if (chunk.first_sample_index !== result.samples) {
          call.cancel();
          reject(new Error(`chunk starts at sample ${chunk.first_sample_index}, ` +
                           `expected ${result.samples}`));
          return;
        }
        result.chunks += 1;
        result.samples += chunk.samples.t_s.length;
        result.x_m.push(...chunk.samples.x_m);
      } else if (message.payload === 'summary') {
        result.summary = message.summary;
      }
    });
    call.on('error', reject);
    call.on('end', () => resolve(result));
  });
}

function simulateSummary(result) {
  return {
    expected_samples: result.header.expected_samples,
    samples: result.samples,
    chunks: result.chunks,
    outcome: result.summary.outcome,
    summary_samples: result.summary.samples,
    last_x_m: result.x_m[result.x_m.length - 1],
  };
}

// Sweep over one parameter (a name Describe lists): resolves with the points, sorted by
// index (the server sends them as they finish).
function sweep(client, parameter, values, spec, {timeoutS = 120} = {}) {
  const request = {model: model(spec), inner: {parameter: sweepParameter(parameter), values}};
  return new Promise((resolve, reject) => {
    const call = client.Sweep(request, {deadline: deadline(timeoutS)});
    const points = [];
    call.on('data', (point) => points.push(point));
    call.on('error', reject);
    call.on('end', () => resolve(points.sort((a, b) => a.index - b.index)));
  });
}

// A point carries either its result or, when the server rejected its inputs, the
// violations (the oneof `answer`).
function pointSummary(point) {
  const valid = point.answer === 'result';
  return {
    index: point.index,
    value: point.inner_value,
    valid,
    status: valid ? point.result.metrics.status : null,
    x_max_m: valid ? point.result.metrics.x_max_m : null,
  };
}

let statusTypes = null;

function statusMessageTypes() {
  if (statusTypes === null) {
    const root = new protobuf.Root();
    // Imports resolve against the proto root; google/protobuf/any.proto is built into
    // protobufjs.
    root.resolvePath = (origin, target) => path.join(protoRoot(), target);
    root.loadSync(['google/rpc/status.proto', 'google/rpc/error_details.proto'],
                  {keepCase: true});
    statusTypes = {status: root.lookupType('google.rpc.Status'),
                   badRequest: root.lookupType('google.rpc.BadRequest')};
  }
  return statusTypes;
}

// A failed call as {code, message, violations: [{field, description}]}: the violations
// are the google.rpc.BadRequest details the server sends in the trailing metadata.
function describeError(error) {
  const violations = [];
  const details = error.metadata ? error.metadata.get(STATUS_DETAILS_KEY) : [];
  for (const serialized of details) {
    const types = statusMessageTypes();
    const status = types.status.decode(serialized);
    for (const any of status.details) {
      if (any.type_url !== BAD_REQUEST_TYPE) continue;
      for (const violation of types.badRequest.decode(any.value).field_violations) {
        violations.push({field: violation.field, description: violation.description});
      }
    }
  }
  return {code: grpc.status[error.code], message: error.details, violations};
}

module.exports = {connect, steadyState, steadySummary, simulate, simulateSummary, sweep,
                  pointSummary, describeError};
