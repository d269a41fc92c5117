// Re-writes an MCAP file with Foxglove's writer (@mcap/core's McapWriter), each chunk compressed
// as asked, as `mcap compress` or a Foxglove export would leave a qvsim recording.
// Usage: node rewrite_mcap.mjs IN OUT zstd|lz4|none
// Carries the header, schemas, channels, messages (in file order, every field) and metadata; the
// writer makes its own chunks, indexes and summary. Exits non-zero if either side fails.
import { open, readFile } from "node:fs/promises";

import { McapStreamReader, McapWriter } from "@mcap/core";

import { compressors, decompressHandlers } from "./codecs.mjs";

const [input, output, compression] = process.argv.slice(2);
if (!input || !output || !["zstd", "lz4", "none"].includes(compression)) {
  console.error("usage: node rewrite_mcap.mjs IN OUT zstd|lz4|none");
  process.exit(2);
}

const handle = await open(output, "w");
let position = 0n;
const writable = {
  position: () => position,
  write: async (buffer) => {
    await handle.write(buffer);
    position += BigInt(buffer.byteLength);
  },
};
const writer = new McapWriter({
  writable,
  useChunks: true,
  chunkSize: 256 * 1024,
  startChannelId: 1, // as qvsim numbers them, so that ids compare too
  compressChunk: compression === "none" ? undefined : compressors[compression],
});

const stream = new McapStreamReader({ validateCrcs: true, decompressHandlers });
stream.append(await readFile(input));
const schemaIds = new Map();
const channelIds = new Map();
for (let record; (record = stream.nextRecord()); ) {
  switch (record.type) {
    case "Header":
      await writer.start({ profile: record.profile, library: `${record.library}; rewritten by @mcap/core` });
      break;
    case "Schema":
      if (!schemaIds.has(record.id)) {
        schemaIds.set(record.id, await writer.registerSchema({ name: record.name, encoding: record.encoding, data: record.data }));
      }
      break;
    case "Channel":
      if (!channelIds.has(record.id)) {
        channelIds.set(
          record.id,
          await writer.registerChannel({
            topic: record.topic,
            messageEncoding: record.messageEncoding,
            schemaId: record.schemaId === 0 ? 0 : schemaIds.get(record.schemaId),
            metadata: record.metadata,
          }),
        );
      }
      break;
    case "Message":
      await writer.addMessage({ ...record, channelId: channelIds.get(record.channelId) });
      break;
    case "Metadata":
      await writer.addMetadata({ name: record.name, metadata: record.metadata });
      break;
    default:
      break;
  }
}
if (!stream.done()) {
  console.error(`rewrite_mcap: ${input} ends before its Footer`);
  process.exit(1);
}
await writer.end();
await handle.close();
