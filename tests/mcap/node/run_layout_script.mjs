// Runs the user script of a Foxglove layout over a recording as Foxglove's app would feed it:
// the script's TypeScript type-checked (strict) and compiled by `typescript` (pinned), every
// message of its input topics
// decoded from its omgidl schema by @foxglove/omgidl-serialization (what the app uses), in file
// order, as { topic, receiveTime, message, schemaName }. Usage: node run_layout_script.mjs LAYOUT FILE
// Prints `output TICK V...` for each message the script returns: the numbers of its output's
// fields in declaration order, arrays flattened (integers as such, others to 17 significant digits).
// Exits non-zero if the layout has no single script, the script does not type-check, or the file
// cannot be read.
import { mkdtemp, readFile, rm, writeFile } from "node:fs/promises";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { pathToFileURL } from "node:url";

import { McapStreamReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import ts from "typescript";

import { decompressHandlers } from "./codecs.mjs";

const [layoutPath, file] = process.argv.slice(2);
if (!layoutPath || !file) {
  console.error("usage: node run_layout_script.mjs LAYOUT FILE");
  process.exit(2);
}
const scripts = Object.values(JSON.parse(await readFile(layoutPath, "utf8")).userNodes ?? {});
if (scripts.length !== 1) {
  console.error(`run_layout_script: expected one user script in ${layoutPath}, found ${scripts.length}`);
  process.exit(1);
}
const source = scripts[0].sourceCode;
// Type-checked first, strictly (the script is self-contained: it imports nothing), as Foxglove's
// editor would flag what it shows; then compiled to JavaScript.
const options = {
  module: ts.ModuleKind.ESNext,
  target: ts.ScriptTarget.ES2020,
  strict: true,
  noEmit: true,
  skipLibCheck: true, // the script is what is checked, not TypeScript's own lib files
};
const host = ts.createCompilerHost(options);
const hostGetSourceFile = host.getSourceFile;
host.getSourceFile = (name, version, ...rest) =>
  name === "script.ts" ? ts.createSourceFile(name, source, version) : hostGetSourceFile(name, version, ...rest);
const diagnostics = ts.getPreEmitDiagnostics(ts.createProgram(["script.ts"], options, host));
if (diagnostics.length) {
  for (const d of diagnostics) {
    const line = d.file && d.start !== undefined ? d.file.getLineAndCharacterOfPosition(d.start).line + 1 : "?";
    console.error(`script line ${line}: ${ts.flattenDiagnosticMessageText(d.messageText, "\n")}`);
  }
  process.exit(1);
}
const compiled = ts.transpileModule(source, {
  compilerOptions: { module: ts.ModuleKind.ESNext, target: ts.ScriptTarget.ES2020 },
});
const dir = await mkdtemp(join(tmpdir(), "qvsim_layout_script_"));
const modulePath = join(dir, "script.mjs");
await writeFile(modulePath, compiled.outputText);
const script = await import(pathToFileURL(modulePath).href);
await rm(dir, { recursive: true });

const stream = new McapStreamReader({ validateCrcs: true, decompressHandlers });
stream.append(await readFile(file));
const schemas = new Map();
const channels = new Map(); // id -> { topic, schemaName, reader }
const digits = (v) => (typeof v === "number" && !Number.isInteger(v) ? v.toPrecision(17) : String(v));
for (let record; (record = stream.nextRecord()); ) {
  if (record.type === "Schema") {
    schemas.set(record.id, record);
  } else if (record.type === "Channel" && !channels.has(record.id) && script.inputs.includes(record.topic)) {
    const schema = schemas.get(record.schemaId);
    const reader = new MessageReader(schema.name, parseIDL(new TextDecoder().decode(schema.data)));
    channels.set(record.id, { topic: record.topic, schemaName: schema.name, reader });
  } else if (record.type === "Message" && channels.has(record.channelId)) {
    const c = channels.get(record.channelId);
    let message;
    try {
      message = c.reader.readMessage(record.data);
    } catch {
      continue; // the app skips what does not decode too
    }
    const receiveTime = { sec: Number(record.logTime / 1000000000n), nsec: Number(record.logTime % 1000000000n) };
    const out = script.default({ topic: c.topic, receiveTime, message, schemaName: c.schemaName });
    if (out !== undefined) {
      console.log(["output", ...Object.values(out).flat().map(digits)].join(" "));
    }
  }
}
