// An independent MCAP implementation (npm @mcap/core, foxglove's TypeScript library) on both sides of
// navee's MCAP code (tests/ros/bag_foxglove_test.cpp, tests/ros/data/README.md):
//
//   node make_mcap_fixture.mjs write OUT.mcap OUT.json   writes a small ros2-profile MCAP (2 channels,
//       chunked, chunks alternately lz4 (pure-JS lz4js) and uncompressed, one time jump back) and the JSON
//       of what it holds: tests/ros/data/foxglove_written.{mcap,json}
//   node make_mcap_fixture.mjs check IN.mcap              reads a file (navee-written) with @mcap/core's
//       stream reader (every record, chunk CRCs) and indexed reader (summary CRC, chunk indexes, log-time
//       order) and prints the JSON of its channels and messages
//
// The packages are found in $NAVEE_NPM_DIR (default /tmp/npm-mcap), installed there with
//   npm install --prefix /tmp/npm-mcap @mcap/core lz4js fzstd

import { createRequire } from "node:module";
import fs from "node:fs";
import path from "node:path";

const npmDir = process.env.NAVEE_NPM_DIR || "/tmp/npm-mcap";
const require = createRequire(path.join(npmDir, "node_modules", "x.js"));
const { McapWriter, McapIndexedReader, McapStreamReader } = require("@mcap/core");
const lz4 = require("lz4js");
const fzstd = require("fzstd");

const hex = (bytes) => Buffer.from(bytes).toString("hex");

class FileWritable {
  constructor(fd) {
    this.fd = fd;
    this.pos = 0n;
  }
  async write(buffer) {
    fs.writeSync(this.fd, buffer);
    this.pos += BigInt(buffer.byteLength);
  }
  position() {
    return this.pos;
  }
}

async function write(outMcap, outJson) {
  const fd = fs.openSync(outMcap, "w");
  let chunkNumber = 0;
  const writer = new McapWriter({
    writable: new FileWritable(fd),
    chunkSize: 200,
    compressChunk: (data) => {
      // Alternate: lz4 frame, then uncompressed.
      if (chunkNumber++ % 2 === 0) return { compression: "lz4", compressedData: lz4.compress(data) };
      return { compression: "", compressedData: data };
    },
  });
  await writer.start({ profile: "ros2", library: "@mcap/core (navee fixture)" });
  const imageDef = "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\nuint32 step\nuint8[] data\n";
  const stringDef = "string data\n";
  const imageSchema = await writer.registerSchema({
    name: "sensor_msgs/msg/Image",
    encoding: "ros2msg",
    data: new TextEncoder().encode(imageDef),
  });
  const stringSchema = await writer.registerSchema({
    name: "std_msgs/msg/String",
    encoding: "ros2msg",
    data: new TextEncoder().encode(stringDef),
  });
  const qos = "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n";
  const channels = [
    { topic: "/sensing/camera/traffic_light/image_raw", schemaId: imageSchema, schemaName: "sensor_msgs/msg/Image", def: imageDef, qos },
    { topic: "/navee/status", schemaId: stringSchema, schemaName: "std_msgs/msg/String", def: stringDef, qos: "" },
  ];
  for (const c of channels) {
    c.id = await writer.registerChannel({
      topic: c.topic,
      messageEncoding: "cdr",
      schemaId: c.schemaId,
      metadata: new Map([["offered_qos_profiles", c.qos]]),
    });
  }
  const messages = [];
  for (let i = 0; i < 12; i++) {
    const c = channels[i % 3 === 2 ? 1 : 0];
    // Times in ns; message 7 goes back in time past the previous chunks.
    let t = 1700000000000000000n + BigInt(i) * 50000000n;
    if (i === 7) t -= 300000000n;
    const data = new Uint8Array(4 + ((i * 37) % 60));
    data[1] = 1; // CDR_LE
    for (let k = 4; k < data.length; k++) data[k] = (i * 31 + k * 7) & 0xff;
    await writer.addMessage({ channelId: c.id, sequence: i, logTime: t, publishTime: t, data });
    messages.push({ topic: c.topic, log_time: t.toString(), data: hex(data) });
  }
  await writer.end();
  fs.closeSync(fd);
  const expected = {
    topics: channels.map((c) => ({
      name: c.topic,
      type: c.schemaName,
      serialization_format: "cdr",
      offered_qos_profiles: c.qos,
      message_definition: c.def,
      message_count: messages.filter((m) => m.topic === c.topic).length,
    })),
    // In the order written; a reader sorts them by log_time (stable).
    messages,
  };
  fs.writeFileSync(outJson, JSON.stringify(expected, null, 1) + "\n");
}

const decompressHandlers = {
  lz4: (buffer, size) => {
    const out = lz4.decompress(buffer, Number(size));
    return out;
  },
  zstd: (buffer, size) => fzstd.decompress(buffer, new Uint8Array(Number(size))),
};

async function check(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  // Every record in file order, chunk CRCs checked.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  let streamed = 0;
  let header;
  let footer = false;
  for (let r; (r = stream.nextRecord()); ) {
    if (r.type === "Message") streamed++;
    if (r.type === "Header") header = r;
    if (r.type === "Footer") footer = true;
  }
  if (!stream.done()) throw new Error("stream reader: the file does not end with a footer and magic");
  if (!footer) throw new Error("stream reader: no footer");
  // Through the summary: chunk indexes, message indexes, summary CRC.
  const readable = {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const channels = [...reader.channelsById.values()].map((c) => {
    const s = reader.schemasById.get(c.schemaId);
    return {
      id: c.id,
      topic: c.topic,
      message_encoding: c.messageEncoding,
      schema_name: s ? s.name : "",
      schema_encoding: s ? s.encoding : "",
      schema: s ? new TextDecoder().decode(s.data) : "",
      offered_qos_profiles: c.metadata.get("offered_qos_profiles") ?? null,
    };
  });
  const messages = [];
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    messages.push({ topic: reader.channelsById.get(m.channelId).topic, log_time: m.logTime.toString(), data: hex(m.data) });
  }
  if (messages.length !== streamed) throw new Error(`indexed reader gives ${messages.length} messages, stream ${streamed}`);
  const stats = reader.statistics;
  console.log(
    JSON.stringify({
      profile: header.profile,
      chunk_count: reader.chunkIndexes.length,
      statistics_message_count: stats ? stats.messageCount.toString() : null,
      channels,
      messages,
    }),
  );
}

const [mode, a, b] = process.argv.slice(2);
if (mode === "write" && a && b) await write(a, b);
else if (mode === "check" && a) await check(a);
else {
  console.error("usage: make_mcap_fixture.mjs write OUT.mcap OUT.json | check IN.mcap");
  process.exit(2);
}
