// The editing tools of the page: clicks on the mesh toggle skeleton bones and corners, set the
// remeshing region (a ball) and pick a handle's region of influence and the handle; dragging
// then moves the handle (TransformHandle, throttled, one call in flight). Every edit goes
// through the page's `edit` (sequence-numbered, errors shown next to the tools); the frames'
// last_applied_seq echoes it. All indices are D's (see domain.js).
import { FeaturesMode } from "../gen/dynremesh/v1/remesh_pb.js";

const IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
const THROTTLE_MS = 100;

// Row-major 4x4 product a * b.
function mul(a, b) {
  const m = new Array(16).fill(0);
  for (let i = 0; i < 4; ++i) for (let j = 0; j < 4; ++j) for (let k = 0; k < 4; ++k) m[4 * i + j] += a[4 * i + k] * b[4 * k + j];
  return m;
}

function translation([x, y, z]) {
  return [1, 0, 0, x, 0, 1, 0, y, 0, 0, 1, z, 0, 0, 0, 1];
}

// Rotation by `angle` about the unit axis through point p (Rodrigues), row-major.
function rotationAbout(p, axis, angle) {
  const [x, y, z] = axis, c = Math.cos(angle), s = Math.sin(angle), t = 1 - c;
  const r = [
    t * x * x + c, t * x * y - s * z, t * x * z + s * y, 0,
    t * x * y + s * z, t * y * y + c, t * y * z - s * x, 0,
    t * x * z - s * y, t * y * z + s * x, t * z * z + c, 0,
    0, 0, 0, 1,
  ];
  return mul(translation(p), mul(r, translation(p.map((v) => -v))));
}

function apply(m, [x, y, z]) {
  return [0, 1, 2].map((k) => m[4 * k] * x + m[4 * k + 1] * y + m[4 * k + 2] * z + m[4 * k + 3]);
}

export function featuresParam(mode, angle) {
  const modes = { auto: FeaturesMode.AUTO, none: FeaturesMode.NONE, snap: FeaturesMode.SNAP };
  return { mode: modes[mode], featureAngle: mode === "auto" ? angle : 0 };
}

export class EditTools {
  // edit(method, fields, errorId) -> response or null; view: Viewport; $: element by id.
  constructor({ edit, view, $ }) {
    this.edit = async (...a) => {
      const r = await edit(...a);
      if (r) this.lastSeq = r.seq;
      return r;
    };
    this.view = view;
    this.$ = $;
    this.domain = null;
    this.reset(null);
    view.canvas.addEventListener("pointerdown", (e) => this.pointerDown(e));
    view.canvas.addEventListener("pointermove", (e) => this.pointerMove(e));
    view.canvas.addEventListener("pointerup", (e) => this.pointerUp(e));
    $("tool").addEventListener("change", () => this.toolChanged());
    $("radius").addEventListener("input", () => this.radiusChanged());
    $("regionClear").addEventListener("click", () => this.clearRegion());
    this.radiusChanged();
  }

  // A new session on D (null: the page could not read the input, so no picking).
  reset(domain, note = "") {
    this.domain = domain;
    this.bones = new Map(); // "a,b" -> [a, b], bones the page added
    this.corners = new Set();
    this.region = null; // [x, y, z, r]
    this.roi = null; // D indices
    this.handle = null; // D indices
    this.rest = null; // the handle's rest positions
    this.total = IDENTITY; // the handle's transform from its rest pose
    this.drag = null;
    this.counts = { editSkeleton: 0, setRegion: 0, transformHandle: 0 };
    this.lastSeq = 0n; // of the last accepted edit made here
    this.sendTimes = []; // of the TransformHandle calls (page clock, ms)
    this.diagonal = domain ? domain.diagonal() : 1;
    this.$("tool").disabled = !domain;
    this.$("editInfo").textContent = note;
    this.toolChanged();
    this.redraw();
  }

