// Decodes a qvsim recording as Foxglove does: @mcap/core reads the file, @foxglove/omgidl-parser
// parses each channel's embedded omgidl schema, @foxglove/omgidl-serialization decodes every
// message's CDR with it. No qvsim code is involved. Usage: node decode_recording.mjs FILE
//
// Prints one fact per line for the C++ test to compare with the run's own summary:
//   channel TOPIC SCHEMA_NAME COUNT
//   last TOPIC JSON              the last message of the channel, decoded (u64 as decimal strings)
//   sum TOPIC FIELD VALUE        sums over every message (see below)
//   decode_errors N
// Exits non-zero if the file or a schema cannot be read.
import { readFile } from "node:fs/promises";

import { McapStreamReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

import { decompressHandlers } from "./codecs.mjs";

const path = process.argv[2];
if (!path) {
  console.error("usage: node decode_recording.mjs FILE");
  process.exit(2);
}

const stream = new McapStreamReader({ validateCrcs: true, decompressHandlers });
stream.append(await readFile(path));
const schemas = new Map();
const channels = new Map(); // id -> { topic, schema, reader, count, last }
const sums = new Map(); // "TOPIC FIELD" -> number
let decodeErrors = 0;

const add = (topic, field, value) => {
  const key = `${topic} ${field}`;
  sums.set(key, (sums.get(key) ?? 0) + Number(value));
};

for (let record; (record = stream.nextRecord()); ) {
  if (record.type === "Schema") {
    schemas.set(record.id, record);
  } else if (record.type === "Channel" && !channels.has(record.id)) {
    const schema = schemas.get(record.schemaId);
    const text = new TextDecoder().decode(schema.data);
    const reader = new MessageReader(schema.name, parseIDL(text));
    channels.set(record.id, { topic: record.topic, schema: schema.name, reader, count: 0, last: undefined });
  } else if (record.type === "Message") {
    const c = channels.get(record.channelId);
    let m;
    try {
      m = c.reader.readMessage(record.data);
    } catch (e) {
      decodeErrors += 1;
      continue;
    }
    c.count += 1;
    c.last = m;
    add(c.topic, "header.seq", m.header.seq);
    add(c.topic, "header.sim_time_s", m.header.sim_time_s);
    if (c.topic === "qvsim/state") {
      add(c.topic, "energy_J", m.energy_J);
      add(c.topic, "q_BN[3]", m.q_BN[3]);
    } else if (c.topic === "qvsim/command") {
      add(c.topic, "torque_B[0]", m.torque_B[0]);
      add(c.topic, "wheel_torques.length", m.wheel_torques.length);
    } else if (c.topic === "qvsim/estimate") {
      add(c.topic, "covariance[0]", m.covariance[0]);
    } else if (c.topic === "qvsim/measurement/vector") {
      add(c.topic, "b_B[0]", m.b_B[0]);
    }
  }
}

const json = (v) => JSON.stringify(v, (_k, x) => (typeof x === "bigint" ? x.toString() : x));
for (const c of channels.values()) {
  console.log(`channel ${c.topic} ${c.schema} ${c.count}`);
  if (c.last !== undefined) console.log(`last ${c.topic} ${json(c.last)}`);
}
for (const [key, value] of sums) console.log(`sum ${key} ${value}`);
console.log(`decode_errors ${decodeErrors}`);
