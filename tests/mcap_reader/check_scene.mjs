// The scene channel of a recording, read with @mcap/core: every message validates (ajv) against
// the foxglove.SceneUpdate JSON schema Foxglove publishes (@foxglove/schemas), the recorded schema
// is that same schema, and the agents' positions equal trajectory.csv's rows of the same time.
//   node check_scene.mjs FILE.mcap TRAJECTORY.csv
// Prints one JSON object of counts; exits 1 on the first message that fails.
import { McapIndexedReader } from "@mcap/core";
import Ajv from "ajv";
import { open, readFile } from "node:fs/promises";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const [path, trajectoryPath] = process.argv.slice(2);
const published = JSON.parse(await readFile(require.resolve("@foxglove/schemas/schemas/jsonschema/SceneUpdate.json"), "utf8"));
const validate = new Ajv({ strict: false, allErrors: true }).compile(published);

// trajectory.csv: "t,id,x,y,vx,vy" -> rows[t][id] = [x, y] (the numbers as written: exact).
const rows = new Map();
for (const line of (await readFile(trajectoryPath, "utf8")).split("\n").slice(1)) {
  if (!line) continue;
  const [t, id, x, y] = line.split(",");
  if (!rows.has(t)) rows.set(t, new Map());
  rows.get(t).set(id, [Number(x), Number(y)]);
}

const handle = await open(path, "r");
const { size } = await handle.stat();
const reader = await McapIndexedReader.Initialize({
  readable: {
    size: async () => BigInt(size),
    read: async (offset, length) => {
      const buffer = new Uint8Array(Number(length));
      await handle.read(buffer, 0, Number(length), Number(offset));
      return buffer;
    },
  },
});
const channel = [...reader.channelsById.values()].find((c) => c.topic === "/scene");
const fail = (why) => { console.error(`check_scene: ${why}`); process.exit(1); };
if (!channel) fail("no /scene channel");
const schema = reader.schemasById.get(channel.schemaId);
const sameSchema = schema.name === "foxglove.SceneUpdate" && schema.encoding === "jsonschema" &&
  JSON.stringify(JSON.parse(new TextDecoder().decode(schema.data))) === JSON.stringify(published);
let messages = 0, agentsChecked = 0, statesMatched = 0;
let lastTime = null;
for await (const m of reader.readMessages({ topics: ["/scene"] })) {
  messages++;
  const scene = JSON.parse(new TextDecoder().decode(m.data));
  if (!validate(scene)) fail(`message ${messages} does not validate: ${JSON.stringify(validate.errors).slice(0, 400)}`);
  const agents = scene.entities.find((e) => e.id === "agents");
  if (!agents || agents.frame_id !== "world") fail(`message ${messages}: no agents entity in frame world`);
  const ts = agents.timestamp;
  const t = ts.sec + ts.nsec / 1e9;
  const status = Object.fromEntries(scene.entities.find((e) => e.id === "status").metadata.map((kv) => [kv.key, kv.value]));
  const row = rows.get(status.time);
  if (!row) fail(`message ${messages}: no trajectory row at t = ${status.time}`);
  if (Math.abs(t - Number(status.time)) > 1e-6) fail(`message ${messages}: timestamp ${t} is not the state's time ${status.time}`);
  for (const kv of agents.metadata) {
    const [x, y] = kv.value.split(",").map(Number);
    const want = row.get(kv.key);
    if (!want || want[0] !== x || want[1] !== y) fail(`message ${messages}: ${kv.key} at ${x},${y}, trajectory.csv says ${want}`);
    agentsChecked++;
  }
  // The spheres are drawn where the metadata says (same order as the agents).
  agents.spheres.forEach((s, i) => {
    const [x, y] = agents.metadata[i].value.split(",").map(Number);
    if (s.pose.position.x !== x || s.pose.position.y !== y) fail(`message ${messages}: sphere ${i} is not at its agent`);
  });
  statesMatched++;
  lastTime = status.time;
}
await handle.close();
console.log(JSON.stringify({ messages, sameSchema, agentsChecked, statesMatched, lastTime }));
