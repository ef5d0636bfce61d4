#!/usr/bin/env node
// Checks divnav's ROS 2 wire types (idl/ros2) against Foxglove's independent ROS 2 CDR
// implementation (@foxglove/rosmsg2-serialization) and the ROS 2 Jazzy message definitions
// (@foxglove/rosmsg-msgs-common, key ros2jazzy). Run by test/integration/ros2/ros2_wire_test.cpp.
//
// Usage: node ros2_cdr_check.js <manifest.json> [<node_modules dir>]
// The manifest: {"cases": [{"name": "CameraInfo", "type": "sensor_msgs/CameraInfo",
//                           "cdr": "<file>", "expected": <JSON of the field values>,
//                           "out": "<file>"}]}
// (relative file names are relative to the manifest's folder). For every case:
//  (a) decode `cdr` (bytes as divnav writes them, with the 4-byte encapsulation header) with
//      MessageReader and compare with `expected`, field by field: same field names, numbers equal
//      exactly (float32 values come as the doubles they are), typed arrays element-wise; the
//      decoder must consume every byte but the padding the header announces;
//  (b) encode `expected` with MessageWriter and write the bytes to `out` (the C++ test decodes them).
// Prints one line per case and the first mismatching field path; exits 1 on any mismatch, 2 on a
// usage or setup error.
"use strict";

const fs = require("fs");
const path = require("path");

function fail(code, message) {
  process.stderr.write(`ros2_cdr_check: ${message}\n`);
  process.exit(code);
}

if (process.argv.length < 3) fail(2, "usage: node ros2_cdr_check.js <manifest.json> [<node_modules>]");
const manifestPath = path.resolve(process.argv[2]);
const modulesDir = path.resolve(process.argv[3] ?? path.join(__dirname, "node_modules"));

let MessageReader, MessageWriter, definitions;
try {
  ({ MessageReader, MessageWriter } = require(path.join(modulesDir, "@foxglove/rosmsg2-serialization")));
  definitions = require(path.join(modulesDir, "@foxglove/rosmsg-msgs-common")).ros2jazzy;
} catch (e) {
  fail(2, `cannot load the Foxglove packages from ${modulesDir} (run deploy/setup.sh: npm ci in test/node): ${e.message}`);
}

// The root definition first, then every type it uses (MessageReader/Writer resolve complex fields
// by name in this list). "time" and "duration" are primitives of these definitions.
function definitionClosure(rootType) {
  const out = [];
  const seen = new Set();
  const visit = (type) => {
    if (seen.has(type)) return;
    seen.add(type);
    const def = definitions[type];
    if (def == undefined) throw new Error(`no ROS 2 Jazzy definition for ${type}`);
    out.push({ name: type, definitions: def.definitions });
    for (const field of def.definitions) {
      if (field.isConstant !== true && field.isComplex === true) visit(field.type);
    }
  };
  visit(rootType);
  return out;
}

const isTypedArray = (v) => ArrayBuffer.isView(v) && !(v instanceof DataView);
const describe = (v) => (isTypedArray(v) ? `${v.constructor.name}(${v.length})` : JSON.stringify(v));

// The first difference between a decoded value and the expected JSON, as "path: what", or null.
// builtin_interfaces/Time and Duration: 3.x names the second field `nanosec` (as ROS 2 does),
// 2.x (the version pinned for Debian 12's Node 18) `nsec`. Decoded values are read as `nanosec`;
// values to encode carry both names, so either version writes them.
function timeAsRos2(x) {
  if (Array.isArray(x)) return x.map(timeAsRos2);
  if (x === null || typeof x !== "object" || ArrayBuffer.isView(x)) return x;
  const out = {};
  for (const [k, v] of Object.entries(x)) out[k] = timeAsRos2(v);
  if ("sec" in out && "nsec" in out && !("nanosec" in out) && Object.keys(out).length === 2) {
    out.nanosec = out.nsec;
    delete out.nsec;
  }
  return out;
}
function timeForEither(x) {
  if (Array.isArray(x)) return x.map(timeForEither);
  if (x === null || typeof x !== "object" || ArrayBuffer.isView(x)) return x;
  const out = {};
  for (const [k, v] of Object.entries(x)) out[k] = timeForEither(v);
  if ("sec" in out && "nanosec" in out && Object.keys(out).length === 2) out.nsec = out.nanosec;
  return out;
}

