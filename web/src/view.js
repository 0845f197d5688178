// The three.js view of a Replica, run in the render worker on an OffscreenCanvas: one
// non-indexed triangle buffer (three corners per live face) that is rewritten in place after
// every frame, flat shading from per-face normals, and the wireframe drawn in the same pass from
// barycentric coordinates, so a 100k-face mesh is one draw call. Colours: plain, triangle
// quality Q, or vertex valence. The camera is set from outside (the page's orbit controls).
import * as THREE from "three";

const vertexShader = /* glsl */ `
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
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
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

const BASE = [0.72, 0.74, 0.78];

// Q = (6/sqrt 3) A / (s h): 1 for an equilateral triangle, 0 for a degenerate one.
function triangleQuality(p, a, b, c) {
  const ux = p[b] - p[a], uy = p[b + 1] - p[a + 1], uz = p[b + 2] - p[a + 2];
  const vx = p[c] - p[a], vy = p[c + 1] - p[a + 1], vz = p[c + 2] - p[a + 2];
  const wx = p[c] - p[b], wy = p[c + 1] - p[b + 1], wz = p[c + 2] - p[b + 2];
  const cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
  const area = 0.5 * Math.sqrt(cx * cx + cy * cy + cz * cz);
  const la = Math.sqrt(ux * ux + uy * uy + uz * uz);
  const lb = Math.sqrt(vx * vx + vy * vy + vz * vz);
  const lc = Math.sqrt(wx * wx + wy * wy + wz * wz);
  const s = 0.5 * (la + lb + lc);
  const h = Math.max(la, lb, lc);
  return s > 0 && h > 0 ? (6 / Math.sqrt(3)) * area / (s * h) : 0;
}

// The unit normal of triangle (a, b, c), written to the three corners at out[o..o+8].
function faceNormal(p, a, b, c, out, o) {
  const ux = p[b] - p[a], uy = p[b + 1] - p[a + 1], uz = p[b + 2] - p[a + 2];
  const vx = p[c] - p[a], vy = p[c + 1] - p[a + 1], vz = p[c + 2] - p[a + 2];
  let x = uy * vz - uz * vy, y = uz * vx - ux * vz, z = ux * vy - uy * vx;
  const len = Math.sqrt(x * x + y * y + z * z) || 1;
  x /= len; y /= len; z /= len;
  out[o] = out[o + 3] = out[o + 6] = x;
  out[o + 1] = out[o + 4] = out[o + 7] = y;
  out[o + 2] = out[o + 5] = out[o + 8] = z;
}

// Red (Q <= 0.4) through yellow (0.7) to green (Q = 1): remeshed triangles sit between 0.6 and 1.
function ramp(q, out, o) {
  const t = Math.min(1, Math.max(0, (q - 0.4) / 0.6));
  out[o] = t < 0.5 ? 0.85 : 0.85 - (t - 0.5) * 1.3;
  out[o + 1] = t < 0.5 ? 0.15 + t * 1.4 : 0.85;
  out[o + 2] = 0.15;
}

// Deviation from the regular valence (6 inside, 4 on the boundary).
const VALENCE_COLOURS = {
  "-3": [0.45, 0.1, 0.55], "-2": [0.2, 0.25, 0.85], "-1": [0.35, 0.65, 0.95], "0": [0.3, 0.75, 0.35],
  "1": [0.95, 0.75, 0.2], "2": [0.9, 0.35, 0.15], "3": [0.7, 0.05, 0.1],
};

// Valence of every vertex id and whether it is on the boundary (a directed edge without its twin).
function valences(r) {
  const faceCount = new Uint32Array(r.vertexBound);
  const directed = new Set();
  const key = (a, b) => a * 4294967296 + b;
  for (const f of r.liveFaces()) {
    const a = r.faces[3 * f], b = r.faces[3 * f + 1], c = r.faces[3 * f + 2];
    ++faceCount[a]; ++faceCount[b]; ++faceCount[c];
    directed.add(key(a, b)); directed.add(key(b, c)); directed.add(key(c, a));
  }
  const boundary = new Uint8Array(r.vertexBound);
  for (const k of directed) {
    const a = Math.floor(k / 4294967296), b = k % 4294967296;
    if (!directed.has(key(b, a))) boundary[a] = boundary[b] = 1;
  }
  // A boundary vertex has one more edge than faces.
  const valence = new Uint32Array(r.vertexBound);
  for (let v = 0; v < r.vertexBound; ++v) valence[v] = faceCount[v] + boundary[v];
  return { valence, boundary };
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
      vertexShader, fragmentShader, uniforms: { wire: { value: 1 } }, side: THREE.DoubleSide,
    });
    this.geometry = null;
    this.mesh = null;
    this.capacity = 0;
    this.colourMode = "plain";
    this.positionsScratch = null;
    this.replica = null;
    this.renderCount = 0;
    // Draw only when something changed (a frame, the camera, the view), unless `continuous`
    // (for measuring the renderer): software GL takes most of a core for a large mesh.
    this.dirty = true;
    this.continuous = false;
    this.resize(width, height);
    const loop = () => {
      if (this.dirty || this.continuous) {
        this.dirty = false;
        this.renderer.render(this.scene, this.camera);
        ++this.renderCount;
      }
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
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

  setColourMode(mode) {
    this.colourMode = mode;
    if (this.replica) this.update(this.replica);
  }

  ensureCapacity(faces) {
    if (faces <= this.capacity) return;
    const cap = Math.max(1024, Math.ceil(faces * 1.5));
    if (this.mesh) {
      this.scene.remove(this.mesh);
      this.geometry.dispose();
    }
    const g = new THREE.BufferGeometry();
    const pos = new THREE.BufferAttribute(new Float32Array(9 * cap), 3);
    const col = new THREE.BufferAttribute(new Float32Array(9 * cap), 3);
    const nrm = new THREE.BufferAttribute(new Float32Array(9 * cap), 3);
    for (const a of [pos, col, nrm]) a.setUsage(THREE.DynamicDrawUsage);
    const bary = new Uint8Array(9 * cap);
    for (let i = 0; i < 9 * cap; i += 9) bary[i] = bary[i + 4] = bary[i + 8] = 1;
    g.setAttribute("position", pos);
    g.setAttribute("color", col);
    g.setAttribute("faceNormal", nrm);
    g.setAttribute("bary", new THREE.BufferAttribute(bary, 3, true));
    // The box never changes within a session; no per-frame bounds computation.
    g.boundingSphere = new THREE.Sphere(new THREE.Vector3(), Infinity);
    this.geometry = g;
    this.mesh = new THREE.Mesh(g, this.material);
    this.mesh.frustumCulled = false;
    this.scene.add(this.mesh);
    this.capacity = cap;
  }

  // Rewrites the triangle buffer from the replica (after every applied frame).
  update(r) {
    this.replica = r;
    this.ensureCapacity(r.numFaces);
    const p = (this.positionsScratch = r.positions(this.positionsScratch));
    const pos = this.geometry.attributes.position.array;
    const col = this.geometry.attributes.color.array;
    const nrm = this.geometry.attributes.faceNormal.array;
    const val = this.colourMode === "valence" ? valences(r) : null;
    let o = 0;
    for (const f of r.liveFaces()) {
      const a = 3 * r.faces[3 * f], b = 3 * r.faces[3 * f + 1], c = 3 * r.faces[3 * f + 2];
      pos[o] = p[a]; pos[o + 1] = p[a + 1]; pos[o + 2] = p[a + 2];
      pos[o + 3] = p[b]; pos[o + 4] = p[b + 1]; pos[o + 5] = p[b + 2];
      pos[o + 6] = p[c]; pos[o + 7] = p[c + 1]; pos[o + 8] = p[c + 2];
      faceNormal(p, a, b, c, nrm, o);
      if (this.colourMode === "quality") {
        ramp(triangleQuality(p, a, b, c), col, o);
        col[o + 3] = col[o + 6] = col[o]; col[o + 4] = col[o + 7] = col[o + 1]; col[o + 5] = col[o + 8] = col[o + 2];
      } else if (val) {
        for (let k = 0; k < 3; ++k) {
          const v = r.faces[3 * f + k];
          const dev = Math.max(-3, Math.min(3, val.valence[v] - (val.boundary[v] ? 4 : 6)));
          const c3 = VALENCE_COLOURS[dev];
          col[o + 3 * k] = c3[0]; col[o + 3 * k + 1] = c3[1]; col[o + 3 * k + 2] = c3[2];
        }
      } else {
        for (let k = 0; k < 9; k += 3) { col[o + k] = BASE[0]; col[o + k + 1] = BASE[1]; col[o + k + 2] = BASE[2]; }
      }
      o += 9;
    }
    for (const name of ["position", "color", "faceNormal"]) {
      const attr = this.geometry.attributes[name];
      attr.clearUpdateRanges();
      attr.addUpdateRange(0, o);
      attr.needsUpdate = true;
    }
    this.geometry.setDrawRange(0, o / 3);
    this.requestRender();
  }
}
