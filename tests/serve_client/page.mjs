// The viewer page in Debian's headless Chromium (playwright-core drives /usr/bin/chromium), as a
// person sees it, at two window sizes at once:
//   node page.mjs watch URL OUT_DIR [--deadline S]
// Opens the page at 1200x900 and at 800x600 and prints, as it goes (the test acts on them):
//   "pages connected"  both pages' WebSockets are open;
//   "run 1 seen"       both show the end of a run (FINISHED, its scene caught up); screenshots, then
//                      the large window is resized to 1000x700 and shot again;
//   "run 2 seen"       both show the end of another run (a new run id) on the same server;
//   "page lost"        the server went away and the page says so;
//   "page back"        the page connected again by itself.
// Snapshots of what the page drew (#state with `page` and the test's `stage`, the canvas pixels at each marker and label, the panel's
// DOM) go to OUT_DIR/page.json, screenshots to OUT_DIR/viewer_*.png.
//   node page.mjs check OUT_DIR/page.json RUN1_DIR RUN2_DIR: the snapshots against the runs'
//   trajectory.csv and summary.json; prints one JSON object of counts.
import { chromium } from "playwright-core";
import fs from "node:fs";
import path from "node:path";

const args = process.argv.slice(2);
const SIZES = [{ width: 1200, height: 900 }, { width: 800, height: 600 }];
const RESIZED = { width: 1000, height: 700 };
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// Runs in the page: #state, with the pixels under each marker and label, and the panel's layout.
function inspect() {
  const s = JSON.parse(document.getElementById("state").textContent);
  const g = document.getElementById("canvas").getContext("2d");
  for (const a of s.agents || []) a.pixel = Array.from(g.getImageData(Math.floor(a.px), Math.floor(a.py), 1, 1).data);
  const hex = (c) => [1, 3, 5].map((i) => parseInt(c.slice(i, i + 2), 16));
  for (const l of s.labels || []) {
    const [x0, y0, x1, y1] = l.box.map(Math.round);
    const want = hex(l.color);
    const d = g.getImageData(x0, y0, Math.max(1, x1 - x0), Math.max(1, y1 - y0)).data;
    l.pixels = 0;  // of the label's colour (its glyphs' cores; the edges blend into the halo)
    for (let i = 0; i < d.length; i += 4) if (want.every((v, k) => Math.abs(v - d[i + k]) <= 24)) l.pixels++;
  }
  const side = document.getElementById("side");
  const cells = [...side.querySelectorAll("td")];
  s.dom = {
    innerWidth: window.innerWidth, innerHeight: window.innerHeight,
    pageOverflowX: document.documentElement.scrollWidth - window.innerWidth,
    sideOverflowX: side.scrollWidth - side.clientWidth,
    cellsCut: cells.filter((c) => c.scrollWidth > c.clientWidth + 1).map((c) => c.textContent),
    legend: [...document.getElementById("legend").children].map((d) => d.textContent),
    agentRows: [...document.getElementById("agents").rows].map((r) => [...r.cells].map((c) => c.textContent)),
    ratioRows: [...document.getElementById("ratios").rows].map((r) => [...r.cells].map((c) => c.textContent)),
    sideText: side.innerText,
    banner: document.getElementById("banner").textContent,
  };
  return s;
}

