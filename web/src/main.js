// The page: upload or pick a mesh, open a session, follow it live (Attach) and steer it.
import { toBinary } from "@bufbuild/protobuf";
import { createClient } from "@connectrpc/connect";
import { createConnectTransport, createGrpcWebTransport } from "@connectrpc/connect-web";
import {
  FrameSchema,
  Frame_Kind,
  RegionMapMode,
  Remesh,
  SessionState,
  SnapshotFormat,
} from "../gen/dynremesh/v1/remesh_pb.js";
import { Domain } from "./domain.js";
import { EditTools, featuresParam } from "./edit-tools.js";
import { plainWords } from "./errors.js";
import { Plot } from "./plots.js";
import { createSession } from "./upload.js";
import { Viewport } from "./viewport.js";

const $ = (id) => document.getElementById(id);
// Connect by default; ?transport=grpc-web speaks gRPC-web, what Envoy's grpc_web filter expects.
const grpcWeb = new URLSearchParams(location.search).get("transport") === "grpc-web";
const client = createClient(Remesh, grpcWeb
  ? createGrpcWebTransport({ baseUrl: location.origin })
  : createConnectTransport({ baseUrl: location.origin, useBinaryFormat: true }));
const view = new Viewport($("view"), {
  onApplied: (m) => current && onApplied(current, m),
  onError: (message) => ($("streamError").textContent = message),
});
const FORMATS = ["obj", "off", "ply", "stl"];
const STATE_NAMES = {
  [SessionState.PAUSED]: "paused",
  [SessionState.RUNNING]: "running",
  [SessionState.FINISHED]: "finished",
  [SessionState.CANCELLED]: "cancelled",
  [SessionState.FAILED]: "failed",
  [SessionState.CLOSED]: "closed",
};

const plots = {
  faces: new Plot($("plotFaces"), { label: "faces", format: (v) => String(Math.round(v)) }),
  minAngle: new Plot($("plotMinAngle"), { label: "min angle °", colour: "#f0b35b" }),
  meanQ: new Plot($("plotMeanQ"), { label: "mean Q", format: (v) => v.toFixed(3), colour: "#7bd88f" }),
  valence: new Plot($("plotValence"), { label: "valence 6 %", format: (v) => v.toFixed(1), colour: "#c792ea" }),
  // The frames' sampled Hausdorff estimate (measured every few iterations, at its own iteration).
  hausdorff: new Plot($("plotHausdorff"), { label: "Hausdorff % diag", format: (v) => v.toFixed(3), colour: "#f07178" }),
  bytes: new Plot($("plotBytes"), { label: "kB / frame", format: (v) => v.toFixed(1), colour: "#ff9e80" }),
};

// Everything about the current session; replaced on every Start.
let current = null;

function setError(id, e) {
  $(id).textContent = e ? plainWords(e) : "";
}

function show(id, text) {
  $(id).textContent = text;
}

function formatOf(name) {
  const ext = name.toLowerCase().split(".").pop();
  return FORMATS.includes(ext) ? ext : null;
}

async function loadSamples() {
  try {
    const list = await (await fetch("/samples")).json();
    for (const s of list) {
      const o = document.createElement("option");
      o.value = s.name;
      o.textContent = `${s.name} (${(s.size / 1024).toFixed(0)} kB)`;
      $("source").append(o);
    }
    if (list.length && !$("file").files.length) $("source").value = list[0].name;
  } catch {
    /* no samples offered */
  }
}

// The bytes to upload and their name: the chosen file, or a sample fetched from the gateway.
async function chosenMesh() {
  const source = $("source").value;
  if (source === "file") {
    const f = $("file").files[0];
    if (!f) throw new Error("Choose a mesh file first (OBJ, OFF, PLY or STL), or pick a sample.");
    return { name: f.name, body: f };
  }
  const r = await fetch(`/samples/${encodeURIComponent(source)}`);
  if (!r.ok) throw new Error(`The sample ${source} could not be loaded (HTTP ${r.status}).`);
  return { name: source, body: await r.blob() };
}

