// Checks divnav's MCAP files with Foxglove's own MCAP implementation (@mcap/core), and writes
// files with it for divnav to read. Used by test/integration/mcap (ctest).
//   node mcap_check.js read  FILE EXPECT.json   # indexed and streamed reads must both match
//   node mcap_check.js write FILE EXPECT.json   # writes FILE (chunked, zstd) and what it holds
//   node mcap_check.js ros2 FILE OUT.json       # decodes every ros2msg channel's messages with
//                                               # Foxglove's ROS 2 CDR reader, from the schema
"use strict";
const fs = require("fs");
const { McapIndexedReader, McapStreamReader, McapWriter } = require("@mcap/core");
const { FileHandleReadable, FileHandleWritable } = require("@mcap/nodejs");
const { loadDecompressHandlers } = require("@mcap/support");
const zstd = require("@foxglove/wasm-zstd");

const hex = (u8) => Buffer.from(u8).toString("hex");
function fail(msg) {
  console.error("mcap_check: " + msg);
  process.exit(1);
}
// JSON with object keys sorted, so that key order never decides a comparison.
const canon = (x) =>
  Array.isArray(x)
    ? x.map(canon)
    : x && typeof x === "object"
      ? Object.fromEntries(Object.keys(x).sort().map((k) => [k, canon(x[k])]))
      : x;
function same(what, got, want) {
  const g = JSON.stringify(canon(got));
  const w = JSON.stringify(canon(want));
  if (g !== w) fail(`${what}: got ${g.slice(0, 300)}, want ${w.slice(0, 300)}`);
}
const channelJson = (c) => ({
  id: c.id,
  schema_id: c.schemaId,
  topic: c.topic,
  message_encoding: c.messageEncoding,
  metadata: Object.fromEntries([...c.metadata.entries()].sort()),
});
const messageJson = (m) => ({
  channel_id: m.channelId,
  sequence: m.sequence,
  log_time: m.logTime.toString(),
  publish_time: m.publishTime.toString(),
  data_hex: hex(m.data),
});

async function read(file, expectFile) {
  const want = JSON.parse(fs.readFileSync(expectFile, "utf8"));
  const decompressHandlers = await loadDecompressHandlers();
  // 1. Indexed, as Foxglove opens a file: footer, summary, chunk and message indexes.
  const handle = await fs.promises.open(file, "r");
  const reader = await McapIndexedReader.Initialize({
    readable: new FileHandleReadable(handle),
    decompressHandlers,
  });
  same("profile", reader.header.profile, want.profile);
  const schemas = [...reader.schemasById.values()]
    .map((s) => ({ id: s.id, name: s.name, encoding: s.encoding, data_hex: hex(s.data) }))
    .sort((a, b) => a.id - b.id);
  same("schemas", schemas, want.schemas);
  const channels = [...reader.channelsById.values()].map(channelJson).sort((a, b) => a.id - b.id);
  same("channels", channels, want.channels);
  const indexed = [];
  for await (const m of reader.readMessages()) indexed.push(messageJson(m));
  // readMessages() yields in log-time order; divnav writes in that order already.
  same("messages (indexed read)", indexed, want.messages);
  if (!reader.statistics) fail("no Statistics record");
  same("statistics.messageCount", Number(reader.statistics.messageCount), want.messages.length);
  same("chunk indexes", reader.chunkIndexes.length > 0, true);
  await handle.close();
  // 2. Streamed from the start, every CRC checked.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(fs.readFileSync(file));
  const streamed = [];
  let footer = false;
  for (let rec; (rec = stream.nextRecord()); ) {
    if (rec.type === "Message") streamed.push(messageJson(rec));
    if (rec.type === "Footer") footer = true;
  }
  if (!stream.done()) fail("the stream reader did not reach the end of the file");
  same("footer", footer, true);
  same("messages (streamed read)", streamed, want.messages);
  console.log(`mcap_check: ${file}: ${indexed.length} messages, ${channels.length} channels OK`);
}

