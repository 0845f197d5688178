// Measures the page's rendered frames per second while a session streams, and once paused
// (prints figures, asserts nothing). Against a running stack, like browser.test.js:
//   WEB_URL=... MESH=../shared/meshes/bunny.off REL=0.85 MIN_FACES=80000 SECONDS=10 node test/measure-fps.js
import { chromium } from "playwright-core";
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

const url = process.env.WEB_URL;
const mesh = process.env.MESH ?? "../shared/meshes/bunny.off";
const rel = Number(process.env.REL ?? 0.85);
const cap = Number(process.env.CAP ?? 400);
const minFaces = Number(process.env.MIN_FACES ?? 80000);
const seconds = Number(process.env.SECONDS ?? 10);
const viewport = { width: Number(process.env.WIDTH ?? 1400), height: Number(process.env.HEIGHT ?? 850) };
const FLAGS = [
  "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
  "--disable-background-networking", "--disable-component-update", "--disable-sync",
  ...(process.env.EXTRA_FLAGS ? process.env.EXTRA_FLAGS.split(" ") : []),
];
const dir = mkdtempSync(join(tmpdir(), "dynremesh-chromium-"));
const context = await chromium.launchPersistentContext(dir, { executablePath: "/usr/bin/chromium", headless: true, args: FLAGS, viewport });
const page = context.pages()[0] ?? (await context.newPage());
const text = (id) => page.locator(`#${id}`).textContent();
try {
  await page.addInitScript(() => {
    window.__longTasks = [];
    new PerformanceObserver((l) => { for (const e of l.getEntries()) window.__longTasks.push(Math.round(e.duration)); })
      .observe({ type: "longtask", buffered: true });
  });
  await page.goto(url + (process.env.QUERY ?? ''));
  await page.waitForSelector("body[data-ready='1']", { timeout: 30000 });
  console.log(`renderer: ${await page.evaluate(() => window.dynremesh.renderer())}`);
  await page.setInputFiles("#file", mesh);
  await page.fill("#iterations", String(cap));
  await page.$eval("#target", (el, v) => { el.value = String(v); el.dispatchEvent(new Event("input")); }, rel);
  await page.click("#start");
  await page.waitForFunction((n) => Number(document.getElementById("faces").textContent) >= n &&
    Number(document.getElementById("frames").textContent) >= 3, minFaces, { timeout: 300000, polling: 500 });
  const measure = async (label) => {
    await page.evaluate(() => { window.dynremesh.lagHistory = []; window.__longTasks = []; });
    const r0 = await page.evaluate(() => window.dynremesh.renderCount());
    const f0 = Number(await text("frames"));
    const t0 = Date.now();
    await page.waitForTimeout(seconds * 1000);
    const r1 = await page.evaluate(() => window.dynremesh.renderCount());
    const f1 = Number(await text("frames"));
    const s = (Date.now() - t0) / 1000;
    const timings = (await page.evaluate(() => window.dynremesh.session().timings)) ?? [];
    const mean = (k) => timings.length ? timings.reduce((a, t) => a + t[k], 0) / timings.length : NaN;
    const drawMs = await page.evaluate(() => window.dynremesh.drawMs());
    if (process.env.DEBUG) console.log(JSON.stringify(timings.map((t) => [t.full, +t.applyMs.toFixed(1), +t.bufferMs.toFixed(1), t.slots])));
    const lag = await page.evaluate(() => Math.max(...window.dynremesh.lagHistory));
    const longTasks = await page.evaluate(() => window.__longTasks.slice(0, 20).join(" "));
    console.log(`${label}: ${((r1 - r0) / s).toFixed(1)} rendered frames/s, ${((f1 - f0) / s).toFixed(2)} session frames/s, ` +
      `${await text("faces")} faces, bytes/frame ${await text("bytesPerFrame")}, worker per frame (mean of the last ${timings.length}): apply ${mean("applyMs").toFixed(1)} ms, buffer ${mean("bufferMs").toFixed(1)} ms, ` +
      `upload ${(mean("uploadBytes") / 1024).toFixed(0)} kB (${mean("slots").toFixed(0)} slots); draw (render + finish) ${drawMs === null ? "not measured" : drawMs.toFixed(1) + " ms"}, max page lag ${lag.toFixed(0)} ms; long tasks (ms): ${longTasks || "none"}`);
  };
  await measure("streaming, drawn on change      ");
  await page.check("#continuous");
  await measure("streaming, redrawn every frame  ");
  await page.uncheck("#wire");
  await measure("streaming, every frame, no wire ");
  await page.check("#wire");
  // A region ball (0.1 x the diagonal) at the canvas centre: then frames change only the faces
  // inside it, the view's incremental path.
  const box = await page.locator("#view").boundingBox();
  await page.$eval("#radius", (el) => { el.value = "0.1"; el.dispatchEvent(new Event("input")); });
  await page.selectOption("#tool", "region");
  await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
  await page.waitForFunction(() => window.dynremesh.tools().region, null, { timeout: 30000 });
  await page.waitForTimeout(3000);
  await page.evaluate(() => (window.dynremesh.session().timings.length = 0));
  await measure("region ball, every frame      ");
  await page.click("#pause");
  await page.waitForFunction(() => ["paused", "finished"].includes(document.getElementById("state").textContent), null, { timeout: 60000 });
  await page.waitForTimeout(1000);
  await measure("paused, redrawn every frame     ");
} finally {
  await context.close();
  rmSync(dir, { recursive: true, force: true });
}