function firstMismatch(actual, expected, where) {
  if (Array.isArray(expected)) {
    if (!Array.isArray(actual) && !isTypedArray(actual)) {
      return `${where}: expected an array of ${expected.length}, decoded ${describe(actual)}`;
    }
    if (actual.length !== expected.length) {
      return `${where}: expected ${expected.length} elements, decoded ${actual.length}`;
    }
    for (let i = 0; i < expected.length; i++) {
      const m = firstMismatch(actual[i], expected[i], `${where}[${i}]`);
      if (m) return m;
    }
    return null;
  }
  if (expected !== null && typeof expected === "object") {
    if (actual === null || typeof actual !== "object" || Array.isArray(actual) || isTypedArray(actual)) {
      return `${where}: expected a message, decoded ${describe(actual)}`;
    }
    for (const key of Object.keys(expected)) {
      if (!(key in actual)) return `${where}.${key}: expected, but not in the decoded message`;
      const m = firstMismatch(actual[key], expected[key], `${where}.${key}`);
      if (m) return m;
    }
    for (const key of Object.keys(actual)) {
      if (!(key in expected)) return `${where}.${key}: decoded, but not in the expected values`;
    }
    return null;
  }
  const value = typeof actual === "bigint" ? Number(actual) : actual;
  if (typeof value !== typeof expected || value !== expected) {
    return `${where}: expected ${JSON.stringify(expected)}, decoded ${describe(actual)}`;
  }
  return null;
}

let manifest;
try {
  manifest = JSON.parse(fs.readFileSync(manifestPath, "utf8"));
} catch (e) {
  fail(2, `cannot read ${manifestPath}: ${e.message}`);
}
const baseDir = path.dirname(manifestPath);
const resolveFile = (f) => path.resolve(baseDir, f);

let failures = 0;
for (const c of manifest.cases) {
  const label = `${c.name} (${c.type})`;
  try {
    const defs = definitionClosure(c.type);
    // (a) divnav's bytes -> Foxglove's decoder.
    const bytes = new Uint8Array(fs.readFileSync(resolveFile(c.cdr)));
    let problem = null;
    if (bytes.length < 4 || bytes[0] !== 0x00 || bytes[1] !== 0x01) {
      problem = `encapsulation header ${Array.from(bytes.slice(0, 4))} is not CDR_LE (0x00 0x01)`;
    }
    if (!problem) {
      const reader = new MessageReader(defs);
      const decoded = timeAsRos2(reader.readMessage(bytes));
      const padding = bytes[3] & 3;
      // lastReadByteLength() exists from 3.x on (Node >= 20); 2.x (pinned for Debian 12's
      // Node 18) decodes the same but cannot say how much it read: then only the values count.
      const consumed =
        typeof reader.lastReadByteLength === "function" ? reader.lastReadByteLength() : bytes.length;
      if (consumed > bytes.length || bytes.length - consumed > padding) {
        problem = `decoder consumed ${consumed} of ${bytes.length} bytes (padding ${padding})`;
      } else {
        problem = firstMismatch(decoded, c.expected, c.type);
      }
    }
    // (b) Foxglove's encoder -> bytes for divnav's decoder.
    const writer = new MessageWriter(defs);
    fs.writeFileSync(resolveFile(c.out), writer.writeMessage(timeForEither(c.expected)));
    if (problem) {
      failures++;
      process.stdout.write(`MISMATCH ${label}: ${problem}\n`);
    } else {
      process.stdout.write(`ok ${label}: ${bytes.length} bytes\n`);
    }
  } catch (e) {
    failures++;
    process.stdout.write(`MISMATCH ${label}: ${e.message}\n`);
  }
}
process.stdout.write(`${manifest.cases.length - failures} of ${manifest.cases.length} types match\n`);
process.exit(failures === 0 ? 0 : 1);
