// Chunk codecs for @mcap/core, from npm (pinned in package-lock.json): Foxglove's own WebAssembly
// builds of zstd and lz4 decompress, as Foxglove's app does; zstd compresses with the same
// package, lz4 with lz4js (pure JS; @foxglove/wasm-lz4 only decompresses). Both write standard
// frames (a zstd frame, an LZ4 frame), which is what the MCAP spec's "zstd" and "lz4" mean.
import zstd from "@foxglove/wasm-zstd";
import lz4 from "@foxglove/wasm-lz4";
import lz4js from "lz4js";

await zstd.isLoaded;
await lz4.isLoaded;

export const decompressHandlers = {
  zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
  lz4: (buffer, size) => lz4(buffer, Number(size)),
};

export const compressors = {
  zstd: (data) => ({ compression: "zstd", compressedData: zstd.compress(data) }),
  lz4: (data) => ({ compression: "lz4", compressedData: Uint8Array.from(lz4js.compress(data)) }),
};
