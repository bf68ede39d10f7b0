// Clients of herd_logger serve for tests/serve_test.sh.
//   node client.mjs watch URL OUT.json [--pause-after N] [--resume-file F] [--max-pause S] [--kill-after N] [--deadline S]
//     @foxglove/ws-protocol: lists the channels, subscribes to herding/world_state (and /scene),
//     decodes each state with @foxglove/omgidl-serialization and writes what it got to OUT.json at
//     the end of the run (a FINISHED state) or the deadline. Prints "subscribed" once subscribed.
//     --pause-after N: stops reading its socket after N states, until F exists or S s have passed
//     (a server closes a client that answers no ping for 60 s); --kill-after N:
//     SIGKILLs itself after N states (an abrupt disconnect).
//   node client.mjs malformed URL OUT.json: a raw WebSocket client sending bad messages.
//   node client.mjs check OUT.json TRAJECTORY.csv: the states against the run's trajectory.
import wsProtocol from "@foxglove/ws-protocol";  // CommonJS packages: their default export
import omgidlParser from "@foxglove/omgidl-parser";
import omgidlSerialization from "@foxglove/omgidl-serialization";
import WebSocket from "ws";
import fs from "node:fs";

const { FoxgloveClient } = wsProtocol;
const { parseIDL } = omgidlParser;
const { MessageReader } = omgidlSerialization;

const [mode, ...rest] = process.argv.slice(2);
const opt = (name, fallback) => {
  const i = rest.indexOf(name);
  return i >= 0 ? rest[i + 1] : fallback;
};
const nowNs = () => (performance.timeOrigin + performance.now()) * 1e6;
const PHASES = ["PHASE_JOINING", "PHASE_RUNNING", "PHASE_FINISHED"];

function watch(url, out) {
  const pauseAfter = Number(opt("--pause-after", 0));
  const resumeFile = opt("--resume-file", "");
  const maxPause = Number(opt("--max-pause", 0));
  const killAfter = Number(opt("--kill-after", 0));
  const deadline = Number(opt("--deadline", 120));
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const result = { serverInfo: null, channels: [], statuses: [], states: [], scenes: 0, paused_at: null, resumed_at: null, others: {} };
  let reader = null, worldSub = null, sceneSub = null, finished = false, paused = false;
  const others = new Map();  // subscription id -> topic and its reader
  const done = () => {
    fs.writeFileSync(out, JSON.stringify(result));
    process.exit(0);
  };
  setTimeout(done, deadline * 1000);
  client.on("serverInfo", (info) => { result.serverInfo = info; });
  client.on("status", (s) => result.statuses.push(s));
  client.on("error", (e) => { console.error("client error:", e.message); });
  client.on("close", () => { if (!finished) console.error("connection closed"); done(); });
  client.on("advertise", (channels) => {
    for (const c of channels) result.channels.push({ id: c.id, topic: c.topic, encoding: c.encoding, schemaName: c.schemaName, schemaEncoding: c.schemaEncoding, schemaBytes: c.schema.length });
    const world = channels.find((c) => c.topic === "herding/world_state");
    const scene = channels.find((c) => c.topic === "/scene");
    if (world && worldSub === null) {
      reader = new MessageReader(world.schemaName, parseIDL(world.schema));
      worldSub = client.subscribe(world.id);
    }
    if (scene && sceneSub === null) sceneSub = client.subscribe(scene.id);
    // --all: the other channels too, each decoded with its own schema (counted in result.others).
    if (rest.includes("--all")) {
      for (const c of channels) {
        if (c === world || c === scene) continue;
        others.set(client.subscribe(c.id), { topic: c.topic, reader: new MessageReader(c.schemaName, parseIDL(c.schema)) });
      }
    }
    if (worldSub !== null && sceneSub !== null) console.log("subscribed");
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const received = nowNs();
    if (subscriptionId === sceneSub) {
      JSON.parse(new TextDecoder().decode(data));
      result.scenes += 1;
      return;
    }
    if (others.has(subscriptionId)) {
      const o = others.get(subscriptionId);
      const m = o.reader.readMessage(data);
      const key = o.topic + (m.agent_id !== undefined ? " " + m.agent_id : "");
      result.others[key] = (result.others[key] || 0) + 1;
      return;
    }
    if (subscriptionId !== worldSub) return;
    const s = reader.readMessage(data);
    const phase = typeof s.phase === "number" ? PHASES[s.phase] : s.phase;
    result.states.push({
      step: Number(s.step), time: s.time, phase, outcome: s.outcome,
      serve_ns: Number(timestamp), client_ns: received,
      agents: s.agents.map((a) => [a.id, a.position.x, a.position.y, a.velocity.x, a.velocity.y]),
    });
    const n = result.states.length;
    if (killAfter && n >= killAfter) process.kill(process.pid, "SIGKILL");
    if (pauseAfter && n >= pauseAfter && !paused && result.resumed_at === null) {
      paused = true;
      result.paused_at = n;
      ws._socket.pause();  // stop reading: the kernel buffers fill, then the server's writes stall
      const pausedAt = Date.now();
      const poll = setInterval(() => {
        if (fs.existsSync(resumeFile) || (maxPause > 0 && Date.now() - pausedAt > maxPause * 1000)) {
          clearInterval(poll);
          paused = false;
          result.resumed_at = result.states.length;
          ws._socket.resume();
        }
      }, 20);
    }
    if (phase === "PHASE_FINISHED" && !finished) {
      finished = true;
      setTimeout(done, 200);
    }
  });
}

