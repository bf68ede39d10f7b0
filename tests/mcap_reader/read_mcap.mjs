// Reads an MCAP file with @mcap/core, an implementation independent of the project's writer.
//   node read_mcap.mjs indexed FILE   # seeks through the summary and message indexes
//   node read_mcap.mjs stream FILE    # reads records in order; tolerates a missing summary
//   node read_mcap.mjs chunks FILE    # walks the top-level records by hand (not @mcap/core):
//                                     # the complete chunks and the messages they hold
//   node read_mcap.mjs without FILE AGENT OUT  # writes OUT (@mcap/core's writer): FILE less the
//                                     # herding/command messages of AGENT (a recorder that never
//                                     # heard it)
// Prints one JSON object: schemas, channels, message count (and whether the stream ended).
import { McapIndexedReader, McapStreamReader, McapWriter } from "@mcap/core";
import { open, readFile, writeFile } from "node:fs/promises";

const [mode, path] = process.argv.slice(2);
if (!mode || !path) {
  console.error("usage: node read_mcap.mjs indexed|stream|chunks FILE | without FILE AGENT OUT");
  process.exit(2);
}
try {
  if (mode === "indexed") {
    const handle = await open(path, "r");
    const { size } = await handle.stat();
    const readable = {
      size: async () => BigInt(size),
      read: async (offset, length) => {
        const buffer = new Uint8Array(Number(length));
        await handle.read(buffer, 0, Number(length), Number(offset));
        return buffer;
      },
    };
    const reader = await McapIndexedReader.Initialize({ readable });
    const perChannel = {};
    let messages = 0;
    for await (const message of reader.readMessages()) {
      messages++;
      const topic = reader.channelsById.get(message.channelId).topic;
      perChannel[topic] = (perChannel[topic] ?? 0) + 1;
    }
    console.log(JSON.stringify({
      schemas: [...reader.schemasById.values()].map((s) => `${s.name} (${s.encoding})`),
      channels: [...reader.channelsById.values()].map((c) => `${c.topic} (${c.messageEncoding})`),
      chunks: reader.chunkIndexes.length,
      messages,
      statistics_messages: Number(reader.statistics?.messageCount ?? -1),
      per_channel: perChannel,
    }));
    await handle.close();
  } else if (mode === "without") {
    const [agent, out] = process.argv.slice(4);
    const reader = new McapStreamReader({ validateCrcs: true });
    reader.append(await readFile(path));
    const parts = [];
    let size = 0n;
    const writer = new McapWriter({ writable: { position: () => size, write: async (b) => { parts.push(b.slice()); size += BigInt(b.length); } } });
    await writer.start({ profile: "", library: "read_mcap without" });
    const schemaIds = new Map(), channelIds = new Map(), topics = new Map();
    let kept = 0, dropped = 0;
    // A Command's CDR: 4 header bytes, then agent_id as a uint32 length (with its NUL) and its chars.
    const agentOf = (d) => Buffer.from(d.subarray(8, 8 + new DataView(d.buffer, d.byteOffset).getUint32(4, true) - 1)).toString();
    for (let record; (record = reader.nextRecord()) !== undefined;) {
      if (record.type === "Schema") {
        schemaIds.set(record.id, await writer.registerSchema({ name: record.name, encoding: record.encoding, data: record.data }));
      } else if (record.type === "Channel") {
        topics.set(record.id, record.topic);
        channelIds.set(record.id, await writer.registerChannel({
          schemaId: schemaIds.get(record.schemaId) ?? 0, topic: record.topic, messageEncoding: record.messageEncoding, metadata: record.metadata,
        }));
      } else if (record.type === "Message") {
        if (topics.get(record.channelId) === "herding/command" && agentOf(record.data) === agent) { dropped++; continue; }
        await writer.addMessage({ ...record, channelId: channelIds.get(record.channelId) });
        kept++;
      }
    }
    await writer.end();
    await writeFile(out, Buffer.concat(parts));
    console.log(JSON.stringify({ kept, dropped }));
  } else if (mode === "chunks") {
    // Records are opcode (1 byte), length (uint64 LE), body; a chunk body is start and end time,
    // uncompressed size and CRC, a compression string, then its records. Stops at the first
    // record the file does not hold whole (a cut file's tail).
    const data = await readFile(path);
    const view = new DataView(data.buffer, data.byteOffset, data.byteLength);
    const u64 = (at) => Number(view.getBigUint64(at, true));
    let at = 8, chunks = 0, messages = 0;
    while (at + 9 <= data.length) {
      const opcode = data[at], length = u64(at + 1), body = at + 9;
      if (body + length > data.length) break;
      if (opcode === 0x06) {
        const compression = view.getUint32(body + 28, true);
        if (compression !== 0) throw new Error("compressed chunk");
        const recordsLength = u64(body + 32);
        for (let r = body + 40; r + 9 <= body + 40 + recordsLength; r += 9 + u64(r + 1)) {
          if (data[r] === 0x05) messages++;
        }
        chunks++;
      }
      at = body + length;
    }
    console.log(JSON.stringify({ chunks, messages, tail_bytes: data.length - at }));
  } else {
    const reader = new McapStreamReader({ validateCrcs: true });
    reader.append(await readFile(path));
    let messages = 0, schemas = 0, channels = 0;
    for (let record; (record = reader.nextRecord()) !== undefined;) {
      if (record.type === "Message") messages++;
      else if (record.type === "Schema") schemas++;
      else if (record.type === "Channel") channels++;
    }
    console.log(JSON.stringify({ schemas, channels, messages, complete: reader.done() }));
  }
} catch (error) {
  console.error(`read_mcap: ${path}: ${error.message}`);
  process.exit(1);
}
