// The browser test of `amm render --html` (docs/RENDERING.md, "Episode viewer"): headless
// Chromium (Debian's, through Playwright; no browser download) opens the page, moves the
// step slider with the keyboard, the mouse and by value, plays and pauses, and checks the
// counters at every step against the trace CSV that `amm render --trace` wrote from the
// same replay; then it takes screenshots of the canvas and checks their pixels: not blank,
// the robot where the trace puts it, and every pole (from `amm poles`) drawn as detected
// (blue) exactly when a scan at one of the trace's poses 0..t hit it (HITS.csv, from
// `amm scan`), their number the trace's `detected`.
//
// node viewer_test.mjs PAGE.html TRACE.csv POLES.csv HITS.csv OUT_DIR
// Exit 0 when every check passes; otherwise 1 with the first failure on stderr.
import fs from "node:fs";
import path from "node:path";
import { chromium } from "playwright";

const [htmlPath, tracePath, polesPath, hitsPath, outDir] = process.argv.slice(2);
if (!outDir) {
  console.error("usage: node viewer_test.mjs PAGE.html TRACE.csv POLES.csv HITS.csv OUT_DIR");
  process.exit(2);
}

let checks = 0;
function check(ok, what) {
  if (!ok) throw new Error("check failed: " + what);
  ++checks;
}

function readCsv(file) {
  const lines = fs.readFileSync(file, "utf8").split("\n").filter((l) => l.length);
  const head = lines[0].split(",");
  return lines.slice(1).map((l) => {
    const f = l.split(",");
    return Object.fromEntries(head.map((h, i) => [h, f[i]]));
  });
}

const trace = readCsv(tracePath);
const poles = readCsv(polesPath).map((p) => ({ id: Number(p.pole), x: Number(p.x), y: Number(p.y) }));
const T = trace.length - 1;
// The first step each pole was hit, from the scans at the trace's poses.
const firstHit = new Map();
for (const h of readCsv(hitsPath)) {
  const t = Number(h.step), id = Number(h.pole);
  if (!firstHit.has(id) || firstHit.get(id) > t) firstHit.set(id, t);
}
const detectedBy = (t) => new Set([...firstHit].filter(([, s]) => s <= t).map(([id]) => id));
for (let t = 0; t <= T; ++t) {
  check(detectedBy(t).size === Number(trace[t].detected),
        `the scans at the trace's poses 0..${t} hit ${detectedBy(t).size} poles, the trace says ${trace[t].detected}`);
}
// What the counters must say at step t, from the trace alone.
function expected(t) {
  let localizedSoFar = 0;
  for (let k = 0; k <= t; ++k) localizedSoFar += trace[k].localized === "1" ? 1 : 0;
  const r = trace[t];
  const detected = Number(r.detected);
  return {
    step: `${t} / ${T}`,
    detected: `${detected} / ${poles.length} (${(poles.length ? (100 * detected) / poles.length : 0).toFixed(1)} %)`,
    newPoles: String(Number(r.new_poles)),
    localized: r.localized === "1" ? "yes" : r.localized === "0" ? "no" : "-",
    localizedSteps: `${localizedSoFar} / ${t + 1}`,
  };
}

