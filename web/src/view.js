// The three.js view of a Replica, run in the render worker on an OffscreenCanvas: one
// non-indexed triangle buffer (three corners per live face, each face in a fixed slot, see
// face-slots.js), flat shading from per-face normals, and the wireframe drawn in the same pass
// from barycentric coordinates, so a 100k-face mesh is one draw call. After a frame only the
// slots of changed faces and of faces around moved vertices are rewritten and uploaded.
// Positions travel as the session's 16-bit grid coordinates (dequantized in the vertex shader),
// normals as 16-bit and colours as 8-bit normalized integers: 15 bytes per corner instead of 36.
// Colours: plain, triangle quality Q, or vertex valence. The camera is set from outside (the
// page's orbit controls).
import * as THREE from "three";
import { TriangleBuffer, faceNormal } from "./triangle-buffer.js";

const vertexShader = /* glsl */ `
  uniform vec3 gridOrigin;
  uniform float gridStep;
  attribute vec3 color;
  attribute vec3 bary;
  attribute vec3 faceNormal;
  varying vec3 vColor;
  varying vec3 vBary;
  varying vec3 vNormal;
  void main() {
    vColor = color;
    vBary = bary;
    vNormal = normalMatrix * faceNormal;
    gl_Position = projectionMatrix * modelViewMatrix * vec4(gridOrigin + position * gridStep, 1.0);
  }`;

// Face normals come from the CPU (computed while the buffer is rewritten): with software GL
// (SwiftShader in the headless tests) screen-space derivatives per pixel cost about half the
// frame time on a 100k-face mesh. Only the wireframe uses fwidth, and only when it is on.
const fragmentShader = /* glsl */ `
  uniform float wire;
  varying vec3 vColor;
  varying vec3 vBary;
  varying vec3 vNormal;
  void main() {
    vec3 n = normalize(vNormal);
    if (!gl_FrontFacing) n = -n;  // both sides lit (open meshes)
    // A head light plus a key light from the upper left, so that orientations read apart.
    vec3 key = normalize(vec3(-0.6, 0.7, 0.35));
    float shade = 0.12 + 0.55 * abs(n.z) + 0.4 * max(dot(n, key), 0.0);
    vec3 c = vColor * shade;
    if (wire > 0.5) {
      vec3 w = fwidth(vBary);
      vec3 a = smoothstep(vec3(0.0), w * 0.9, vBary);
      // Lines are a darker shade of the face (colour modes stay readable); on triangles only a
      // few pixels wide they fade out instead of turning the mesh black.
      float fade = 1.0 - 0.85 * smoothstep(0.06, 0.16, max(w.x, max(w.y, w.z)));
      c = mix(c, c * 0.3, fade * (1.0 - min(min(a.x, a.y), a.z)));
    }
    gl_FragColor = vec4(c, 1.0);
  }`;

// A BufferGeometry over a Float32Array of positions (the overlays' lines and points).
const positionsGeometry = (a) => new THREE.BufferGeometry().setAttribute("position", new THREE.BufferAttribute(a, 3));

// Replaces `old` (removed from the scene, its geometries freed) by `group` with a render order.
function swapGroup(scene, old, group, renderOrder) {
  if (old) {
    scene.remove(old);
    old.traverse((o) => o.geometry?.dispose());
  }
  if (!group) return null;
  group.traverse((o) => {
    o.frustumCulled = false;
    o.renderOrder = renderOrder;
  });
  scene.add(group);
  return group;
}