async function watch(url, outDir, deadline) {
  const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || "/usr/bin/chromium", args: ["--no-sandbox"] });
  const until = Date.now() + deadline * 1000;
  const errors = [];
  const snapshots = [];  // {page, phase, size, ...#state}
  const result = () => fs.writeFileSync(path.join(outDir, "page.json"), JSON.stringify({ snapshots, errors }));
  try {
    const pages = [];
    for (const size of SIZES) {
      const page = await browser.newPage({ viewport: size });
      page.on("pageerror", (e) => errors.push(String(e)));
      await page.goto(url);
      pages.push({ page, size: { ...size }, name: `${size.width}x${size.height}`, last: null });
    }
    const snap = async (p, phase, keep = false) => {  // keep: whether or not it changed
      const s = await p.page.evaluate(inspect);
      Object.assign(s, { page: p.name, stage: phase, size: { ...p.size } });
      if (keep || !p.last || s.step !== p.last.step || s.phase !== p.last.phase || s.connected !== p.last.connected ||
          s.canvas.width !== p.last.canvas.width) snapshots.push(s);
      p.last = s;
      return s;
    };
    // Until every page's newest snapshot satisfies `done` (or the deadline, which fails the phase).
    const until_all = async (phase, done, who = pages) => {
      while (Date.now() < until) {
        let all = true;
        for (const p of who) all = done(await snap(p, phase), p) && all;
        if (all) return true;
        await sleep(150);
      }
      console.log(`deadline in phase ${phase}`);
      return false;
    };
    // A run's end as drawn: FINISHED, and the scene of that very state (it comes a little later).
    const ended = (s) => s.phase === "FINISHED" && s.metadata.step === String(s.step) && s.metadata.run_id === s.run_id;
    const shoot = (p, name) => p.page.screenshot({ path: path.join(outDir, `viewer_${name}.png`) });

    if (!(await until_all("connect", (s) => s.connected))) return;
    console.log("pages connected");
    if (!(await until_all("run1", ended))) return;
    for (const p of pages) { await snap(p, "run1_end", true); await shoot(p, p.name); }
    const big = pages[0];
    const widthBefore = big.last.canvas.width;
    await big.page.setViewportSize(RESIZED);
    big.size = { ...RESIZED };
    if (!(await until_all("resizing", (s) => s.dom.innerWidth === RESIZED.width && s.canvas.width !== widthBefore, [big]))) return;
    await snap(big, "resized", true);
    await shoot(big, `resized_${RESIZED.width}x${RESIZED.height}`);
    const first = big.last.run_id;
    console.log("run 1 seen");
    if (!(await until_all("run2", (s) => s.run_id !== first && ended(s)))) return;
    for (const p of pages) { await snap(p, "run2_end", true); await shoot(p, `run2_${p.size.width}x${p.size.height}`); }
    console.log("run 2 seen");
    if (!(await until_all("lost", (s) => !s.connected && s.banner.kind === "lost"))) return;
    for (const p of pages) await snap(p, "lost_end", true);
    await shoot(pages[1], "lost_800x600");
    console.log("page lost");
    if (!(await until_all("back", (s) => s.connected))) return;
    console.log("page back");
  } finally {
    result();
    await browser.close();
  }
}

const rgbOf = (color) => [1, 3, 5].map((i) => parseInt(color.slice(i, i + 2), 16));
const grey = (c) => { const [r, g, b] = rgbOf(c); return Math.max(r, g, b) - Math.min(r, g, b) <= 4; };
const readRun = (dir) => ({
  rows: fs.readFileSync(path.join(dir, "trajectory.csv"), "utf8").trim().split("\n").slice(1).map((l) => l.split(",")),
  summary: JSON.parse(fs.readFileSync(path.join(dir, "summary.json"), "utf8")),
});

