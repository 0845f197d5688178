// dynremesh web gateway: serves the page and speaks Connect / gRPC-web / gRPC to it, forwarding
// every call to dynremesh-server over gRPC (HTTP/2). See web/README.md for why it exists.
//
//   node gateway/main.js --server 127.0.0.1:50051 [--listen 127.0.0.1:8080] [--static dist]
//                        [--samples FILE_OR_DIR]...
import { connectNodeAdapter } from "@connectrpc/connect-node";
import { createServer } from "node:http";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import { parseArgs } from "node:util";
import { remeshRoutes } from "./routes.js";
import { collectSamples, serveSamples, serveStatic } from "./static.js";
import { handleUpload } from "./upload.js";
import { Upstream } from "./upstream.js";
import { Remesh } from "../gen/dynremesh/v1/remesh_pb.js";

const web = join(dirname(fileURLToPath(import.meta.url)), "..");

function usage(message) {
  console.error(`gateway: ${message}`);
  console.error("usage: node gateway/main.js --server HOST:PORT [--listen HOST:PORT] [--static DIR] [--samples PATH]...");
  process.exit(2);
}

function options() {
  let values;
  try {
    ({ values } = parseArgs({
      options: {
        server: { type: "string", default: process.env.DYNREMESH_SERVER },
        listen: { type: "string", default: process.env.DYNREMESH_WEB_LISTEN ?? "127.0.0.1:8080" },
        static: { type: "string", default: join(web, "dist") },
        samples: { type: "string", multiple: true, default: [] },
      },
    }));
  } catch (e) {
    usage(e.message);
  }
  if (!values.server) usage("--server HOST:PORT (or DYNREMESH_SERVER) is required");
  const m = /^(.*):(\d+)$/.exec(values.listen);
  if (!m || Number(m[2]) > 65535) usage(`--listen ${values.listen} is not HOST:PORT`);
  return { ...values, host: m[1].replace(/^\[|\]$/g, ""), port: Number(m[2]) };
}

const opt = options();
const upstream = new Upstream(opt.server, Remesh);
const samples = collectSamples(opt.samples);
const connect = connectNodeAdapter({
  routes: remeshRoutes(upstream),
  // Keyframes of large meshes are big; the page's requests are small.
  writeMaxBytes: 1 << 30,
  readMaxBytes: 64 << 20,
});

const server = createServer((req, res) => {
  const url = new URL(req.url, "http://gateway");
  if (url.pathname.startsWith(`/${Remesh.typeName}/`)) return connect(req, res);
  if (url.pathname === "/upload") return void handleUpload(upstream, req, res, url);
  if (url.pathname === "/healthz") return void res.end("ok\n");
  if ((req.method === "GET" || req.method === "HEAD") && url.pathname.startsWith("/samples")) {
    if (serveSamples(samples, req, res, url)) return;
  } else if ((req.method === "GET" || req.method === "HEAD") && serveStatic(opt.static, req, res, url)) {
    return;
  }
  res.writeHead(404, { "content-type": "text/plain" });
  res.end(`not found: ${url.pathname}\n`);
});
// Attach streams stay open for the whole session.
server.requestTimeout = 0;
server.keepAliveTimeout = 60000;

server.on("error", (e) => {
  console.error(`gateway: ${e.message}`);
  process.exit(1);
});
server.listen(opt.port, opt.host, () => {
  const a = server.address();
  const host = a.family === "IPv6" ? `[${a.address}]` : a.address;
  console.log(`gateway listening on http://${host}:${a.port}/ (dynremesh-server at ${opt.server}, ${samples.size} samples)`);
});

function stop(signal) {
  console.log(`gateway: ${signal}, stopping`);
  server.close();
  server.closeAllConnections();
  upstream.close();
  setTimeout(() => process.exit(0), 2000).unref();
}
process.on("SIGINT", () => stop("SIGINT"));
process.on("SIGTERM", () => stop("SIGTERM"));