function enableSessionControls(on) {
  for (const id of ["pause", "resume", "step", "downloadObj", "downloadPly", "downloadGlb", "regionClear"]) $(id).disabled = !on;
}

function resetStats() {
  for (const p of Object.values(plots)) p.clear();
  for (const id of ["faces", "vertices", "frameRate", "bytesPerFrame", "band", "workerTime", "hausdorff"]) show(id, "–");
  show("frames", "0");
  show("state", "opening");
  show("iteration", "–");
  show("seqInfo", "");
}

async function closeCurrent() {
  if (!current) return;
  const s = current;
  current = null;
  s.abort.abort();
  try {
    await client.closeSession({ session: s.ref, seq: ++s.seq });
  } catch {
    /* already gone */
  }
}

async function start() {
  for (const id of ["uploadError", "targetError", "runError", "downloadError", "streamError", "editError"]) setError(id, null);
  let mesh;
  try {
    mesh = await chosenMesh();
  } catch (e) {
    $("uploadError").textContent = e.message;
    return;
  }
  const format = formatOf(mesh.name);
  if (!format) {
    $("uploadError").textContent = `${mesh.name}: not a mesh file this server reads (use .obj, .off, .ply or .stl).`;
    return;
  }
  await closeCurrent();
  enableSessionControls(false);
  resetStats();
  $("start").disabled = true;
  $("uploadProgress").value = 0;
  show("uploadStatus", `uploading ${mesh.name} (${(mesh.body.size / 1024).toFixed(0)} kB)…`);
  const rel = Number($("target").value);
  try {
    const resp = await createSession(
      mesh.body,
      {
        format,
        name: mesh.name,
        iterations: Number($("iterations").value) || 0,
        targets: { choice: { case: "targetEdgeRel", value: rel } },
        features: featuresParam($("features").value, Number($("featureAngle").value)),
        // A region picked later relaxes in one map of its own where that map keeps the shapes
        // (thesis 4.1's faster path; server/README.md, region_map).
        regionMap: RegionMapMode.AUTO,
      },
      (f) => ($("uploadProgress").value = f),
    );
    $("uploadProgress").value = 1;
    show("uploadStatus", `${mesh.name}: ${resp.numVertices} vertices, ${resp.numFaces} faces; cap ${resp.iterations} iterations`);
    current = {
      ref: { sessionId: resp.sessionId, token: resp.token },
      name: mesh.name.replace(/\.[^.]*$/, ""),
      cap: resp.iterations,
      seq: 0n,
      sentSeq: 0n,
      state: SessionState.PAUSED,
      iteration: 0,
      frames: 0,
      frameTimes: [],
      bytes: [],
      timings: [],
      abort: new AbortController(),
    };
    view.reset();
    await resetTools(mesh, format);
    targetSent = rel; // the session starts with the slider's value
    enableSessionControls(true);
    follow(current);
    if ($("autorun").checked) await edit("resume", {}, "runError");
  } catch (e) {
    show("uploadStatus", "");
    setError("uploadError", e);
  } finally {
    $("start").disabled = false;
  }
}

// The editing tools need D's vertices, read here from the uploaded bytes.
async function resetTools(mesh, format) {
  let domain = null;
  let note = "";
  try {
    domain = Domain.parse(format, new Uint8Array(await mesh.body.arrayBuffer()));
    if (!domain) note = `Editing by picking needs the input's vertices, which this page reads from OBJ and OFF files only (not ${format.toUpperCase()}).`;
  } catch (e) {
    note = `The page could not read ${mesh.name} for picking: ${e.message}`;
  }
  tools.reset(domain, note);
}

// The Attach stream: every frame is applied to the replica by stable id, then drawn.
async function follow(s) {
  try {
    for await (const frame of client.attach({ session: s.ref }, { signal: s.abort.signal })) {
      if (s !== current) return;
      onFrame(s, frame);
      await view.below(2);
    }
    show("state", "stream ended");
  } catch (e) {
    if (s === current && !s.abort.signal.aborted) setError("streamError", e);
  }
}

