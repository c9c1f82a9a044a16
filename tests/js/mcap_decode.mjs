// Decodes an MCAP file with the reference readers (@mcap/core indexed and
// streaming, @foxglove/omgidl-serialization for CDR, JSON.parse for the
// derived scene's json channels), so rockex's own writer
// and recovery are checked against code that is not ours.
//
// usage: node mcap_decode.mjs FILE
// stdout: one JSON line per message, in log-time order (indexed reader):
//   {"topic", "log_time", "publish_time", "sequence", "schema", "fields"}
//   64-bit integers are printed as decimal strings, typed arrays as arrays.
// stderr: one summary line. Exit 1 when the file cannot be read by either
// reader, when the two readers disagree, or when a message fails to decode.
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import fs from "node:fs";

function toJson(value) {
  if (typeof value === "bigint") return value.toString();
  if (ArrayBuffer.isView(value)) return Array.from(value, toJson);
  if (Array.isArray(value)) return value.map(toJson);
  if (value !== null && typeof value === "object") {
    const out = {};
    for (const [k, v] of Object.entries(value)) out[k] = toJson(v);
    return out;
  }
  return value;
}

async function main() {
  const path = process.argv[2];
  if (!path) throw new Error("usage: node mcap_decode.mjs FILE");
  const bytes = new Uint8Array(fs.readFileSync(path));

  const readable = {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const indexed = await McapIndexedReader.Initialize({ readable });
  if (indexed.chunkIndexes.length === 0 && (indexed.statistics?.messageCount ?? 0n) > 0n) {
    throw new Error("file has messages but no chunk indexes");
  }

  const readers = new Map();  // channel id -> MessageReader
  const readerFor = (channel, schema) => {
    let r = readers.get(channel.id);
    if (!r && channel.messageEncoding === "json") {
      // The derived scene (rockex-recorder --with-scene): JSON with a JSON Schema.
      if (!schema || schema.encoding !== "jsonschema") throw new Error(`channel ${channel.topic}: schema is not jsonschema`);
      const text = new TextDecoder();
      r = { readMessage: (data) => JSON.parse(text.decode(data)) };
      readers.set(channel.id, r);
    }
    if (!r) {
      if (channel.messageEncoding !== "cdr") throw new Error(`channel ${channel.topic}: encoding ${channel.messageEncoding}`);
      if (!schema || schema.encoding !== "omgidl") throw new Error(`channel ${channel.topic}: schema is not omgidl`);
      const definitions = parseIDL(new TextDecoder().decode(schema.data));
      r = new MessageReader(schema.name, definitions);
      readers.set(channel.id, r);
    }
    return r;
  };

  const indexedKeys = [];
  for await (const msg of indexed.readMessages({ validateCrcs: true })) {
    const channel = indexed.channelsById.get(msg.channelId);
    if (!channel) throw new Error(`message on unknown channel ${msg.channelId}`);
    const schema = indexed.schemasById.get(channel.schemaId);
    const fields = readerFor(channel, schema).readMessage(msg.data);
    indexedKeys.push(`${msg.channelId}/${msg.sequence}/${msg.logTime}`);
    process.stdout.write(JSON.stringify({
      topic: channel.topic,
      log_time: msg.logTime.toString(),
      publish_time: msg.publishTime.toString(),
      sequence: msg.sequence,
      schema: schema.name,
      fields: toJson(fields),
    }) + "\n");
  }

  const stream = new McapStreamReader({ validateCrcs: true });
  stream.append(bytes);
  const streamedKeys = [];
  let record;
  let sawFooter = false;
  while ((record = stream.nextRecord())) {
    if (record.type === "Message") streamedKeys.push(`${record.channelId}/${record.sequence}/${record.logTime}`);
    if (record.type === "Footer") sawFooter = true;
  }
  if (!stream.done() || !sawFooter) throw new Error("streaming reader did not reach the footer");

  const a = [...indexedKeys].sort();
  const b = [...streamedKeys].sort();
  if (a.length !== b.length || a.some((k, i) => k !== b[i])) {
    throw new Error(`indexed reader saw ${a.length} messages, streaming reader ${b.length}, or they differ`);
  }
  const expected = indexed.statistics?.messageCount;
  if (expected !== undefined && expected !== BigInt(a.length)) {
    throw new Error(`statistics say ${expected} messages, readers saw ${a.length}`);
  }
  process.stderr.write(JSON.stringify({
    messages: a.length, chunks: indexed.chunkIndexes.length,
    channels: indexed.channelsById.size, schemas: indexed.schemasById.size,
  }) + "\n");
}

main().catch((e) => {
  process.stderr.write(`mcap_decode: ${e.stack ?? e}\n`);
  process.exit(1);
});
