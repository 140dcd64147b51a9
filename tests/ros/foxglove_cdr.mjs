#!/usr/bin/env node
// An independent XCDR1 serializer for navee's ROS codec tests: Foxglove's @foxglove/rosmsg2-serialization
// (MessageWriter) with @foxglove/rosmsg parsing the ros2msg definitions.
//
//   node tests/ros/foxglove_cdr.mjs CASES.json > OUT.json
//
// CASES.json: [{name, type, autoware, definition, value[, decode_hex]}, ...] as navee_test_ros writes it
// (tests/ros/foxglove_golden_test.cpp). value is in the JSON form of tests/ros/cdr_cases.hpp: int64/uint64
// as decimal strings, non-finite floats as "NaN"/"Infinity"/"-Infinity". For each case the output has the
// bytes Foxglove writes as lowercase hex, and, when decode_hex is given, what Foxglove's MessageReader reads
// from those bytes (in the same JSON form).
//
// The packages are looked up in $NAVEE_NPM_DIR (default /tmp/npm-foxglove), installed with
//   npm install --prefix /tmp/npm-foxglove @foxglove/rosmsg2-serialization @foxglove/rosmsg

import { createRequire } from "node:module";
import { readFileSync } from "node:fs";
import path from "node:path";

const npmDir = process.env.NAVEE_NPM_DIR || "/tmp/npm-foxglove";
const require = createRequire(path.join(path.resolve(npmDir), "package.json"));
const { parse } = require("@foxglove/rosmsg");
const { MessageWriter, MessageReader } = require("@foxglove/rosmsg2-serialization");

function packageVersion(name) {
  return JSON.parse(readFileSync(require.resolve(`${name}/package.json`), "utf8")).version;
}

const FLOATS = new Set(["float32", "float64"]);
const BIG_INTS = new Set(["int64", "uint64"]);

// navee's JSON form -> the values MessageWriter takes (BigInt for 64-bit integers, numbers for NaN/Inf).
function toWriter(value, fields, byName) {
  const out = {};
  for (const field of fields) {
    if (field.isConstant === true || !(field.name in value)) continue;
    const one = (v) => {
      if (field.isComplex === true) return toWriter(v, byName.get(field.type), byName);
      if (BIG_INTS.has(field.type)) return BigInt(v);
      if (FLOATS.has(field.type) && typeof v === "string") return Number(v);
      if ((field.type === "time" || field.type === "duration") && v != null) return { sec: v.sec, nanosec: v.nanosec };
      return v;
    };
    const v = value[field.name];
    out[field.name] = field.isArray === true ? Array.from(v, one) : one(v);
  }
  return out;
}

// What MessageReader returns -> navee's JSON form.
function fromReader(value, fields, byName) {
  const out = {};
  for (const field of fields) {
    if (field.isConstant === true) continue;
    const one = (v) => {
      if (field.isComplex === true) return fromReader(v, byName.get(field.type), byName);
      if (typeof v === "bigint") return v.toString();
      if (typeof v === "number" && !Number.isFinite(v)) return Number.isNaN(v) ? "NaN" : v > 0 ? "Infinity" : "-Infinity";
      if (field.type === "time" || field.type === "duration") return { sec: v.sec, nanosec: v.nanosec ?? v.nsec };
      return v;
    };
    const v = value[field.name];
    out[field.name] = field.isArray === true ? Array.from(v, one) : one(v);
  }
  return out;
}

const hex = (bytes) => Buffer.from(bytes.buffer, bytes.byteOffset, bytes.byteLength).toString("hex");

const cases = JSON.parse(readFileSync(process.argv[2], "utf8"));
const results = [];
for (const c of cases) {
  const definitions = parse(c.definition, { ros2: true });
  const byName = new Map(definitions.map((d) => [d.name ?? "", d.definitions]));
  const root = definitions[0].definitions;
  const bytes = new MessageWriter(definitions).writeMessage(toWriter(c.value, root, byName));
  const result = { name: c.name, type: c.type, autoware: c.autoware, value: c.value, hex: hex(bytes) };
  if (c.decode_hex !== undefined) {
    const decoded = new MessageReader(definitions).readMessage(Buffer.from(c.decode_hex, "hex"));
    result.decoded = fromReader(decoded, root, byName);
  }
  results.push(result);
}
process.stdout.write(
  JSON.stringify(
    {
      generator:
        "tests/ros/foxglove_cdr.mjs with @foxglove/rosmsg2-serialization " +
        packageVersion("@foxglove/rosmsg2-serialization") +
        ", @foxglove/rosmsg " +
        packageVersion("@foxglove/rosmsg") +
        ", @foxglove/cdr " +
        packageVersion("@foxglove/cdr"),
      cases: results,
    },
    null,
    1,
  ) + "\n",
);