  get tool() {
    return this.$("tool").value;
  }

  toolChanged() {
    // Orbiting is the pointer's job only with the orbit tool.
    this.view.controls.enabled = this.tool === "orbit" || !this.domain;
  }

  radius() {
    return Number(this.$("radius").value) * this.diagonal;
  }

  radiusChanged() {
    this.$("radiusLabel").textContent = `${Number(this.$("radius").value).toFixed(2)} × diagonal`;
  }

  info(text) {
    this.$("editInfo").textContent = text;
  }

  pick(e) {
    const { origin, direction } = this.view.ray(e.clientX, e.clientY);
    return this.domain.raycast(origin, direction);
  }

  async pointerDown(e) {
    if (!this.domain || this.tool === "orbit" || e.button !== 0) return;
    if (this.tool === "drag") return this.startDrag(e);
    const hit = this.pick(e);
    if (!hit) return this.info("nothing under the pointer");
    if (this.tool === "bone") await this.toggleBone(this.domain.nearestEdge(hit.tri, hit.point), e.shiftKey);
    else if (this.tool === "corner") await this.toggleCorner(this.domain.nearestVertex(hit.tri, hit.point), e.shiftKey);
    else if (this.tool === "region") await this.setRegion(hit.point);
    else if (this.tool === "roi") this.pickRoi(hit.point);
    else if (this.tool === "handle") this.pickHandle(hit.point);
  }

  // Shift-click removes whatever the server has there (e.g. a detected bone the page did not add).
  async toggleBone([a, b], forceRemove) {
    const key = `${a},${b}`;
    const remove = forceRemove || this.bones.has(key);
    const set = { boneEdges: [{ a, b }], corners: [] };
    const r = await this.edit("editSkeleton", remove ? { remove: set } : { add: set }, "editError");
    if (!r) return;
    ++this.counts.editSkeleton;
    if (remove) this.bones.delete(key);
    else this.bones.set(key, [a, b]);
    this.info(`bone ${a}–${b} ${remove ? "removed" : "added"} (edit #${r.seq})`);
    this.redraw();
  }

  async toggleCorner(v, forceRemove) {
    const remove = forceRemove || this.corners.has(v);
    const set = { boneEdges: [], corners: [v] };
    const r = await this.edit("editSkeleton", remove ? { remove: set } : { add: set }, "editError");
    if (!r) return;
    ++this.counts.editSkeleton;
    if (remove) this.corners.delete(v);
    else this.corners.add(v);
    this.info(`corner ${v} ${remove ? "removed" : "added"} (edit #${r.seq})`);
    this.redraw();
  }

  async setRegion(centre) {
    const ball = { x: centre[0], y: centre[1], z: centre[2], radius: this.radius() };
    const r = await this.edit("setRegion", { region: { shape: { case: "ball", value: ball } } }, "editError");
    if (!r) return;
    ++this.counts.setRegion;
    this.region = [...centre, ball.radius];
    this.info(`region: ball of radius ${ball.radius.toPrecision(3)} (edit #${r.seq})`);
    this.redraw();
  }

  async clearRegion() {
    const r = await this.edit("setRegion", {}, "editError");
    if (!r) return;
    ++this.counts.setRegion;
    this.region = null;
    this.info(`region lifted (edit #${r.seq})`);
    this.redraw();
  }

  // A new roi (or handle) starts a new rest pose on the server; so it does here.
  pickRoi(centre) {
    this.roi = this.domain.verticesInBall(centre, this.radius());
    this.handle = null;
    this.total = IDENTITY;
    this.info(`region of influence: ${this.roi.length} vertices; now pick the handle inside it`);
    this.redraw();
  }