export class MeshView {
  constructor(canvas, width, height) {
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: false });
    this.renderer.setPixelRatio(1);
    this.renderer.setClearColor(0x1b1e24);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera();
    this.camera.matrixAutoUpdate = false;
    this.camera.matrixWorldAutoUpdate = false;
    this.material = new THREE.ShaderMaterial({
      vertexShader, fragmentShader, side: THREE.DoubleSide,
      // Pushed back a little, so that the overlay's lines on the surface stay visible.
      polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
      uniforms: { wire: { value: 1 }, gridOrigin: { value: new THREE.Vector3() }, gridStep: { value: 1 } },
    });
    this.triangles = new TriangleBuffer(this.material);
    this.triangles.onChange = () => this.requestRender();
    this.scene.add(this.triangles.object);
    this.renderCount = 0;
    // Draw time (render + reading back a pixel), measured while redrawing continuously, on every
    // 8th draw: the read-back stalls the worker, fine when measuring and wasteful otherwise.
    this.drawMs = [];
    // Draw only when something changed (a frame, the camera, the view), unless `continuous`
    // (for measuring the renderer): software GL takes most of a core for a large mesh.
    this.dirty = true;
    this.continuous = false;
    this.resize(width, height);
    const gl = this.renderer.getContext();
    this.pixel = new Uint8Array(4);
    const loop = () => {
      if (this.dirty || this.continuous) {
        this.dirty = false;
        const t0 = performance.now();
        this.renderer.render(this.scene, this.camera);
        // Every 8th draw only: the read-back waits for the GPU process, which would otherwise
        // lower the rate being measured.
        if (this.continuous && this.renderCount % 8 === 0) {
          // finish() does not wait here (Chromium's WebGL in a worker); reading a pixel does.
          gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, this.pixel);
          this.drawMs.push(performance.now() - t0);
        }
        ++this.renderCount;
      }
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  // Edit overlays in model coordinates (Float32Arrays): skeleton bones (segment pairs) and
  // corners, the handle's region of influence and the handle (points), the region ball.
  setOverlay({ bones, corners, roi, handle, ball }) {
    const group = new THREE.Group();
    const geo = positionsGeometry;
    const points = (a, color, size) => {
      if (a?.length) group.add(new THREE.Points(geo(a), new THREE.PointsMaterial({ color, size, sizeAttenuation: false })));
    };
    if (bones?.length) group.add(new THREE.LineSegments(geo(bones), new THREE.LineBasicMaterial({ color: 0xff8c1a })));
    points(roi, 0x4fc3f7, 3);
    points(handle, 0xff3d6e, 5);
    points(corners, 0xffe14d, 8);
    if (ball) {
      // Three great circles of the region ball.
      const [x, y, z, r] = ball;
      const n = 96;
      const a = new Float32Array(3 * 2 * 3 * n);
      let o = 0;
      for (let c = 0; c < 3; ++c)
        for (let i = 0; i < n; ++i)
          for (const j of [i, i + 1]) {
            const t = (2 * Math.PI * j) / n;
            const u = r * Math.cos(t), v = r * Math.sin(t);
            const p = c === 0 ? [u, v, 0] : c === 1 ? [u, 0, v] : [0, u, v];
            a[o++] = x + p[0]; a[o++] = y + p[1]; a[o++] = z + p[2];
          }
      group.add(new THREE.LineSegments(geo(a), new THREE.LineBasicMaterial({ color: 0x7bd88f })));
    }
    // Drawn after the server's skeleton, so that what the user asks for shows over what M has.
    this.overlay = swapGroup(this.scene, this.overlay, group, 2);
    this.requestRender();
  }

  // Draws now and counts the pixels of each overlay colour (for the tests: is the overlay seen).
  overlayPixels() {
    this.renderer.render(this.scene, this.camera);
    const gl = this.renderer.getContext();
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const px = new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const want = { bones: [0xff, 0x8c, 0x1a], corners: [0xff, 0xe1, 0x4d], handle: [0xff, 0x3d, 0x6e], roi: [0x4f, 0xc3, 0xf7], ball: [0x7b, 0xd8, 0x8f], serverBones: [0x00, 0xe5, 0xff], serverCorners: [0xe0, 0x40, 0xfb] };
    const counts = Object.fromEntries(Object.keys(want).map((k) => [k, 0]));
    for (let i = 0; i < px.length; i += 4)
      for (const [k, c] of Object.entries(want))
        if (Math.abs(px[i] - c[0]) < 8 && Math.abs(px[i + 1] - c[1]) < 8 && Math.abs(px[i + 2] - c[2]) < 8) ++counts[k];
    return counts;
  }

  // The distance from model point x to the nearest live M vertex.
  nearestVertexDistance(r, x) {
    const step = r.step(), o = r.quant.origin;
    let best = Infinity;
    for (let v = 0; v < r.vertexBound; ++v) {
      if (!r.has[v]) continue;
      let d = 0;
      for (let k = 0; k < 3; ++k) d += (o[k] + r.q[3 * v + k] * step - x[k]) ** 2;
      best = Math.min(best, d);
    }
    return Math.sqrt(best);
  }

  // M edges whose dihedral angle exceeds `degrees` (a crease the remesh kept shows as many).
  sharpEdges(r, degrees) {
    const normals = new Map();
    const cos = Math.cos((degrees * Math.PI) / 180);
    const p = r.q;
    let sharp = 0;
    const key = (a, b) => (a < b ? a * 4294967296 + b : b * 4294967296 + a);
    for (const f of r.liveFaces()) {
      const v = [r.faces[3 * f], r.faces[3 * f + 1], r.faces[3 * f + 2]];
      const n = new Float64Array(9);
      faceNormal(p, 3 * v[0], 3 * v[1], 3 * v[2], n, 0);
      for (let k = 0; k < 3; ++k) {
        const e = key(v[k], v[(k + 1) % 3]);
        const other = normals.get(e);
        if (!other) normals.set(e, n);
        else if ((other[0] * n[0] + other[1] * n[1] + other[2] * n[2]) / (32767 * 32767) < cos) ++sharp;
      }
    }
    return sharp;
  }

  // The mean draw time since the last call (null when none was measured).
  takeDrawMs() {
    const d = this.drawMs;
    this.drawMs = [];
    return d.length ? d.reduce((a, b) => a + b, 0) / d.length : null;
  }

  // The WebGL implementation (software rendering shows as SwiftShader).
  rendererInfo() {
    const gl = this.renderer.getContext();
    const ext = gl.getExtension("WEBGL_debug_renderer_info");
    return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
  }

  requestRender() {
    this.dirty = true;
  }

  resize(width, height) {
    this.renderer.setSize(width, height, false);
    this.requestRender();
  }

  // The camera's world and projection matrices (column-major arrays of 16).
  setCamera(world, projection) {
    const c = this.camera;
    c.matrixWorld.fromArray(world);
    c.matrixWorldInverse.copy(c.matrixWorld).invert();
    c.projectionMatrix.fromArray(projection);
    c.projectionMatrixInverse.copy(c.projectionMatrix).invert();
    this.requestRender();
  }

  setWireframe(on) {
    this.material.uniforms.wire.value = on ? 1 : 0;
    this.requestRender();
  }

  get colourMode() {
    return this.triangles.colourMode;
  }

  setColourMode(mode) {
    this.triangles.setColourMode(mode);
  }

  get replica() {
    return this.triangles.replica;
  }

  get lastUpdate() {
    return this.triangles.lastUpdate;
  }

  update(r) {
    this.triangles.update(r);
    if (r.changes.skeleton || r.changes.keyframe || (r.boneEdges.length + r.corners.length > 0 && r.changes.vertices.length > 0))
      this.setServerSkeleton(r);
  }

  // M's skeleton as the server holds it (bones cyan, corners magenta), redrawn when it or its
  // vertices change; the edit overlay (orange/yellow) shows what the user asked for on D.
  setServerSkeleton(r) {
    this.serverSkeleton = swapGroup(this.scene, this.serverSkeleton, null);
    if (r.boneEdges.length + r.corners.length === 0) return this.requestRender();
    const step = r.step(), o = r.quant.origin;
    const at = (ids) => {
      const a = new Float32Array(3 * ids.length);
      for (let i = 0; i < ids.length; ++i)
        for (let k = 0; k < 3; ++k) a[3 * i + k] = o[k] + r.q[3 * ids[i] + k] * step;
      return a;
    };
    const geo = positionsGeometry;
    const group = new THREE.Group();
    if (r.boneEdges.length)
      group.add(new THREE.LineSegments(geo(at(r.boneEdges)), new THREE.LineBasicMaterial({ color: 0x00e5ff })));
    if (r.corners.length)
      group.add(new THREE.Points(geo(at(r.corners)), new THREE.PointsMaterial({ color: 0xe040fb, size: 6, sizeAttenuation: false })));
    this.serverSkeleton = swapGroup(this.scene, null, group, 1);
    this.requestRender();
  }

  verify(r) {
    return this.triangles.verify(r);
  }

}
