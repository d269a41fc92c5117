// Independent check of a qvsim MCAP file with Foxglove's own reader (@mcap/core), the library
// Foxglove's app uses. Usage: node check_mcap.mjs FILE
//
// Prints one fact per line (space separated, topics have no spaces), for the C++ test to compare:
//   stream complete true|false          the stream reader reached Footer + magic
//   stream messages N
//   stream channel TOPIC SCHEMA_NAME SCHEMA_ENCODING MESSAGE_ENCODING COUNT DATA_CRC
//   stream metadata NAME KEY_COUNT
//   stream attachment NAME MEDIA_TYPE SIZE DATA_CRC
//   stream data_section_crc ok|mismatch|absent
//   indexed messages N                  (only for complete files: through the summary and index)
//   indexed channel TOPIC COUNT DATA_CRC
//   indexed statistics MESSAGE_COUNT START_NS END_NS
//   indexed metadata NAME KEY_COUNT
//   indexed attachments N                (Attachment Index records in the summary)
// DATA_CRC is zlib's CRC-32 of the channel's message payloads concatenated in file order.
// Exits non-zero, with the reader's error on stderr, if @mcap/core rejects the file.
import { open, readFile } from "node:fs/promises";
import { crc32 } from "node:zlib";

import { McapIndexedReader, McapStreamReader } from "@mcap/core";

import { decompressHandlers } from "./codecs.mjs";

const path = process.argv[2];
if (!path) {
  console.error("usage: node check_mcap.mjs FILE");
  process.exit(2);
}

const bytes = await readFile(path);

// Linear pass: the stream reader validates chunk CRCs and that every message has a channel.
const stream = new McapStreamReader({ validateCrcs: true, decompressHandlers });
stream.append(bytes);
const channels = new Map(); // id -> { channel, count, crc }
const schemas = new Map();
const metadata = [];
const attachments = [];
let messages = 0;
let dataEnd;
for (let record; (record = stream.nextRecord()); ) {
  switch (record.type) {
    case "Schema":
      schemas.set(record.id, record);
      break;
    case "Channel":
      if (!channels.has(record.id)) channels.set(record.id, { channel: record, count: 0, crc: 0 });
      break;
    case "Message": {
      const c = channels.get(record.channelId);
      c.count += 1;
      c.crc = crc32(record.data, c.crc);
      messages += 1;
      break;
    }
    case "Metadata":
      metadata.push(record);
      break;
    case "Attachment":
      attachments.push(record);
      break;
    case "DataEnd":
      dataEnd = record;
      break;
    default:
      break;
  }
}
console.log(`stream complete ${stream.done()}`);
console.log(`stream messages ${messages}`);
for (const { channel, count, crc } of channels.values()) {
  const schema = schemas.get(channel.schemaId);
  console.log(
    `stream channel ${channel.topic} ${schema?.name ?? "-"} ${schema?.encoding ?? "-"} ` +
      `${channel.messageEncoding} ${count} ${crc >>> 0}`,
  );
}
for (const m of metadata) console.log(`stream metadata ${m.name} ${m.metadata.size}`);
for (const a of attachments) {
  console.log(`stream attachment ${a.name} ${a.mediaType} ${a.data.byteLength} ${crc32(a.data) >>> 0}`);
}

if (!stream.done()) process.exit(0);

// Random access pass: footer -> summary -> chunk indexes -> chunks, as Foxglove opens files.
const handle = await open(path, "r");
const readable = {
  size: async () => BigInt((await handle.stat()).size),
  read: async (offset, size) => {
    const buffer = Buffer.alloc(Number(size));
    await handle.read(buffer, 0, Number(size), Number(offset));
    return buffer;
  },
};
const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
if (dataEnd === undefined || dataEnd.dataSectionCrc === 0) {
  console.log("stream data_section_crc absent");
} else {
  const ok = crc32(bytes.subarray(0, Number(indexed.dataEndOffset))) >>> 0 === dataEnd.dataSectionCrc;
  console.log(`stream data_section_crc ${ok ? "ok" : "mismatch"}`);
}
const counts = new Map();
let indexedMessages = 0;
for await (const m of indexed.readMessages({ validateCrcs: true })) {
  const c = counts.get(m.channelId) ?? { count: 0, crc: 0 };
  c.count += 1;
  c.crc = crc32(m.data, c.crc);
  counts.set(m.channelId, c);
  indexedMessages += 1;
}
console.log(`indexed messages ${indexedMessages}`);
for (const [id, channel] of indexed.channelsById) {
  const c = counts.get(id) ?? { count: 0, crc: 0 };
  console.log(`indexed channel ${channel.topic} ${c.count} ${c.crc >>> 0}`);
}
const st = indexed.statistics;
if (st) console.log(`indexed statistics ${st.messageCount} ${st.messageStartTime} ${st.messageEndTime}`);
for await (const m of indexed.readMetadata()) console.log(`indexed metadata ${m.name} ${m.metadata.size}`);
console.log(`indexed attachments ${indexed.attachmentIndexes.length}`);
await handle.close();