// A frame's header goes to the stats right away; its geometry goes to the render worker, which
// applies it to the replica and answers with the replica's counts (onApplied).
function onFrame(s, frame) {
  s.state = frame.state;
  s.iteration = frame.iteration;
  if (frame.iterationsCap) s.cap = frame.iterationsCap;
  show("state", STATE_NAMES[frame.state] ?? "?");
  show("iteration", `${frame.iteration} / ${frame.iterationsCap}${frame.converged ? " (converged)" : ""}`);
  if (frame.message) $("streamError").textContent = frame.message;
  showSeq(s, frame.lastAppliedSeq);
  if (frame.kind === Frame_Kind.HEARTBEAT) return;
  const bytes = toBinary(FrameSchema, frame);
  const size = bytes.length;
  if (frame.kind === Frame_Kind.KEYFRAME) view.frameBox(frame.quantization);
  view.frame(bytes);
  const now = performance.now();
  s.frameTimes.push(now);
  while (s.frameTimes.length > 1 && now - s.frameTimes[0] > 5000) s.frameTimes.shift();
  s.bytes.push(size);
  if (s.bytes.length > 20) s.bytes.shift();
  const span = (now - s.frameTimes[0]) / 1000;
  show("frameRate", span > 0 ? ((s.frameTimes.length - 1) / span).toFixed(1) : "–");
  show("bytesPerFrame", `${(size / 1024).toFixed(1)} kB (mean ${(s.bytes.reduce((a, b) => a + b, 0) / s.bytes.length / 1024).toFixed(1)})`);
  show("band", `${frame.epsMin.toPrecision(3)} – ${frame.epsMax.toPrecision(3)}`);
  plots.faces.add(frame.iteration, frame.numFaces);
  plots.bytes.add(frame.iteration, size / 1024);
  if (frame.quality && frame.iteration > 0) {
    plots.minAngle.add(frame.iteration, frame.quality.minAngle);
    plots.meanQ.add(frame.iteration, frame.quality.meanQuality);
    plots.valence.add(frame.iteration, frame.quality.percentValence6);
  }
  if (frame.distance) {
    const d = frame.distance;
    plots.hausdorff.add(d.iteration, 100 * d.hausdorffRelative);
    show("hausdorff", `${(100 * d.hausdorffRelative).toFixed(3)} % diag (it ${d.iteration})`);
  }
}

// The worker applied a frame: what the page now shows (the replica checked these against the
// frame's counts).
function onApplied(s, m) {
  s.frames += 1;
  s.timing = { applyMs: m.applyMs, bufferMs: m.bufferMs, uploadBytes: m.uploadBytes, slots: m.slots, full: m.full };
  s.timings.push(s.timing);
  if (s.timings.length > 20) s.timings.shift();
  const mean = (k) => s.timings.reduce((a, t) => a + t[k], 0) / s.timings.length;
  show("workerTime", `apply ${mean("applyMs").toFixed(1)} ms, buffer ${mean("bufferMs").toFixed(1)} ms, upload ${(mean("uploadBytes") / 1024).toFixed(0)} kB`);
  show("frames", String(s.frames));
  show("faces", String(m.numFaces));
  show("vertices", String(m.numVertices));
}

function showSeq(s, applied) {
  s.appliedSeq = applied;
  show("seqInfo", s.sentSeq > 0n ? `edit #${s.sentSeq} sent, #${applied} applied` : "");
}

// One sequence-numbered edit; errors appear next to the control that caused them.
async function edit(method, fields, errorId) {
  const s = current;
  if (!s) return null;
  setError(errorId, null);
  const seq = ++s.seq;
  try {
    const r = await client[method]({ session: s.ref, seq, ...fields });
    s.sentSeq = seq;
    s.state = r.state;
    showSeq(s, s.appliedSeq ?? 0n);
    return r;
  } catch (e) {
    setError(errorId, e);
    return null;
  }
}