async function write(file, expectFile) {
  await zstd.isLoaded;
  const handle = await fs.promises.open(file, "w");
  const writer = new McapWriter({
    writable: new FileHandleWritable(handle),
    chunkSize: 4096,
    compressChunk: (data) => ({ compression: "zstd", compressedData: zstd.compress(data, 3) }),
  });
  await writer.start({ profile: "ros2", library: "@mcap/core (divnav interop test)" });
  const schemaData = new TextEncoder().encode("string data\n");
  const schemaId = await writer.registerSchema({
    name: "std_msgs/msg/String",
    encoding: "ros2msg",
    data: schemaData,
  });
  const meta = new Map([["offered_qos_profiles", ""]]);
  const chatter = await writer.registerChannel({
    schemaId,
    topic: "/chatter",
    messageEncoding: "cdr",
    metadata: meta,
  });
  const other = await writer.registerChannel({
    schemaId,
    topic: "/other",
    messageEncoding: "cdr",
    metadata: new Map(),
  });
  const messages = [];
  for (let i = 0; i < 50; i++) {
    const text = "message " + i + " " + "x".repeat((i * 37) % 300);
    // ROS 2 CDR of std_msgs/String: encapsulation, uint32 length (with the NUL), bytes, NUL.
    const body = Buffer.alloc(4 + 4 + text.length + 1);
    body.writeUInt16BE(0x0001, 0);
    body.writeUInt32LE(text.length + 1, 4);
    body.write(text, 8, "utf8");
    const m = {
      channelId: i % 3 === 0 ? other : chatter,
      sequence: i,
      logTime: 1700000000000000000n + BigInt(i) * 1000000n,
      publishTime: 1700000000000000000n + BigInt(i) * 1000000n - 5n,
      data: new Uint8Array(body),
    };
    await writer.addMessage(m);
    messages.push(messageJson(m));
  }
  await writer.end();
  await handle.close();
  const expect = {
    profile: "ros2",
    schemas: [{ id: schemaId, name: "std_msgs/msg/String", encoding: "ros2msg", data_hex: hex(schemaData) }],
    channels: [
      { id: chatter, schema_id: schemaId, topic: "/chatter", message_encoding: "cdr", metadata: { offered_qos_profiles: "" } },
      { id: other, schema_id: schemaId, topic: "/other", message_encoding: "cdr", metadata: {} },
    ].sort((a, b) => a.id - b.id),
    messages,
  };
  fs.writeFileSync(expectFile, JSON.stringify(expect));
  console.log(`mcap_check: wrote ${file}: ${messages.length} messages`);
}

// Typed arrays and BigInts as plain JSON.
const plain = (x) =>
  ArrayBuffer.isView(x)
    ? Array.from(x, (v) => (typeof v === "bigint" ? v.toString() : v))
    : Array.isArray(x)
      ? x.map(plain)
      : typeof x === "bigint"
        ? x.toString()
        : x && typeof x === "object"
          ? Object.fromEntries(Object.entries(x).map(([k, v]) => [k, plain(v)]))
          : x;

async function ros2(file, outFile) {
  const { parse } = require("@foxglove/rosmsg");
  const { MessageReader } = require("@foxglove/rosmsg2-serialization");
  const decompressHandlers = await loadDecompressHandlers();
  const handle = await fs.promises.open(file, "r");
  const reader = await McapIndexedReader.Initialize({
    readable: new FileHandleReadable(handle),
    decompressHandlers,
  });
  const readers = new Map();
  for (const c of reader.channelsById.values()) {
    const s = reader.schemasById.get(c.schemaId);
    if (!s || s.encoding !== "ros2msg") continue;
    // The schema text as the file carries it: nothing from our side is used to decode.
    const defs = parse(new TextDecoder().decode(s.data), { ros2: true });
    readers.set(c.id, { topic: c.topic, type: s.name, reader: new MessageReader(defs) });
  }
  const out = { profile: reader.header.profile, channels: [], messages: [] };
  for (const [id, r] of readers) {
    const c = reader.channelsById.get(id);
    out.channels.push({ topic: r.topic, type: r.type, metadata: Object.fromEntries(c.metadata) });
  }
  for await (const m of reader.readMessages()) {
    const r = readers.get(m.channelId);
    if (!r) continue;
    out.messages.push({ topic: r.topic, value: plain(r.reader.readMessage(m.data)) });
  }
  await handle.close();
  fs.writeFileSync(outFile, JSON.stringify(out));
  console.log(`mcap_check: ${file}: ${out.messages.length} ROS 2 messages decoded`);
}

const [mode, file, expectFile] = process.argv.slice(2);
(mode === "read"
  ? read
  : mode === "write"
    ? write
    : mode === "ros2"
      ? ros2
      : () => fail("usage: read|write|ros2 FILE JSON"))(
  file,
  expectFile,
).catch((e) => fail(e.stack || String(e)));
