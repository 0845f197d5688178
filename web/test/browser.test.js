// End-to-end test of the page in Debian's Chromium (Playwright), against a running
// dynremesh-server + gateway (scripts/test-web starts both):
//   WEB_URL=http://127.0.0.1:PORT/ SERVER_ADDRESS=127.0.0.1:PORT MESH_DIR=../shared/meshes \
//   OUT_DIR=out/web node test/browser.test.js
// Screenshots go to OUT_DIR. Every wait has a timeout; the process exits 1 on the first failure.
import { chromium } from "playwright-core";
import { mkdtempSync, mkdirSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import assert from "node:assert/strict";
import { Remesh, SnapshotFormat } from "../gen/dynremesh/v1/remesh_pb.js";
import { Upstream } from "../gateway/upstream.js";
import { canonicalFaces, comparePositions, parseObj } from "./obj.js";
import { verticesOnCreases } from "./creases.js";
import { readGlb } from "./glb.js";

const url = process.env.WEB_URL;
const serverAddress = process.env.SERVER_ADDRESS;
const meshDir = process.env.MESH_DIR ?? "../shared/meshes";
const outDir = process.env.OUT_DIR ?? "out/web";
if (!url || !serverAddress) {
  console.error("browser.test: set WEB_URL and SERVER_ADDRESS");
  process.exit(2);
}
mkdirSync(outDir, { recursive: true });

const FLAGS = [
  "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
  "--disable-background-networking", "--disable-component-update", "--disable-sync",
];
const userDataDir = mkdtempSync(join(tmpdir(), "dynremesh-chromium-"));
const upstream = new Upstream(serverAddress, Remesh);
let context, page;
let failures = 0;
const results = [];

// ONLY=regex runs just the matching checks (when developing; later checks expect earlier ones).
const only = process.env.ONLY ? new RegExp(process.env.ONLY, "i") : null;

async function check(name, fn) {
  if (only && !only.test(name)) return;
  const t0 = Date.now();
  try {
    await fn();
    results.push(`ok   ${name} (${((Date.now() - t0) / 1000).toFixed(1)} s)`);
    console.log(results.at(-1));
  } catch (e) {
    ++failures;
    results.push(`FAIL ${name}: ${e.message}`);
    console.log(results.at(-1));
    await shot(`fail-${name.replace(/\W+/g, "-")}`).catch(() => {});
    throw e;
  }
}

const shot = (name) => page.screenshot({ path: join(outDir, `${name}.png`) });
const text = (id) => page.locator(`#${id}`).textContent();
const num = async (id) => Number(await text(id));

// 120 s by default: a clean-clone CI run shares this 2-core machine with whatever else runs, and
// a wait that only bounds a hang costs nothing when the page is on time.
async function waitFor(what, predicate, timeoutMs = 120000) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    const v = await predicate();
    if (v) return v;
    if (Date.now() > end) throw new Error(`timed out after ${timeoutMs / 1000} s waiting for ${what}`);
    await page.waitForTimeout(200);
  }
}

// Frames stop arriving: the counter has not moved for `quietMs`.
async function waitQuiet(quietMs = 1500, timeoutMs = 120000) {
  let last = await num("frames");
  let since = Date.now();
  await waitFor("the frame counter to settle", async () => {
    const now = await num("frames");
    if (now !== last) {
      last = now;
      since = Date.now();
    }
    return Date.now() - since >= quietMs;
  }, timeoutMs);
  return last;
}

async function session() {
  return page.evaluate(() => window.dynremesh.session());
}

async function snapshot(format) {
  const s = await session();
  return upstream.unary(Remesh.method.getSnapshot, { session: { sessionId: s.sessionId, token: s.token }, format });
}

async function startWith(file, { rel = 1, cap = 400 } = {}) {
  await page.setInputFiles("#file", file);
  await page.fill("#iterations", String(cap));
  await page.$eval("#target", (el, v) => {
    el.value = String(v);
    el.dispatchEvent(new Event("input"));
  }, rel);
  const previous = (await session())?.sessionId;
  await page.click("#start");
  // The new session is open (until then the page still shows the previous one's state).
  await waitFor("the new session", async () => {
    const s = await session();
    return s && s.sessionId !== previous;
  }, 120000);
}

async function setSlider(v) {
  await page.$eval("#target", (el, value) => {
    el.value = String(value);
    el.dispatchEvent(new Event("input"));
    el.dispatchEvent(new Event("change"));
  }, v);
}

