// SPDX-License-Identifier: Apache-2.0
// Reads and writes MCAP files with the MCAP project's own TypeScript library (@mcap/core,
// @mcap/support) and decodes payloads with Foxglove's OMG IDL tooling, so tofpilot's files are
// checked by code nobody here wrote (tests/mcap_interop_test).
//
//   node verify.mjs check <file>   stream-read with CRCs, open indexed (footer, summary, chunk
//                                  and message indexes), read all messages with CRCs, decode
//                                  each with its schema's IDL. Prints one JSON summary line,
//                                  then one JSON line per message. Exit 1 on any error.
//   node verify.mjs stream <file>  stream-read until the end or the first error (a crashed
//                                  recording); prints {"messages", "error", "done"}.
//   node verify.mjs write <file> <idl dir>  writes a file with @mcap/core's own writer:
//                                  Commands and DepthFrames encoded by omgidl-serialization;
//                                  prints one JSON line per message written.
import fs from "node:fs";
import path from "node:path";
import { McapIndexedReader, McapStreamReader, McapWriter } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader, MessageWriter } from "@foxglove/omgidl-serialization";

// bigints as decimal strings; -0 as the string "-0" (JSON.stringify would print 0).
const json = (v) =>
  JSON.stringify(v, (_k, x) => {
    if (typeof x === "bigint") return x.toString();
    if (typeof x === "number" && Object.is(x, -0)) return "-0";
    if (ArrayBuffer.isView(x)) return Array.from(x, (e) => (Object.is(e, -0) ? "-0" : typeof e === "bigint" ? e.toString() : e));
    return x;
  });

function fail(message) {
  console.error(`verify.mjs: ${message}`);
  process.exit(1);
}

async function check(file) {
  const bytes = fs.readFileSync(file);
  const decompressHandlers = await loadDecompressHandlers();

  // 1. Stream reader, CRCs validated (chunk CRCs, data section CRC at Data End).
  const stream = new McapStreamReader({ validateCrcs: true, decompressHandlers });
  stream.append(bytes);
  let streamMessages = 0;
  let dataEnd = false;
  for (let r; (r = stream.nextRecord()) !== undefined; ) {
    if (r.type === "Message") streamMessages++;
    if (r.type === "DataEnd") dataEnd = true;
  }
  if (!stream.done()) fail("the stream reader did not reach the closing magic");

  // 2. Indexed reader: footer, summary CRC, summary offsets, chunk indexes.
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  };
  const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const readers = new Map();
  for (const [id, schema] of indexed.schemasById) {
    if (schema.encoding !== "omgidl") fail(`schema ${id} has encoding ${schema.encoding}`);
    const defs = parseIDL(new TextDecoder().decode(schema.data));
    readers.set(id, new MessageReader(schema.name, defs));
  }
  const lines = [];
  let indexedMessages = 0;
  for await (const m of indexed.readMessages({ validateCrcs: true })) {
    indexedMessages++;
    const channel = indexed.channelsById.get(m.channelId);
    const reader = readers.get(channel.schemaId);
    if (channel.messageEncoding !== "cdr") fail(`channel ${channel.topic}: encoding ${channel.messageEncoding}`);
    const message = reader.readMessage(m.data);
    lines.push(
      json({
        topic: channel.topic,
        sequence: m.sequence,
        log_time: m.logTime,
        publish_time: m.publishTime,
        message,
      }),
    );
  }
  const stats = indexed.statistics;
  const summary = {
    stream_messages: streamMessages,
    indexed_messages: indexedMessages,
    statistics_messages: stats ? Number(stats.messageCount) : null,
    data_end: dataEnd,
    chunks: indexed.chunkIndexes.length,
    schemas: indexed.schemasById.size,
    channels: [...indexed.channelsById.values()].map((c) => ({ topic: c.topic, metadata: Object.fromEntries(c.metadata) })),
    profile: indexed.header.profile,
  };
  if (streamMessages !== indexedMessages) fail(`stream read ${streamMessages} messages, indexed ${indexedMessages}`);
  if (stats && Number(stats.messageCount) !== indexedMessages) fail("statistics disagree with the messages");
  console.log(json(summary));
  for (const l of lines) console.log(l);
}

async function streamOnly(file) {
  const bytes = fs.readFileSync(file);
  const decompressHandlers = await loadDecompressHandlers();
  const stream = new McapStreamReader({ validateCrcs: true, decompressHandlers });
  stream.append(bytes);
  let messages = 0;
  let error = null;
  try {
    for (let r; (r = stream.nextRecord()) !== undefined; ) if (r.type === "Message") messages++;
  } catch (e) {
    error = String(e.message ?? e);
  }
  console.log(json({ messages, error, done: stream.done() }));
}

async function write(file, idlDir) {
  const handle = fs.openSync(file, "w");
  let pos = 0n;
  const w = new McapWriter({
    writable: {
      write: async (buffer) => {
        fs.writeSync(handle, buffer);
        pos += BigInt(buffer.byteLength);
      },
      position: () => pos,
    },
    chunkSize: 2048,
  });
  await w.start({ profile: "", library: "@mcap/core (tofpilot test)" });
  const types = [
    ["tofpilot::msg::Command", "command.idl", "tofpilot/command"],
    ["tofpilot::msg::DepthFrame", "depth_frame.idl", "tofpilot/depth"],
  ];
  const channels = [];
  for (const [name, idl, topic] of types) {
    const text = fs.readFileSync(path.join(idlDir, idl), "utf8");
    const schemaId = await w.registerSchema({ name, encoding: "omgidl", data: new TextEncoder().encode(text) });
    const channelId = await w.registerChannel({ schemaId, topic, messageEncoding: "cdr", metadata: new Map() });
    channels.push({ channelId, writer: new MessageWriter(name, parseIDL(text), { kind: 0x01 }), topic });
  }
  const t0 = 1_700_000_000_000_000_000n;
  let sequence = 0;
  for (let i = 0; i < 20; i++) {
    const command = {
      drone_id: 7, mode: 2, source_id: 3, sender: 0xabcdef, seq: i, stamp_ns: BigInt(i) * 66_000_000n,
      vx_mps: 0.25 * (i % 4), vy_mps: -0.125, yaw_rate_dps: 10 * i - 100, z_m: 0.5,
    };
    const depth = {
      drone_id: 7, sensor: 0, resolution: 8, seq: i, drone_stamp_ns: BigInt(i) * 66_000_000n, host_stamp_ns: 0n,
      distance_mm: Array.from({ length: 64 }, (_v, k) => 100 + 20 * k + i),
      nb_target: Array.from({ length: 64 }, (_v, k) => (k + i) % 2),
      status: Array.from({ length: 64 }, (_v, k) => ((k + i) % 5 === 0 ? 255 : 5)),
    };
    for (const [c, m] of [[channels[0], command], [channels[1], depth]]) {
      const logTime = t0 + BigInt(i) * 50_000_000n;
      await w.addMessage({ channelId: c.channelId, sequence, logTime, publishTime: logTime, data: c.writer.writeMessage(m) });
      console.log(json({ topic: c.topic, sequence, message: m }));
      sequence++;
    }
  }
  await w.end();
  fs.closeSync(handle);
}

const [mode, file, extra] = process.argv.slice(2);
if (mode === "check" && file) await check(file);
else if (mode === "stream" && file) await streamOnly(file);
else if (mode === "write" && file && extra) await write(file, extra);
else fail("usage: verify.mjs check <file> | stream <file> | write <file> <idl dir>");