// The slider: SetTargets at most every 150 ms while dragging, and once more where it stops.
let targetTimer = null;
let targetSent = null;
function targetChanged(final) {
  const rel = Number($("target").value);
  show("targetLabel", `${rel.toFixed(2)} × mean input edge`);
  if (!current) return;
  if (targetTimer && !final) return;
  clearTimeout(targetTimer);
  targetTimer = setTimeout(async () => {
    targetTimer = null;
    if (targetSent === rel) return;
    targetSent = rel;
    const r = await edit("setTargets", { targets: { choice: { case: "targetEdgeRel", value: rel } } }, "targetError");
    await runAgainIfFinished(r, "targetError");
  }, final ? 0 : 150);
}

async function download(format, ext) {
  const s = current;
  if (!s) return;
  setError("downloadError", null);
  try {
    const snap = await client.getSnapshot({ session: s.ref, format });
    // glTF: the server's Draco snapshot wrapped as KHR_draco_mesh_compression (in the worker,
    // which has the Draco decoder).
    const data = ext === "glb" ? await view.request("glb", { drc: snap.data, name: s.name }) : snap.data;
    const a = document.createElement("a");
    a.href = URL.createObjectURL(new Blob([data], { type: "application/octet-stream" }));
    a.download = `${s.name}-remeshed-it${snap.iteration}.${ext}`;
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 10000);
  } catch (e) {
    setError("downloadError", e);
  }
}

// A session that stopped (converged, or at its cap) runs again towards an edit: the server grants
// the session's iterations again with new targets or a shape edit (EditResponse.iterationsCap).
async function runAgainIfFinished(r, errorId) {
  if (!r || !current) return;
  if (r.iterationsCap) current.cap = r.iterationsCap;
  if (r.state === SessionState.FINISHED && r.iteration < current.cap) await edit("resume", {}, errorId);
}

// The tools' edits take effect between iterations (after the slider's, as runAgainIfFinished says).
async function editAndRun(method, fields, errorId) {
  if (!current) {
    $(errorId).textContent = "No session to edit (start one, or wait for it to open).";
    return null;
  }
  const r = await edit(method, fields, errorId);
  await runAgainIfFinished(r, errorId);
  return r;
}
const tools = new EditTools({ edit: editAndRun, view, $ });

function legend() {
  const m = $("colour").value;
  const sw = (c, t) => `<span class="swatch" style="background:${c}"></span>${t}`;
  $("legend").innerHTML =
    m === "quality" ? sw("#d92626", "Q ≤ 0.4") + sw("#d9d926", "0.7") + sw("#26d926", "1")
      : m === "valence" ? sw("#3366d9", "−2") + sw("#59a6f2", "−1") + sw("#4dbf59", "regular") + sw("#f2bf33", "+1") + sw("#e65926", "+2")
        : "";
  // Always drawn: the server's skeleton of M, next to the edit overlay's colours.
  $("legend").innerHTML += sw("#00e5ff", "M's bones") + sw("#e040fb", "M's corners");
}