async function pauseAndSettle() {
  await page.click("#pause");
  // The pause lands after the step in progress and its frame: minutes on a loaded 2-core machine
  // (a clean-clone CI run under load once missed 60 s here). A session that reached its cap (or
  // converged) in the meantime is finished, which a pause does not change: it holds still too
  // (a clean-clone CI run waited 180 s for "paused" on a session shown "finished, 400 / 400").
  await waitFor("state paused or finished", async () => ["paused", "finished"].includes(await text("state")), 180000);
  const frames = await waitQuiet();
  // A loaded machine may still be applying the last frames in the worker.
  await waitFor("the worker to apply every frame", () => page.evaluate(() => window.dynremesh.framesInFlight() === 0));
  return frames;
}

async function main() {
  context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: "/usr/bin/chromium",
    headless: true,
    args: FLAGS,
    viewport: { width: 1400, height: 850 },
    acceptDownloads: true,
  });
  page = context.pages()[0] ?? (await context.newPage());
  page.on("pageerror", (e) => console.log(`page error: ${e.message}`));
  page.on("console", (m) => m.type() === "error" && console.log(`page console: ${m.text()}`));

  await check("page loads and Draco initialises", async () => {
    await page.goto(url);
    await page.waitForSelector("body[data-ready='1']", { timeout: 30000 });
    assert.ok((await page.locator("#source option").count()) > 1, "the gateway offers samples");
  });

  await check("a broken upload shows the server's refusal next to the upload control", async () => {
    await page.setInputFiles("#file", { name: "broken.off", mimeType: "text/plain", buffer: Buffer.from("OFF\n3 1 0\n0 0 0\n1 0 0\n") });
    await page.click("#start");
    const msg = await waitFor("an upload error", async () => (await text("uploadError")).trim());
    assert.match(msg, /refused/i);
    assert.match(msg, /broken\.off/);
    await shot("00-upload-error");
  });

  await check("a limit hit mid-upload (max-upload-bytes) is shown next to the upload; the page keeps working", async () => {
    // scripts/test-web starts the server with DYNREMESH_MAX_UPLOAD_BYTES=8 MiB: this 12 MB file
    // is refused after the first 8 MiB have streamed through the gateway.
    const limit = Number(process.env.MAX_UPLOAD_BYTES ?? 8 << 20);
    const big = Buffer.alloc(limit + (4 << 20), "# padding line of a too large OFF file\n");
    Buffer.from("OFF\n").copy(big);
    await page.setInputFiles("#file", { name: "huge.off", mimeType: "text/plain", buffer: big });
    const t0 = Date.now();
    await page.click("#start");
    const msg = await waitFor("an upload error", async () => (await text("uploadError")).trim(), 120000);
    const refusedMs = Date.now() - t0;
    assert.match(msg, /server limit/i, msg);
    assert.match(msg, /max-upload-bytes/, msg);
    assert.doesNotMatch(msg, /network error/i, msg);
    assert.equal(await page.$eval("#start", (e) => e.disabled), false, "Start is usable again");
    await shot("00-upload-limit");
    // The same page then opens a session normally.
    await startWith(join(meshDir, "kitten.off"), { rel: 1, cap: 3 });
    const t1 = Date.now();
    await waitFor("kitten frames", async () => (await num("frames")) >= 2, 60000);
    assert.equal((await text("uploadError")).trim(), "", "the old error is cleared");
    console.log(`     refused after ${refusedMs} ms; the next session's frames ${Date.now() - t1} ms after its start`);
  });

  const fandisk = join(meshDir, "fandisk.obj");
  await check("upload fandisk.obj: progress reaches 100 %, frames arrive", async () => {
    // A cap the session does not reach before the pause, step and slider checks below: at 400 a
    // fast machine finished the run first, and a finished session at its cap refuses a step.
    await startWith(fandisk, { rel: 1, cap: 2000 });
    await waitFor("upload progress 1", async () => (await page.$eval("#uploadProgress", (e) => e.value)) === 1);
    assert.equal((await text("uploadError")).trim(), "");
    await waitFor("5 frames", async () => (await num("frames")) >= 5);
    const first = await num("frames");
    await waitFor("the frame counter to rise", async () => (await num("frames")) > first + 2);
    // The plots over iterations have points; the Hausdorff estimate is measured every few
    // iterations, so it gets its second point a few frames later.
    const points = (name) => page.evaluate((n) => window.dynremesh.plotPoints(n), name);
    for (const name of ["faces", "minAngle", "meanQ", "valence", "hausdorff"])
      await waitFor(`${name} plot points`, async () => (await points(name)) >= 2, 60000);
    assert.match(await text("hausdorff"), /^\d+\.\d+ % diag \(it \d+\)$/, "Hausdorff in the stats panel");
    await shot("01-fandisk-streaming");
  });

  await check("paused: the face count shown equals the server's, the replica matches GetSnapshot", async () => {
    await pauseAndSettle();
    const shown = await num("faces");
    const snap = await snapshot(SnapshotFormat.OBJ);
    assert.equal(shown, snap.numFaces, "faces shown vs GetSnapshot");
    assert.equal(await num("vertices"), snap.numVertices, "vertices shown vs GetSnapshot");
    const server = parseObj(new TextDecoder().decode(snap.data));
    const r = await page.evaluate(() => window.dynremesh.replicaObj());
    const replica = parseObj(r.text);
    // Half a grid step, plus float32 rounding of the dequantization (a few ulps of the coordinates).
    const halfStep = r.halfStep;
    const ulps = 4 * (Math.max(...r.quant.origin.map(Math.abs)) + r.quant.range) * 2 ** -23;
    const err = comparePositions(server, replica);
    assert.deepEqual(canonicalFaces(replica), canonicalFaces(server), "replica connectivity equals the server's");
    assert.ok(err <= halfStep + ulps, `max position error ${err} > half a grid step ${halfStep} + ${ulps}`);
    // The drawn triangles, kept up to date slot by slot, are the replica's faces.
    assert.equal(await page.evaluate(() => window.dynremesh.verifyView()), 0, "wrong slots in the view's buffer");
    console.log(`     ${shown} faces; max |replica - server| = ${err.toExponential(2)} (half step ${halfStep.toExponential(2)})`);
  });

  await check("pause holds the mesh; resume streams again; step runs one iteration", async () => {
    const frames = await num("frames");
    await page.waitForTimeout(2000);
    assert.equal(await num("frames"), frames, "no frames while paused");
    const it0 = Number((await text("iteration")).split(" ")[0]);
    await page.click("#step");
    await waitFor("one more iteration", async () => Number((await text("iteration")).split(" ")[0]) === it0 + 1);
    await page.click("#resume");
    await waitFor("state running", async () => (await text("state")) === "running");
    await waitFor("frames after resume", async () => (await num("frames")) > frames + 3);
  });

  await check("the target-edge slider changes the face count (SetTargets echoed by seq)", async () => {
    const before = await num("faces");
    await setSlider(0.5);
    await waitFor("the edit to be applied", async () => {
      const m = /edit #(\d+) sent, #(\d+) applied/.exec(await text("seqInfo"));
      return m && Number(m[2]) >= Number(m[1]);
    });
    await waitFor("at least 2x the faces", async () => (await num("faces")) > 2 * before, 120000);
    assert.equal((await text("targetError")).trim(), "");
    await shot("02-fandisk-finer");
    console.log(`     faces ${before} -> ${await num("faces")}`);
  });

  await check("views: quality, valence, shaded without wireframe", async () => {
    await page.selectOption("#colour", "quality");
    await page.waitForTimeout(500);
    await shot("03-quality");
    await page.selectOption("#colour", "valence");
    await page.waitForTimeout(500);
    await shot("04-valence");
    await page.selectOption("#colour", "plain");
    await page.uncheck("#wire");
    await page.waitForTimeout(500);
    await shot("05-shaded");
    await page.check("#wire");
  });

  await check("dragging the view orbits the camera", async () => {
    await pauseAndSettle();
    const box = await page.locator("#view").boundingBox();
    const before = await page.locator("#view").screenshot();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width / 2 + 200, box.y + box.height / 2 + 60, { steps: 8 });
    await page.mouse.up();
    await page.waitForTimeout(1000);
    const after = await page.locator("#view").screenshot();
    assert.ok(!before.equals(after), "the picture changed");
    await shot("07-orbited");
    await page.click("#resume");
  });

  await check("download OBJ, PLY and glTF (Draco): they parse and hold the shown mesh", async () => {
    await pauseAndSettle();
    const shown = await num("faces");
    const [obj] = await Promise.all([page.waitForEvent("download", { timeout: 60000 }), page.click("#downloadObj")]);
    const objPath = join(outDir, "download.obj");
    await obj.saveAs(objPath);
    const mesh = parseObj(readFileSync(objPath, "utf8"));
    assert.equal(mesh.faces.length / 3, shown, "faces in the OBJ");
    assert.equal(mesh.positions.length / 3, await num("vertices"), "vertices in the OBJ");
    const [ply] = await Promise.all([page.waitForEvent("download", { timeout: 60000 }), page.click("#downloadPly")]);
    const plyPath = join(outDir, "download.ply");
    await ply.saveAs(plyPath);
    const head = readFileSync(plyPath).subarray(0, 400).toString("latin1");
    assert.match(head, /^ply\n/);
    assert.equal(Number(/element face (\d+)/.exec(head)?.[1]), shown, "faces in the PLY header");
    const [glb] = await Promise.all([page.waitForEvent("download", { timeout: 60000 }), page.click("#downloadGlb")]);
    const glbPath = join(outDir, "download.glb");
    await glb.saveAs(glbPath);
    const g = await readGlb(readFileSync(glbPath));
    assert.equal(g.faces, shown, "faces in the glTF's Draco mesh");
    assert.equal((await text("downloadError")).trim(), "");
  });

  // The upload's SessionParams as the page sent them (the params query of POST /upload).
  const uploadParams = () => page.waitForRequest((r) => r.url().includes("/upload?"), { timeout: 30000 })
    .then((r) => JSON.parse(new URL(r.url()).searchParams.get("params")));
  const rpc = (name) => page.waitForRequest((r) => r.url().endsWith(`/dynremesh.v1.Remesh/${name}`), { timeout: 30000 })
    .catch(async (e) => {
      throw new Error(`no ${name} request (the tools say: "${await text("editInfo")}" / "${await text("editError")}"): ${e.message}`);
    });
  // The tools' last accepted edit shows in a frame's last_applied_seq (or its refusal is shown).
  // `act` makes an edit with the tools; then a newer seq than before must be accepted and show
  // in a frame's last_applied_seq (a refusal shown next to the tools fails at once).
  async function echoed(act) {
    const before = BigInt((await tools()).lastSeq);
    await act();
    await waitFor("the edit's seq echoed by a frame", async () => {
      const err = (await text("editError")).trim();
      if (err) throw new Error(`the page shows: ${err}`);
      const seq = BigInt((await tools()).lastSeq);
      const applied = BigInt(await page.evaluate(() => window.dynremesh.appliedSeq()));
      return seq > before && applied >= seq;
    }, 90000);
  }
  const finished = () => waitFor("the cap", async () => ["finished", "paused"].includes(await text("state")), 180000);
  const tools = () => page.evaluate(() => window.dynremesh.tools());
  const overlay = () => page.evaluate(() => window.dynremesh.overlayPixels());

  // A point of the canvas over the mesh (the centre first, then a spiral).
  async function pointOnMesh() {
    const box = await page.locator("#view").boundingBox();
    for (let i = 0; i < 40; ++i) {
      const r = i * 6, a = i * 0.9;
      const x = box.x + box.width / 2 + r * Math.cos(a), y = box.y + box.height / 2 + r * Math.sin(a);
      if (await page.evaluate(([x, y]) => window.dynremesh.hits(x, y), [x, y])) return { x, y };
    }
    throw new Error("no point of the canvas shows the mesh");
  }

  await check("features at session creation: none vs auto at 40 deg (params sent; only auto keeps vertices on the creases)", async () => {
    const domain = parseObj(readFileSync(fandisk, "utf8"));
    const on = {};
    for (const mode of ["none", "auto"]) {
      await page.selectOption("#features", mode);
      await page.fill("#featureAngle", "40");
      const params = uploadParams();
      await startWith(fandisk, { rel: 1, cap: 8 });
      const sent = await params;
      assert.equal(sent.features?.mode, mode === "auto" ? "FEATURES_MODE_AUTO" : "FEATURES_MODE_NONE", JSON.stringify(sent));
      if (mode === "auto") assert.equal(sent.features.featureAngle, 40);
      await finished();
      await waitQuiet();
      assert.equal((await text("uploadError")).trim(), "");
      const snap = await snapshot(SnapshotFormat.OBJ);
      assert.equal(await num("faces"), snap.numFaces, "the view shows the server's mesh");
      on[mode] = verticesOnCreases(domain, parseObj(new TextDecoder().decode(snap.data)), { degrees: 40, tolerance: 1e-4 });
      // The frames carry M's skeleton, drawn over the mesh: fandisk's creases with auto, none
      // without features (a closed mesh has no boundary either).
      on[mode].skeletonPixels = (await overlay()).serverBones;
      await shot(`10-features-${mode}`);
    }
    console.log(`     remesh vertices on fandisk's 40 deg creases after 8 iterations: none ${on.none.onCrease} / ${on.none.vertices}, auto ${on.auto.onCrease} / ${on.auto.vertices}`);
    assert.ok(on.auto.onCrease > 5 * Math.max(on.none.onCrease, 20), `auto keeps the creases: ${on.auto.onCrease} vs ${on.none.onCrease}`);
    console.log(`     server skeleton pixels: none ${on.none.skeletonPixels}, auto ${on.auto.skeletonPixels}`);
    assert.equal(on.none.skeletonPixels, 0);
    assert.ok(on.auto.skeletonPixels > 200, `the server's skeleton is drawn: ${on.auto.skeletonPixels} pixels`);
  });

  await check("skeleton editing: clicking an edge toggles a bone, a vertex toggles a corner (EditSkeleton echoed, drawn)", async () => {
    await startWith(fandisk, { rel: 1, cap: 400 });
    await waitFor("frames", async () => (await num("frames")) >= 2);
    await page.selectOption("#tool", "bone");
    const at = await pointOnMesh();
    await echoed(() => Promise.all([rpc("EditSkeleton"), page.mouse.click(at.x, at.y)]));
    let t = await tools();
    assert.equal(t.bones.length, 1, "one bone added");
    assert.ok((await overlay()).bones > 0, "the bone is drawn");
    await shot("11-bone-added");
    await echoed(() => Promise.all([rpc("EditSkeleton"), page.mouse.click(at.x, at.y)]));
    t = await tools();
    assert.equal(t.bones.length, 0, "the bone removed again");
    assert.equal((await overlay()).bones, 0, "no bone drawn");
    await page.selectOption("#tool", "corner");
    await echoed(() => Promise.all([rpc("EditSkeleton"), page.mouse.click(at.x, at.y)]));
    t = await tools();
    assert.equal(t.corners.length, 1, "one corner added");
    assert.ok((await overlay()).corners > 0, "the corner is drawn");
    assert.equal((await text("editError")).trim(), "");
    assert.equal((await text("streamError")).trim(), "", "no frame says an edit was skipped");
    await shot("12-corner-added");
  });

  await check("region: a ball from a picked point and the radius (SetRegion echoed, drawn, lifted)", async () => {
    await page.selectOption("#tool", "region");
    await page.$eval("#radius", (el) => { el.value = "0.15"; el.dispatchEvent(new Event("input")); });
    const at = await pointOnMesh();
    let req;
    await echoed(async () => ([req] = await Promise.all([rpc("SetRegion"), page.mouse.click(at.x, at.y)])));
    assert.ok((await tools()).region, "the region is set");
    assert.ok((await overlay()).ball > 0, "the ball is drawn");
    assert.ok(req.postDataBuffer().length > 20, "the request carries the ball");
    await shot("13-region");
    await echoed(() => Promise.all([rpc("SetRegion"), page.click("#regionClear")]));
    assert.equal((await tools()).region, null);
    assert.equal((await overlay()).ball, 0, "the ball is gone");
    assert.equal((await text("editError")).trim(), "");
  });

  await check("handle: pick roi and handle, drag -> throttled TransformHandle calls, echoed, the mesh follows", async () => {
    await page.$eval("#radius", (el) => { el.value = "0.2"; el.dispatchEvent(new Event("input")); });
    await page.selectOption("#tool", "roi");
    const at = await pointOnMesh();
    await page.mouse.click(at.x, at.y);
    await page.$eval("#radius", (el) => { el.value = "0.05"; el.dispatchEvent(new Event("input")); });
    await page.selectOption("#tool", "handle");
    await page.mouse.click(at.x, at.y);
    const t0 = await tools();
    assert.ok(t0.roi > t0.handle && t0.handle > 0, `roi ${t0.roi} and handle ${t0.handle} vertices`);
    const start = await page.evaluate(() => window.dynremesh.handleCentroid());
    const diag = await page.evaluate(() => window.dynremesh.diagonal());
    await page.selectOption("#tool", "drag");
    const calls = [];
    const listener = (r) => r.url().endsWith("/TransformHandle") && calls.push(Date.now());
    page.on("request", listener);
    await echoed(async () => {
      await page.mouse.move(at.x, at.y);
      await page.mouse.down();
      for (let i = 1; i <= 20; ++i) {
        await page.mouse.move(at.x, at.y - 4 * i);
        await page.waitForTimeout(25);
      }
      await page.mouse.up();
      await waitFor("every transform of the drag answered", () => page.evaluate(() => !window.dynremesh.dragBusy()));
    });
    page.off("request", listener);
    const end = await page.evaluate(() => window.dynremesh.handleCentroid());
    const offset = Math.hypot(end[0] - start[0], end[1] - start[1], end[2] - start[2]);
    assert.ok(calls.length >= 2 && calls.length <= 20, `${calls.length} TransformHandle calls for 20 pointer moves`);
    // Send times on the page's clock (Playwright's request events can arrive in bursts).
    const sent = (await tools()).sendTimes;
    assert.equal(calls.length, sent.length, "every TransformHandle the page sent reached the network");
    const gaps = sent.slice(1).map((c, i) => c - sent[i]);
    assert.ok(Math.min(...gaps) >= 99, `calls at least 100 ms apart: ${gaps.map((g) => g.toFixed(0))}`);
    assert.ok(offset > 0.02 * diag, `the handle moved ${offset}`);
    assert.equal((await text("editError")).trim(), "");
    assert.equal((await text("streamError")).trim(), "", "no frame says an edit was skipped");
    // The remesh follows D: M has vertices where the handle went.
    const near = await waitFor("M near the moved handle", async () => {
      const d = await page.evaluate((p) => window.dynremesh.nearestVertexDistance(p), end);
      return d < 0.3 * offset ? { d } : null;
    }, 60000).then((r) => r.d);
    console.log(`     ${calls.length} calls, handle offset ${offset.toPrecision(3)}, nearest M vertex to its new centroid ${near.toPrecision(3)}`);
    await shot("14-handle-dragged");
    // Frames that move only the roi take the view's incremental path; its buffer is still right.
    assert.equal(await page.evaluate(() => window.dynremesh.verifyView()), 0, "wrong slots in the view's buffer");
    await page.selectOption("#tool", "orbit");
  });

  await check("stepping past the cap is refused in plain words next to the run controls", async () => {
    await startWith(join(meshDir, "kitten.off"), { rel: 1, cap: 2 });
    await waitFor("the cap", async () => (await text("state")) === "finished");
    await page.click("#step");
    const msg = await waitFor("a run error", async () => (await text("runError")).trim());
    assert.match(msg, /not possible right now.*cap/i);
  });

  await check("the sample part, drawn every frame while a ~100k-face session streams to another client", async () => {
    const sample = await page.$eval("#source", (el) => [...el.options].map((o) => o.value).find((v) => v === "sample-part.off"));
    if (!sample) {
      console.log("     skipped: no sample-part.off (the dynremesh CLI is not built)");
      return;
    }
    // The other client: a bunny session at ~100k faces, followed by a subscriber in this process.
    const bunny = readFileSync(join(meshDir, "bunny.off"));
    async function* upload() {
      yield { params: { format: "off", name: "bunny.off", iterations: 400, targets: { choice: { case: "targetEdgeRel", value: 0.85 } } }, data: bunny };
    }
    const other = await upstream.clientStream(Remesh.method.createSession, upload());
    const ref = { sessionId: other.sessionId, token: other.token };
    await upstream.unary(Remesh.method.resume, { session: ref, seq: 1n });
    const abort = new AbortController();
    let otherFrames = 0;
    let otherFaces = 0;
    const follow = (async () => {
      try {
        for await (const f of upstream.serverStream(Remesh.method.attach, { session: ref }, abort.signal)) {
          ++otherFrames;
          otherFaces = f.numFaces;
        }
      } catch {
        /* aborted */
      }
    })();
    try {
      await page.selectOption("#source", sample);
      await page.fill("#iterations", "400");
      await page.click("#start");
      await waitFor("sample frames and the other session at 80k faces", async () =>
        (await num("frames")) >= 3 && otherFaces > 80000, 180000);
      await page.check("#continuous");
      const r0 = await page.evaluate(() => window.dynremesh.renderCount());
      const o0 = otherFrames;
      const t0 = Date.now();
      await page.waitForTimeout(8000);
      const r1 = await page.evaluate(() => window.dynremesh.renderCount());
      const secs = (Date.now() - t0) / 1000;
      assert.ok(r1 > r0, "the page renders");
      console.log(`     MEASURED: sample part (${await num("faces")} faces) ${((r1 - r0) / secs).toFixed(1)} rendered frames/s ` +
        `while the other session streams ${otherFaces} faces at ${((otherFrames - o0) / secs).toFixed(2)} frames/s`);
      await shot("08-sample-part");
      await page.uncheck("#continuous");
    } finally {
      abort.abort();
      await follow;
      await upstream.unary(Remesh.method.closeSession, { session: ref, seq: 2n }).catch(() => {});
    }
  });

  await check("render rate while a ~100k-face session streams (bunny.off, L = 0.85 x mean edge)", async () => {
    await startWith(join(meshDir, "bunny.off"), { rel: 0.85, cap: 400 });
    await waitFor("bunny frames", async () => (await num("frames")) >= 3 && (await num("faces")) > 80000, 180000);
    // The page draws on change; redrawing every frame measures what the renderer can do.
    await page.check("#continuous");
    await page.evaluate(() => (window.dynremesh.lagHistory = []));
    const r0 = await page.evaluate(() => window.dynremesh.renderCount());
    const f0 = await num("frames");
    const t0 = Date.now();
    await page.waitForTimeout(10000);
    const r1 = await page.evaluate(() => window.dynremesh.renderCount());
    const f1 = await num("frames");
    const secs = (Date.now() - t0) / 1000;
    assert.ok(r1 > r0, "the page renders");
    assert.ok(f1 > f0, "frames keep arriving");
    const lag = await page.evaluate(() => Math.max(...window.dynremesh.lagHistory));
    console.log(`     MEASURED: ${((r1 - r0) / secs).toFixed(1)} rendered frames/s, ${((f1 - f0) / secs).toFixed(2)} session frames/s, ` +
      `${await num("faces")} faces, bytes/frame ${await text("bytesPerFrame")}, longest page stall ${lag.toFixed(0)} ms`);
    await shot("06-bunny-streaming");
    await page.uncheck("#continuous");
    await pauseAndSettle();
    assert.equal(await page.evaluate(() => window.dynremesh.verifyView()), 0, "wrong slots in the view's buffer");
  });

  await check("the page over gRPC-web (?transport=grpc-web): kitten.off streams", async () => {
    await page.goto(`${url}?transport=grpc-web`);
    await page.waitForSelector("body[data-ready='1']", { timeout: 30000 });
    await startWith(join(meshDir, "kitten.off"), { rel: 1, cap: 400 });
    await waitFor("5 frames", async () => (await num("frames")) >= 5);
    // The same settling as over the binary transport: on a loaded machine the pause may land
    // minutes later, or the session may reach its cap first (a clean-clone CI run waited 60 s
    // here for "paused").
    await pauseAndSettle();
    const snap = await snapshot(SnapshotFormat.OBJ);
    assert.equal(await num("faces"), snap.numFaces);
  });

  await check("leaving the page closes its session", async () => {
    const s = await session();
    await page.goto("about:blank");
    await waitFor("the session to be gone", async () => {
      try {
        await upstream.unary(Remesh.method.getSnapshot, { session: { sessionId: s.sessionId, token: s.token }, format: SnapshotFormat.OBJ });
        return false;
      } catch (e) {
        return e.code === 5; // NOT_FOUND
      }
    }, 20000);
  });
}

const timer = setTimeout(() => {
  console.error("browser.test: overall timeout (15 min)");
  process.exit(1);
}, 15 * 60 * 1000);
try {
  await main();
} catch (e) {
  if (!failures) console.log(`FAIL: ${e.stack}`);
  failures = Math.max(failures, 1);
} finally {
  clearTimeout(timer);
  await context?.close().catch(() => {});
  upstream.close();
  rmSync(userDataDir, { recursive: true, force: true });
}
console.log(`\nbrowser.test: ${results.length - failures} passed, ${failures} failed; screenshots in ${outDir}`);
process.exit(failures ? 1 : 0);