function check(out, run1Dir, run2Dir) {
  const { snapshots, errors } = JSON.parse(fs.readFileSync(out, "utf8"));
  const runs = [readRun(run1Dir), readRun(run2Dir)];
  const run1 = snapshots.find((s) => s.stage === "run1_end")?.run_id;
  const runOf = (s) => (s.run_id === run1 ? runs[0] : runs[1]);
  const c = {
    snapshots: snapshots.length, page_errors: errors, first: null,
    compared: 0, mismatched: 0, placedWrong: 0, outside: 0, pixels: 0, pixelsWrong: 0,
    labelSnapshots: 0, labelsWrong: 0, labelsUnseen: 0, sceneTextsOfAgents: 0,
    teamChecks: 0, teamWrong: 0, legendWrong: 0, overflow: 0, cellsCut: 0, longNumbers: 0, positionsUnrounded: 0,
    fitChecks: 0, fitWrong: 0, moved: 0, grew: 0, resized: null, run2Reset: null, banners: {},
  };
  const fail = (what) => { c.first ??= what; };
  const views = new Map();  // page + run + size -> the first transform once the scene's box is in
  for (const s of snapshots) {
    if (s.step === null) continue;
    const run = runOf(s);
    const n = s.agents.length;
    const block = run.rows.slice(s.step * n, (s.step + 1) * n);
    const cv = s.canvas;
    s.agents.forEach((a, i) => {
      const r = block[i];
      if (block.length) {
        c.compared++;
        if (!r || r[1] !== a.id || Number(r[2]) !== a.x || Number(r[3]) !== a.y) { c.mismatched++; fail(`${s.page} step ${s.step} ${a.id} at ${a.x},${a.y}; file ${r}`); }
      }
      if (Math.abs(a.px - (cv.ox + cv.scale * a.x)) > 1e-6 || Math.abs(a.py - (cv.oy - cv.scale * a.y)) > 1e-6) c.placedWrong++;
      if (a.px < cv.radius || a.py < cv.radius || a.px > cv.width - cv.radius || a.py > cv.height - cv.radius) { c.outside++; fail(`${s.page} step ${s.step}: ${a.id} outside the canvas`); }
      if (a.covered) return;
      c.pixels++;
      const want = rgbOf(a.color);
      if (want.some((v, k) => Math.abs(v - a.pixel[k]) > 8)) { c.pixelsWrong++; fail(`${s.page} step ${s.step} ${a.id}: pixel ${a.pixel}, colour ${a.color}`); }
    });
    // One label per agent, in its colour, seen on the canvas; no other text of an agent's id.
    c.labelSnapshots++;
    const ids = s.agents.map((a) => a.id);
    for (const a of s.agents) {
      const labels = s.labels.filter((l) => l.id === a.id);
      const box = labels[0]?.box;
      if (labels.length !== 1 || labels[0].color !== a.color || box[0] < 0 || box[1] < 0 || box[2] > cv.width || box[3] > cv.height) {
        c.labelsWrong++; fail(`${s.page} step ${s.step}: ${labels.length} labels for ${a.id}`);
      } else if (labels[0].pixels < 3) { c.labelsUnseen++; fail(`${s.page} step ${s.step}: ${a.id}'s label has ${labels[0].pixels} pixels of its colour`); }
    }
    c.sceneTextsOfAgents += s.texts.filter((t) => t.entity !== "label" && ids.includes(t.text)).length;
    // The box in view holds still over a run at one size once the scene's extent is in.
    if (s.fit && s.fit.from === "scene" && s.connected) {
      const key = `${s.page} ${s.run_id} ${cv.width}x${cv.height}`;
      const v = views.get(key);
      if (!v) views.set(key, cv);
      else if (v.scale !== cv.scale || v.ox !== cv.ox || v.oy !== cv.oy) { c.moved++; fail(`${key}: the view moved at step ${s.step}`); }
      // Whichever states a snapshot caught: no agent of these runs leaves the extent's box with
      // its margin, so the box never grew (a box that grew moved between two snapshots or before
      // the first one).
      if (s.fit.grown > 0) { c.grew++; fail(`${key}: the box grew ${s.fit.grown} times by step ${s.step}`); }
    }
    c.banners[s.stage] = s.banner.kind;
    if (!s.stage.endsWith("_end") && s.stage !== "resized") continue;
    // At the ends: the DOM and the teams, checked once each.
    const d = s.dom;
    if (d.pageOverflowX > 0 || d.sideOverflowX > 0) { c.overflow++; fail(`${s.page} ${s.stage}: overflow ${d.pageOverflowX}/${d.sideOverflowX}`); }
    c.cellsCut += d.cellsCut.length;
    if (d.cellsCut.length) fail(`${s.page} ${s.stage}: cut cells ${d.cellsCut}`);
    if (/\d\.\d{5,}/.test(d.sideText)) { c.longNumbers++; fail(`${s.page} ${s.stage}: a long number in the panel`); }
    for (const row of d.agentRows.slice(1)) if (!(row.length === 3 && /^-?\d+\.\d\d$/.test(row[1]) && /^-?\d+\.\d\d( lost)?$/.test(row[2]))) c.positionsUnrounded++;
    if (d.agentRows.length !== n + 1) c.positionsUnrounded++;
    if (s.stage === "lost_end") continue;
    // Fit: P, S, the obstacles (the scene's box) and every start inside the canvas, and the box
    // filling it in one direction (less the label margin).
    c.fitChecks++;
    const f = s.fit, X = (x) => cv.ox + cv.scale * x, Y = (y) => cv.oy - cv.scale * y;
    const starts = run.rows.slice(0, n).map((r) => [Number(r[2]), Number(r[3])]);
    const inCanvas = ([x, y]) => X(x) >= 0 && X(x) <= cv.width && Y(y) >= 0 && Y(y) <= cv.height;
    const fill = Math.max(cv.scale * (f.x1 - f.x0) / cv.width, cv.scale * (f.y1 - f.y0) / cv.height);
    if (f.from !== "scene" || ![[f.x0, f.y0], [f.x1, f.y1], ...starts].every(inCanvas) || fill < 0.85) {
      c.fitWrong++; fail(`${s.page} ${s.stage}: fit ${JSON.stringify(f)} fills ${fill.toFixed(3)}`);
    }
    // Teams (the run's summary.json): a team's defenders share a colour no other team and no
    // attacker has; spares are grey; the legend lists each attacker with its team.
    const teams = new Map((run.summary.attackers || []).map((a) => [a.id, a.team || []]));
    if (!teams.size) continue;  // one attacker: summary.json names no team
    const colour = new Map(s.agents.map((a) => [a.id, a.color]));
    const teamColour = new Map();
    for (const [attacker, team] of teams) {
      c.teamChecks++;
      const colours = new Set(team.map((id) => colour.get(id)));
      if (colours.size !== 1) { c.teamWrong++; fail(`${s.page}: ${attacker}'s team in ${[...colours]}`); continue; }
      teamColour.set(attacker, [...colours][0]);
      const row = d.legend.find((t) => t.startsWith(attacker + ":"));
      const listed = row ? row.slice(attacker.length + 1).split(",").map((t) => t.trim()).sort() : [];
      if (JSON.stringify(listed) !== JSON.stringify([...team].sort())) { c.legendWrong++; fail(`${s.page}: legend ${row} for ${team}`); }
    }
    const all = [...teamColour.values()];
    if (new Set(all).size !== all.length || all.some(grey) || [...teams.keys()].some((a) => all.includes(colour.get(a)) || grey(colour.get(a)))) {
      c.teamWrong++; fail(`${s.page}: team colours ${all}, attackers ${[...teams.keys()].map((a) => colour.get(a))}`);
    }
    const inTeams = new Set([...teams.values()].flat());
    for (const a of s.agents) if (a.role === "defender" && !inTeams.has(a.id) && !grey(a.color)) { c.teamWrong++; fail(`${a.id}: a spare, not grey`); }
  }
  const resized = snapshots.find((s) => s.stage === "resized");
  const before = snapshots.find((s) => s.stage === "run1_end" && s.page === "1200x900");
  if (resized && before) {
    c.resized = { width: resized.canvas.width, height: resized.canvas.height, before: [before.canvas.width, before.canvas.height],
                  sameBox: JSON.stringify(resized.fit) === JSON.stringify(before.fit), scaleBefore: before.canvas.scale, scaleAfter: resized.canvas.scale };
  }
  const end1 = snapshots.find((s) => s.stage === "run1_end"), end2 = snapshots.find((s) => s.stage === "run2_end");
  if (end1 && end2) c.run2Reset = { newRun: end2.run_id !== end1.run_id, newBox: JSON.stringify(end2.fit) !== JSON.stringify(end1.fit), outcome: end2.outcome, banner: end2.dom.banner };
  console.log(JSON.stringify(c));
}

if (args[0] === "check") check(args[1], args[2], args[3]);
else if (args[0] === "watch") {
  const i = args.indexOf("--deadline");
  watch(args[1], args[2], i >= 0 ? Number(args[i + 1]) : 240).catch((e) => { console.error(e); process.exit(1); });
} else {
  console.error("usage: node page.mjs watch URL OUT_DIR [--deadline S] | check PAGE.json RUN1_DIR RUN2_DIR");
  process.exit(2);
}
