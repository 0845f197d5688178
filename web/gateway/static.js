// Serves the built page (web/dist) and the sample meshes the page offers.
import { createReadStream, readdirSync, statSync } from "node:fs";
import { basename, extname, join, normalize, resolve, sep } from "node:path";

const TYPES = {
  ".html": "text/html; charset=utf-8",
  ".js": "text/javascript; charset=utf-8",
  ".css": "text/css; charset=utf-8",
  ".wasm": "application/wasm",
  ".json": "application/json",
  ".svg": "image/svg+xml",
  ".png": "image/png",
  ".ico": "image/x-icon",
};
export const MESH_EXTENSIONS = [".obj", ".off", ".ply", ".stl"];

function sendFile(res, path, type, head) {
  let st;
  try {
    st = statSync(path);
  } catch {
    st = null;
  }
  if (!st || !st.isFile()) return false;
  res.writeHead(200, {
    "content-type": type,
    "content-length": st.size,
    "cache-control": "no-cache",
  });
  if (head) res.end();
  else createReadStream(path).pipe(res);
  return true;
}

export function serveStatic(root, req, res, url) {
  let rel = decodeURIComponent(url.pathname);
  if (rel.endsWith("/")) rel += "index.html";
  const path = resolve(root, "." + normalize(rel));
  if (path !== resolve(root) && !path.startsWith(resolve(root) + sep)) return false;
  return sendFile(res, path, TYPES[extname(path)] ?? "application/octet-stream", req.method === "HEAD");
}

// Sample meshes: files given on the command line, or every mesh file in a given directory.
export function collectSamples(paths) {
  const out = new Map();
  for (const p of paths) {
    let st;
    try {
      st = statSync(p);
    } catch {
      console.warn(`gateway: sample ${p} does not exist, skipped`);
      continue;
    }
    const files = st.isDirectory()
      ? readdirSync(p).filter((f) => MESH_EXTENSIONS.includes(extname(f).toLowerCase())).sort().map((f) => join(p, f))
      : [p];
    for (const f of files) out.set(basename(f), { path: f, size: statSync(f).size });
  }
  return out;
}

export function serveSamples(samples, req, res, url) {
  if (url.pathname === "/samples") {
    const list = [...samples].map(([name, s]) => ({ name, size: s.size }));
    const text = JSON.stringify(list);
    res.writeHead(200, { "content-type": "application/json", "content-length": Buffer.byteLength(text) });
    res.end(text);
    return true;
  }
  const name = decodeURIComponent(url.pathname.slice("/samples/".length));
  const s = samples.get(name);
  if (!s) return false;
  return sendFile(res, s.path, "application/octet-stream", req.method === "HEAD");
}
