// Reads an MCAP file with independent readers, for the exporter's test (export/mcap_export_test.cc):
// @mcap/core's indexed reader (footer, summary, chunk indexes; zstd chunks by
// @foxglove/wasm-zstd) and every message decoded by @foxglove/rosmsg2-serialization with the schema
// embedded in the file. Prints one JSON document: the header's profile, the statistics, the channels
// and every message, byte arrays summarised as {length, sum}.
//
//   node read_mcap.mjs FILE.mcap
import fs from "node:fs";
import { McapIndexedReader } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import * as zstd from "@foxglove/wasm-zstd";

const file = process.argv[2];
const handle = await fs.promises.open(file);
const size = (await handle.stat()).size;
const readable = {
  size: async () => BigInt(size),
  read: async (offset, length) => {
    const buffer = new Uint8Array(Number(length));
    await handle.read(buffer, 0, Number(length), Number(offset));
    return buffer;
  },
};
await zstd.isLoaded;
const reader = await McapIndexedReader.Initialize({
  readable, decompressHandlers: { zstd: (data, decompressedSize) => zstd.decompress(data, Number(decompressedSize)) },
});

function summarise(value) {
  if (value instanceof Uint8Array || value instanceof Int8Array) {
    let sum = 0;
    for (const byte of value) sum += byte;
    return { length: value.length, sum };
  }
  if (ArrayBuffer.isView(value)) return Array.from(value);
  if (Array.isArray(value)) return value.map(summarise);
  if (typeof value === "bigint") return value.toString();
  if (value && typeof value === "object") return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, summarise(v)]));
  return value;
}

const decoders = new Map();
const out = { profile: reader.header.profile, library: reader.header.library,
  message_count: Number(reader.statistics?.messageCount ?? -1), chunk_count: reader.chunkIndexes.length, channels: [], messages: [] };
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  out.channels.push({ id, topic: channel.topic, type: schema.name, encoding: channel.messageEncoding,
    schema_encoding: schema.encoding, metadata: Object.fromEntries(channel.metadata) });
  decoders.set(id, new MessageReader(parse(new TextDecoder().decode(schema.data), { ros2: true })));
}
for await (const message of reader.readMessages()) {
  out.messages.push({ topic: reader.channelsById.get(message.channelId).topic, log_time: message.logTime.toString(),
    message: summarise(decoders.get(message.channelId).readMessage(message.data)) });
}
await handle.close();
process.stdout.write(JSON.stringify(out));
