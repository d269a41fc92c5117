// Writes, with Foxglove's writer (@mcap/core's McapWriter), a file with what other tools put in
// recordings and qvsim's writer does not: two channels on one topic, an attachment, metadata,
// zstd chunks. Usage: node write_features.mjs OUT
// Messages: 30 on topic /shared, alternately on channel 1 (metadata publisher=a) and channel 2
// (publisher=b), message i with sequence i, log time 1000 + i, data [i, i+1, i+2]; the attachment
// "calibration.yaml" (application/yaml) holds the 19 bytes "gain: 2\nbias: 0.25\n"; metadata
// "versions" {writer: "@mcap/core"}. The C++ test knows these values independently.
import { open } from "node:fs/promises";

import { McapWriter } from "@mcap/core";

import { compressors } from "./codecs.mjs";

const [output] = process.argv.slice(2);
if (!output) {
  console.error("usage: node write_features.mjs OUT");
  process.exit(2);
}
const handle = await open(output, "w");
let position = 0n;
const writer = new McapWriter({
  writable: {
    position: () => position,
    write: async (buffer) => {
      await handle.write(buffer);
      position += BigInt(buffer.byteLength);
    },
  },
  useChunks: true,
  chunkSize: 200,
  startChannelId: 1,
  compressChunk: compressors.zstd,
});
await writer.start({ profile: "", library: "@mcap/core features" });
const schemaId = await writer.registerSchema({ name: "m::A", encoding: "omgidl", data: new TextEncoder().encode("x") });
const channels = [];
for (const publisher of ["a", "b"]) {
  channels.push(
    await writer.registerChannel({ topic: "/shared", messageEncoding: "cdr", schemaId, metadata: new Map([["publisher", publisher]]) }),
  );
}
for (let i = 0; i < 30; ++i) {
  await writer.addMessage({
    channelId: channels[i % 2],
    sequence: i,
    logTime: BigInt(1000 + i),
    publishTime: BigInt(1000 + i),
    data: new Uint8Array([i, i + 1, i + 2]),
  });
}
await writer.addAttachment({
  name: "calibration.yaml",
  logTime: 5n,
  createTime: 6n,
  mediaType: "application/yaml",
  data: new TextEncoder().encode("gain: 2\nbias: 0.25\n"),
});
await writer.addMetadata({ name: "versions", metadata: new Map([["writer", "@mcap/core"]]) });
await writer.end();
await handle.close();
