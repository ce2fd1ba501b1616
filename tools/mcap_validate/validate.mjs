// Read a horizon_plugin log with @mcap/core (Foxglove's TypeScript MCAP library) and report
// what an independent reader sees: the summary (statistics, chunk indexes), every message read
// through the indexes with chunk CRCs checked, and a linear pass with the data-section CRC
// checked. Messages of a ros2msg schema in the cdr encoding are decoded with Foxglove's own ROS 2
// decoder (@foxglove/rosmsg parses the schema, @foxglove/rosmsg2-serialization reads the CDR), as
// Foxglove does when it opens the file; every message must decode, and the first of each topic is
// printed. Prints one JSON object; exits 1 on any error.
import { readFile } from "node:fs/promises";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parse as parseMessageDefinition } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import { decompress } from "fzstd";

const plain = (v) =>
  JSON.parse(JSON.stringify(v, (_k, x) => (typeof x === "bigint" ? String(x) : ArrayBuffer.isView(x) ? [...x] : x)));

const path = process.argv[2];
const decompressHandlers = {
  zstd: (data, size) => decompress(data, new Uint8Array(Number(size))),
};

try {
  const buf = await readFile(path);
  const readable = {
    size: async () => BigInt(buf.byteLength),
    read: async (offset, size) => buf.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const indexed = {};
  const decoded = {};
  const firstDecoded = {};
  const readers = new Map();
  let lastTime = -1n;
  let ordered = true;
  for await (const msg of reader.readMessages({ validateCrcs: true })) {
    const channel = reader.channelsById.get(msg.channelId);
    const topic = channel.topic;
    indexed[topic] = (indexed[topic] ?? 0) + 1;
    if (msg.logTime < lastTime) ordered = false;
    lastTime = msg.logTime;
    const schema = reader.schemasById.get(channel.schemaId);
    if (schema && schema.encoding === "ros2msg" && channel.messageEncoding === "cdr") {
      let mr = readers.get(schema.id);
      if (!mr) {
        const text = new TextDecoder().decode(schema.data);
        mr = new MessageReader(parseMessageDefinition(text, { ros2: true }));
        readers.set(schema.id, mr);
      }
      const value = mr.readMessage(msg.data);
      decoded[topic] = (decoded[topic] ?? 0) + 1;
      if (!(topic in firstDecoded)) firstDecoded[topic] = plain(value);
    }
  }
  const stats = reader.statistics;
  const statCounts = {};
  for (const [id, n] of stats.channelMessageCounts) {
    statCounts[reader.channelsById.get(id).topic] = Number(n);
  }
  const metadata = [];
  for await (const m of reader.readMetadata()) metadata.push({ name: m.name, keys: [...m.metadata.keys()] });
  const attachments = [];
  for await (const a of reader.readAttachments({ validateCrcs: true })) attachments.push(a.name);

  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(buf);
  const linear = {};
  let records = 0;
  let footer = false;
  for (let rec; (rec = stream.nextRecord()); ) {
    records += 1;
    if (rec.type === "Message") {
      const topic = reader.channelsById.get(rec.channelId).topic;
      linear[topic] = (linear[topic] ?? 0) + 1;
    }
    if (rec.type === "Footer") footer = true;
  }
  const out = {
    ok: true,
    profile: reader.header.profile,
    messageCount: Number(stats.messageCount),
    chunkCount: Number(stats.chunkCount),
    chunkIndexes: reader.chunkIndexes.length,
    statisticsCounts: statCounts,
    indexedCounts: indexed,
    decodedCounts: decoded,
    firstDecoded,
    linearCounts: linear,
    logTimeOrdered: ordered,
    messageStartTime: String(stats.messageStartTime),
    messageEndTime: String(stats.messageEndTime),
    dataSectionCrc: reader.dataSectionCrc ?? null,
    footer,
    streamDone: stream.done(),
    records,
    metadata,
    attachments,
    schemas: [...reader.schemasById.values()].map((s) => ({ name: s.name, encoding: s.encoding })),
  };
  process.stdout.write(JSON.stringify(out) + "\n");
} catch (err) {
  process.stdout.write(JSON.stringify({ ok: false, error: String(err) }) + "\n");
  process.exit(1);
}