$("start").addEventListener("click", start);
$("file").addEventListener("change", () => {
  if ($("file").files.length) $("source").value = "file";
});
$("target").addEventListener("input", () => targetChanged(false));
$("target").addEventListener("change", () => targetChanged(true));
$("pause").addEventListener("click", () => edit("pause", {}, "runError"));
$("resume").addEventListener("click", () => edit("resume", {}, "runError"));
$("step").addEventListener("click", () => edit("step", { count: 1 }, "runError"));
$("downloadObj").addEventListener("click", () => download(SnapshotFormat.OBJ, "obj"));
$("downloadPly").addEventListener("click", () => download(SnapshotFormat.PLY, "ply"));
$("downloadGlb").addEventListener("click", () => download(SnapshotFormat.DRACO, "glb"));
const sendMode = () => view.mode($("colour").value, $("wire").checked, $("continuous").checked);
$("wire").addEventListener("change", sendMode);
$("continuous").addEventListener("change", sendMode);
$("colour").addEventListener("change", () => {
  sendMode();
  legend();
});
// Leaving the page closes its session (a keepalive request outlives the page; Connect's JSON
// form, since connect-web's calls are cancelled with the page).
window.addEventListener("pagehide", () => {
  if (!current) return;
  current.abort.abort();
  const body = JSON.stringify({ session: current.ref, seq: String(++current.seq) });
  fetch(`/${Remesh.typeName}/CloseSession`, {
    method: "POST", keepalive: true, headers: { "content-type": "application/json" }, body,
  }).catch(() => {});
  current = null;
});

// Responsiveness: the longest delay of a 50 ms timer over the last second (how long a click
// could wait for the page).
let maxLag = 0;
let expected = performance.now() + 50;
setInterval(() => {
  const now = performance.now();
  maxLag = Math.max(maxLag, now - expected);
  expected = now + 50;
}, 50);

// Rendered frames per second, once a second.
let lastCount = 0;
let lastTime = performance.now();
setInterval(() => {
  const now = performance.now();
  const rate = ((view.renderCount - lastCount) * 1000) / (now - lastTime);
  lastCount = view.renderCount;
  lastTime = now;
  show("renderRate", rate.toFixed(0));
  show("drawTime", view.drawMs === null ? "(redraw every frame to measure)" : `${view.drawMs.toFixed(1)} ms`);
  show("lag", `${maxLag.toFixed(0)} ms`);
  window.dynremesh.renderRate = rate;
  window.dynremesh.lagHistory.push(maxLag);
  maxLag = 0;
}, 1000);

// For the browser tests and the curious: the session and the replica.
window.dynremesh = {
  ready: false,
  renderRate: 0,
  lagHistory: [],
  session: () => current && { ...current.ref, cap: current.cap, frames: current.frames, state: current.state, timing: current.timing, timings: current.timings },
  drawMs: () => view.drawMs,
  renderer: () => view.renderer,
  // The replica as OBJ text with its grid: {text, halfStep, quant}.
  replicaObj: () => view.request("obj"),
  renderCount: () => view.renderCount,
  // Points of a stats plot (faces, minAngle, meanQ, valence, hausdorff, bytes).
  plotPoints: (name) => plots[name]?.points.length ?? 0,
  // Frames handed to the worker and not yet applied.
  framesInFlight: () => view.inFlight,
  tools: () => ({ lastSeq: String(tools.lastSeq), sendTimes: tools.sendTimes, counts: tools.counts, bones: [...tools.bones.values()], corners: [...tools.corners], region: tools.region, roi: tools.roi?.length ?? 0, handle: tools.handle?.length ?? 0, total: tools.total }),
  appliedSeq: () => current && String(current.appliedSeq ?? 0n),
  // The canvas position (client pixels) of model point p, for the tests' clicks.
  project: (p) => view.project(p),
  // Wrong slots of the incrementally updated triangle buffer against the replica (0 = right).
  verifyView: () => view.request("verifyView"),
  overlayPixels: () => view.request("overlayPixels"),
  nearestVertexDistance: (point) => view.request("nearest", { point }),
  // The handle's centroid now and the diagonal of D (for the drag test).
  handleCentroid: () => tools.handle && tools.centroid(),
  dragBusy: () => tools.dragBusy(),
  diagonal: () => tools.diagonal,
  sharpEdges: (degrees) => view.request("sharpEdges", { degrees }),
  // Whether a click at client (x, y) hits D.
  hits: (x, y) => tools.domain && !!tools.pick({ clientX: x, clientY: y }),
};

legend();
await Promise.all([view.ready, loadSamples()]);
sendMode();
window.dynremesh.ready = true;
document.body.dataset.ready = "1";
