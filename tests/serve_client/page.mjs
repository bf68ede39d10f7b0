// The viewer page in Debian's headless Chromium (playwright-core drives /usr/bin/chromium):
//   node page.mjs URL OUT.json SCREENSHOT.png [--deadline S]
// Opens the page, prints "page connected" once its WebSocket is open, then takes snapshots of what
// it drew (#state) together with the canvas pixel at each agent's marker, until the page shows a
// FINISHED state (or the deadline), and writes them to OUT.json.
//   node page.mjs check OUT.json TRAJECTORY.csv: the drawn agents against the run's trajectory.
import { chromium } from "playwright-core";
import fs from "node:fs";

const args = process.argv.slice(2);

async function watch(url, out, shot, deadline) {
  const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || "/usr/bin/chromium", args: ["--no-sandbox"] });
  const snapshots = [];
  try {
    const page = await browser.newPage({ viewport: { width: 900, height: 700 } });
    const errors = [];
    page.on("pageerror", (e) => errors.push(String(e)));
    await page.goto(url);
    const until = Date.now() + deadline * 1000;
    const snap = () => page.evaluate(() => {
      const s = JSON.parse(document.getElementById("state").textContent);
      const g = document.getElementById("canvas").getContext("2d");
      for (const a of s.agents || []) a.pixel = Array.from(g.getImageData(Math.floor(a.px), Math.floor(a.py), 1, 1).data);
      return s;
    });
    while (Date.now() < until) {
      const s = await snap();
      if (s.connected) break;
      await new Promise((r) => setTimeout(r, 50));
    }
    console.log("page connected");
    let last = null;
    while (Date.now() < until) {
      const s = await snap();
      if (s.step !== null && (!last || s.step !== last.step || s.phase !== last.phase)) snapshots.push(s);
      last = s;
      if (s.phase === "FINISHED") break;
      await new Promise((r) => setTimeout(r, 150));
    }
    await page.screenshot({ path: shot });
    fs.writeFileSync(out, JSON.stringify({ snapshots, errors }));
  } finally {
    await browser.close();
  }
}

function hex(color) {
  const m = /^#([0-9a-f]{2})([0-9a-f]{2})([0-9a-f]{2})$/i.exec(color);
  if (m) return [1, 2, 3].map((i) => parseInt(m[i], 16));
  const r = /rgba?\((\d+),(\d+),(\d+)/.exec(color.replace(/\s/g, ""));
  return r ? [1, 2, 3].map((i) => Number(r[i])) : null;
}

function check(out, csv) {
  const { snapshots, errors } = JSON.parse(fs.readFileSync(out, "utf8"));
  const rows = fs.readFileSync(csv, "utf8").trim().split("\n").slice(1).map((l) => l.split(","));
  let compared = 0, mismatched = 0, pixels = 0, pixelsWrong = 0, placed = 0, placedWrong = 0, first = null;
  for (const s of snapshots) {
    const n = s.agents.length;
    const block = rows.slice(s.step * n, (s.step + 1) * n);
    s.agents.forEach((a, i) => {
      compared++;
      const r = block[i];
      if (!r || r[1] !== a.id || Number(r[2]) !== a.x || Number(r[3]) !== a.y) {
        mismatched++;
        first ??= `step ${s.step} ${a.id}: drawn at ${a.x},${a.y}; file ${r}`;
      }
      // Where it was drawn: the page's own world-to-canvas transform (y up).
      placed++;
      const c = s.canvas;
      if (Math.abs(a.px - (c.ox + c.scale * a.x)) > 1e-6 || Math.abs(a.py - (c.oy - c.scale * a.y)) > 1e-6 ||
          a.px < 0 || a.py < 0 || a.px > c.width || a.py > c.height) placedWrong++;
      if (a.covered) return;
      pixels++;
      const want = hex(a.color);
      if (!want || want.some((v, k) => Math.abs(v - a.pixel[k]) > 8)) {
        pixelsWrong++;
        first ??= `step ${s.step} ${a.id}: pixel ${a.pixel} at ${a.px},${a.py}, colour ${a.color}`;
      }
    });
  }
  const last = snapshots[snapshots.length - 1] || {};
  console.log(JSON.stringify({
    snapshots: snapshots.length, steps: snapshots.map((s) => s.step).slice(0, 40), states_received: last.states,
    last_phase: last.phase, compared, mismatched, placed, placedWrong, pixels, pixelsWrong, first_mismatch: first,
    page_errors: errors, status_error: last.error ?? null, scenes: last.scenes,
  }));
}

if (args[0] === "check") check(args[1], args[2]);
else {
  const i = args.indexOf("--deadline");
  watch(args[0], args[1], args[2], i >= 0 ? Number(args[i + 1]) : 90).catch((e) => { console.error(e); process.exit(1); });
}