function malformed(url, out) {
  const ws = new WebSocket(url, ["foxglove.websocket.v1"]);
  const got = { protocol: null, ops: [], statuses: [], binary: 0 };
  let channels = [];
  const bad = [
    "this is not JSON",
    "[1, 2, 3]",
    '{"no_op": true}',
    '{"op": 42}',
    '{"op": "bogus"}',
    '{"op": "subscribe"}',
    '{"op": "subscribe", "subscriptions": [{"id": 1, "channelId": 99999}]}',
    '{"op": "subscribe", "subscriptions": [{"id": "x", "channelId": 1}]}',
    '{"op": "subscribe", "subscriptions": [{"id": -1, "channelId": 1}]}',
    '{"op": "unsubscribe", "subscriptionIds": [12345]}',
    '{"op": "unsubscribe", "subscriptionIds": "all"}',
    '{"op": "advertise", "channels": []}',
  ];
  ws.on("open", () => { got.protocol = ws.protocol; });
  ws.on("message", (data, isBinary) => {
    if (isBinary) { got.binary += 1; return; }
    const m = JSON.parse(data.toString());
    got.ops.push(m.op);
    if (m.op === "status") got.statuses.push(m);
    if (m.op === "advertise") {
      channels = m.channels;
      for (const b of bad) ws.send(b);
      ws.send(Buffer.from([1, 2, 3, 4, 5]), { binary: true });
      // Then a good subscription, and one again with the same id (a warning).
      const world = channels.find((c) => c.topic === "herding/world_state");
      ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 7, channelId: world.id }] }));
      ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 7, channelId: world.id }] }));
      console.log("subscribed");
    }
  });
  const done = () => { fs.writeFileSync(out, JSON.stringify(got)); process.exit(0); };
  ws.on("close", done);
  ws.on("error", (e) => { console.error(e.message); done(); });
  setTimeout(done, Number(opt("--deadline", 60)) * 1000);
  // The shell ends it once states arrive (SIGTERM): write what was seen.
  process.on("SIGTERM", done);
}

// trajectory.csv: t,id,x,y,vx,vy; one row per agent per state, state k in the k-th block.
function check(outFile, csvFile) {
  const got = JSON.parse(fs.readFileSync(outFile, "utf8"));
  const rows = fs.readFileSync(csvFile, "utf8").trim().split("\n").slice(1).map((l) => l.split(","));
  const agents = got.states.length ? got.states[0].agents.length : 0;
  let compared = 0, mismatched = 0, maxDiff = 0, firstBad = null;
  for (const s of got.states) {
    const block = rows.slice(s.step * agents, (s.step + 1) * agents);
    if (block.length !== agents) { mismatched++; firstBad ??= `step ${s.step}: no rows`; continue; }
    s.agents.forEach((a, i) => {
      const r = block[i];
      const diffs = [1, 2, 3, 4].map((k) => Math.abs(Number(r[k + 1]) - a[k]));
      const d = Math.max(...diffs);
      maxDiff = Math.max(maxDiff, d);
      if (r[1] !== a[0] || d > 1e-12) { mismatched++; firstBad ??= `step ${s.step} ${a[0]}: got ${a.slice(1)} file ${r.slice(1)}`; }
      compared++;
    });
  }
  const lat = got.states.filter((s) => s.phase === "PHASE_RUNNING").map((s) => (s.client_ns - s.serve_ns) / 1e6).sort((x, y) => x - y);
  const q = (p) => (lat.length ? lat[Math.min(lat.length - 1, Math.floor(p * lat.length))] : NaN);
  const steps = new Set(got.states.map((s) => s.step));
  console.log(JSON.stringify({
    states: got.states.length, distinct_steps: steps.size, rows: rows.length / Math.max(1, agents),
    compared, mismatched, max_abs_diff: maxDiff, first_mismatch: firstBad,
    last_phase: got.states.length ? got.states[got.states.length - 1].phase : null,
    channels: got.channels.map((c) => `${c.topic} ${c.encoding} ${c.schemaEncoding} ${c.schemaName}`),
    scenes: got.scenes, others: got.others, statuses: got.statuses.length, paused_at: got.paused_at, resumed_at: got.resumed_at,
    latency_ms: { n: lat.length, median: q(0.5), p90: q(0.9), p99: q(0.99), max: lat[lat.length - 1] },
  }));
}

if (mode === "watch") watch(rest[0], rest[1]);
else if (mode === "malformed") malformed(rest[0], rest[1]);
else if (mode === "check") check(rest[0], rest[1]);
else { console.error("usage: client.mjs watch|malformed|check ..."); process.exit(2); }