  pickHandle(centre) {
    if (!this.roi) return this.info("pick the region of influence first");
    const inRoi = new Set(this.roi);
    this.handle = this.domain.verticesInBall(centre, this.radius()).filter((v) => inRoi.has(v));
    if (!this.handle.length) {
      this.handle = null;
      return this.info("no vertex of the region of influence there; pick the handle inside it");
    }
    if (this.handle.length === this.roi.length) {
      this.handle = null;
      return this.info("the handle would be the whole region of influence; use a smaller radius");
    }
    this.rest = this.handle.map((v) => this.domain.point(v));
    this.total = IDENTITY;
    this.info(`handle: ${this.handle.length} vertices; drag it with the "drag the handle" tool (shift: rotate)`);
    this.redraw();
  }

  centroid() {
    const c = [0, 0, 0];
    for (const p of this.rest) for (let k = 0; k < 3; ++k) c[k] += p[k] / this.rest.length;
    return apply(this.total, c);
  }

  startDrag(e) {
    if (!this.handle) return this.info("pick a region of influence and a handle first");
    this.view.canvas.setPointerCapture(e.pointerId);
    const c = this.centroid();
    this.drag = { x: e.clientX, y: e.clientY, base: this.total, rotate: e.shiftKey, frame: this.view.dragFrame(c), centre: c, sentAt: 0, inFlight: false, latest: null };
  }

  pointerMove(e) {
    const d = this.drag;
    if (!d) return;
    const dx = e.clientX - d.x, dy = e.clientY - d.y;
    const { perPixel, right, up } = d.frame;
    let delta;
    if (d.rotate) {
      const axis = [0, 1, 2].map((k) => right[(k + 1) % 3] * up[(k + 2) % 3] - right[(k + 2) % 3] * up[(k + 1) % 3]);
      delta = rotationAbout(d.centre, axis, dx * 0.01);
    } else delta = translation([0, 1, 2].map((k) => (right[k] * dx - up[k] * dy) * perPixel));
    d.latest = mul(delta, d.base);
    this.sendDrag(d);
  }

  // The release's transform goes out like the others (throttled, after the one in flight).
  pointerUp() {
    this.drag = null;
  }

  // Whether a drag still has a transform to send or one unanswered.
  dragBusy() {
    const d = this.lastDrag;
    return !!d && (d.inFlight || !!d.latest);
  }

  // At most one TransformHandle in flight and one every THROTTLE_MS; the latest transform wins.
  sendDrag(d) {
    this.lastDrag = d;
    if (d.inFlight || !d.latest) return;
    const wait = d.sentAt + THROTTLE_MS - performance.now();
    if (wait > 0) {
      clearTimeout(d.timer);
      d.timer = setTimeout(() => this.sendDrag(d), wait);
      return;
    }
    const m = d.latest;
    d.latest = null;
    d.inFlight = true;
    d.sentAt = performance.now();
    this.sendTimes.push(d.sentAt);
    this.sendTransform(m).finally(() => {
      d.inFlight = false;
      this.sendDrag(d);
    });
  }

  async sendTransform(m) {
    // Taken at once, so that the next drag starts from it even while this call is answered.
    const before = this.total;
    this.total = m;
    const r = await this.edit("transformHandle", { roi: this.roi, handle: this.handle, transform: m }, "editError");
    if (!r) {
      if (this.total === m) this.total = before;
      return;
    }
    ++this.counts.transformHandle;
    this.domain.transform(this.handle, this.rest, this.total);
    const moved = Math.hypot(m[3], m[7], m[11]);
    this.info(`handle moved (offset ${moved.toPrecision(3)}; edit #${r.seq})`);
    this.redraw();
  }

  redraw() {
    const d = this.domain;
    if (!d) return this.view.overlay({});
    const points = (vs) => vs && Float32Array.from(vs.flatMap((v) => d.point(v)));
    this.view.overlay({
      bones: Float32Array.from([...this.bones.values()].flatMap(([a, b]) => [...d.point(a), ...d.point(b)])),
      corners: points([...this.corners]),
      roi: points(this.roi),
      handle: points(this.handle),
      ball: this.region,
    });
  }
}