const executablePath = process.env.AMM_CHROMIUM || "/usr/bin/chromium";
const browser = await chromium.launch({ executablePath, headless: true, args: ["--no-sandbox"] });
let failed = null;
try {
  const context = await browser.newContext({ viewport: { width: 1200, height: 900 }, deviceScaleFactor: 1 });
  const page = await context.newPage();
  const network = [], errors = [];
  page.on("request", (r) => { if (!/^(file|data|about):/.test(r.url())) network.push(r.url()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  await page.goto("file://" + path.resolve(htmlPath));
  await page.waitForFunction(() => window.ammViewer !== undefined, null, { timeout: 10000 });

  const counters = () => page.evaluate(() => {
    const text = (id) => document.getElementById(id).textContent;
    return { step: text("c-step"), detected: text("c-detected"), newPoles: text("c-new"), localized: text("c-localized"),
             localizedSteps: text("c-localized-steps") };
  });
  const shownStep = () => page.evaluate(() => Number(document.getElementById("step").value));
  async function checkCounters(t, how) {
    const got = await counters(), want = expected(t);
    for (const k of Object.keys(want)) check(got[k] === want[k], `${how}: step ${t} ${k} is "${got[k]}", the trace says "${want[k]}"`);
  }

  check(Number(await page.getAttribute("#step", "max")) === T, `the slider runs 0..${T}`);
  await checkCounters(0, "on load");
  // The keyboard: focus the slider, five steps right, then End and Home.
  await page.focus("#step");
  for (let i = 0; i < 5; ++i) await page.keyboard.press("ArrowRight");
  check((await shownStep()) === Math.min(5, T), "ArrowRight x5 moves the slider to step 5");
  await checkCounters(Math.min(5, T), "after ArrowRight x5");
  await page.keyboard.press("End");
  await checkCounters(T, "after End");
  await page.keyboard.press("Home");
  await checkCounters(0, "after Home");
  // The mouse: a click at 3/4 of the slider's width.
  const box = await page.locator("#step").boundingBox();
  await page.mouse.click(box.x + box.width * 0.75, box.y + box.height / 2);
  const clicked = await shownStep();
  check(clicked > T / 2 && clicked < T, `a click at 3/4 of the slider shows a step past the middle (got ${clicked})`);
  await checkCounters(clicked, "after a click on the slider");
  // Every step, by value (as a slider drag sets it).
  for (let t = 0; t <= T; ++t) {
    await page.evaluate((v) => {
      const s = document.getElementById("step");
      s.value = String(v);
      s.dispatchEvent(new Event("input", { bubbles: true }));
    }, t);
    await checkCounters(t, "slider value");
  }
  // Play runs on by itself; pause stops it.
  await page.evaluate(() => window.ammViewer.show(0));
  await page.selectOption("#speed", "25");
  await page.click("#play");
  await page.waitForTimeout(600);
  await page.click("#play");
  const paused = await shownStep();
  check(paused >= 3, `play advanced the episode (to step ${paused} in 0.6 s at 25 steps/s)`);
  check((await page.textContent("#play")) === "play", "the button says play again after pause");
  await page.waitForTimeout(300);
  check((await shownStep()) === paused, "pause holds the step");
  await checkCounters(paused, "after play and pause");
  await page.click("#next");
  await checkCounters(Math.min(T, paused + 1), "after next");

  // Screenshots. Every layer over the poles switched off (clicks on the checkboxes), so
  // a pole's centre pixel is its own colour: blue when detected by step t, grey otherwise.
  for (const id of ["#layer-rays", "#layer-trajectory", "#layer-local", "#layer-hyps", "#layer-estimate"]) await page.click(id);
  fs.mkdirSync(outDir, { recursive: true });
  for (const t of [0, T]) {
    await page.evaluate((v) => window.ammViewer.show(v), t);
    const file = path.join(outDir, `viewer_step${t}.png`);
    const png = await page.locator("#view").screenshot({ path: file });
    const r = trace[t];
    const points = poles.map((p) => page.evaluate(([x, y]) => window.ammViewer.toPixel(x, y), [p.x, p.y]));
    const pix = await Promise.all(points);
    const robot = await page.evaluate(([x, y]) => window.ammViewer.toPixel(x, y), [Number(r.x), Number(r.y)]);
    // The screenshot decoded by the browser itself (no PNG library needed).
    const probe = await page.evaluate(async ({ b64, pts, robot }) => {
      const img = new Image();
      img.src = "data:image/png;base64," + b64;
      await img.decode();
      const c = document.createElement("canvas");
      c.width = img.width; c.height = img.height;
      const g = c.getContext("2d");
      g.drawImage(img, 0, 0);
      const d = g.getImageData(0, 0, c.width, c.height).data;
      const at = (x, y) => { const i = 4 * (Math.round(y) * c.width + Math.round(x)); return [d[i], d[i + 1], d[i + 2]]; };
      let ink = 0;
      const colours = new Set();
      for (let i = 0; i < d.length; i += 4) {
        if (d[i] < 235 || d[i + 1] < 235 || d[i + 2] < 235) ++ink;
        colours.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
      }
      return { w: c.width, h: c.height, ink: ink / (d.length / 4), colours: colours.size,
               poles: pts.map(([x, y]) => (x >= 0 && y >= 0 && x < c.width && y < c.height ? at(x, y) : null)),
               robot: at(robot[0], robot[1]) };
    }, { b64: png.toString("base64"), pts: pix, robot });
    check(probe.w === 720 && probe.h === 720, `the canvas screenshot is 720x720 (got ${probe.w}x${probe.h})`);
    check(probe.ink > 0.01 && probe.colours > 20, `step ${t}: the screenshot is not blank (ink ${probe.ink}, ${probe.colours} colours)`);
    check(probe.robot.every((v) => v < 60), `step ${t}: the robot is drawn where the trace puts it (pixel ${probe.robot})`);
    const near = (c, ref, tol) => c.every((v, i) => Math.abs(v - ref[i]) <= tol);
    // A pole's centre is its own dot unless the robot or another pole's dot (radius 3.5 px)
    // covers it: those are not judged.
    const detected = detectedBy(t);
    let blue = 0, grey = 0, unsure = 0;
    const wrong = [];
    pix.forEach((p, i) => {
      const c = probe.poles[i];
      if (!c || p[0] < 47 || p[1] < 47 || p[0] > 673 || p[1] > 673) return;  // outside the plot
      if (Math.hypot(p[0] - robot[0], p[1] - robot[1]) < 14 ||
          pix.some((q, j) => j !== i && Math.hypot(p[0] - q[0], p[1] - q[1]) < 5)) { ++unsure; return; }
      const want = detected.has(poles[i].id);
      const ok = want ? near(c, [31, 119, 180], 40) : near(c, [140, 140, 140], 30);
      if (!ok) wrong.push([poles[i].id, want ? "detected" : "not detected", c]);
      else want ? ++blue : ++grey;
    });
    check(wrong.length === 0, `step ${t}: poles drawn wrong: ${JSON.stringify(wrong.slice(0, 5))} (${wrong.length} in all)`);
    check(blue > 0 && grey > 0, `step ${t}: both detected and undetected poles are drawn (${blue} blue, ${grey} grey)`);
    check(blue + unsure >= detected.size, `step ${t}: every detected pole is in the plot`);
    console.log(`viewer_test: step ${t}: ${blue} blue and ${grey} grey poles as the scans say, ${unsure} covered or ` +
                `crowded; ${detected.size} detected (the trace: ${r.detected}); ${file}`);
  }
  check(network.length === 0, "the page asked for nothing from the network: " + network.join(" "));
  check(errors.length === 0, "no script errors: " + errors.join(" | "));
} catch (e) {
  failed = e;
} finally {
  await browser.close();
}
if (failed) {
  console.error("viewer_test: FAIL: " + failed.message);
  process.exit(1);
}
console.log(`viewer_test: ${checks} checks passed (${T + 1} steps)`);
