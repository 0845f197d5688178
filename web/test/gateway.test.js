// The gateway without a browser: the calls the page cannot make (the client-streaming
// CreateSession), the gRPC-web protocol, and errors passing through with their codes.
//   WEB_URL=http://127.0.0.1:PORT/ MESH_DIR=../shared/meshes node test/gateway.test.js
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { create } from "@bufbuild/protobuf";
import { Code, ConnectError, createClient } from "@connectrpc/connect";
import { createConnectTransport, createGrpcWebTransport } from "@connectrpc/connect-node";
import { CreateSessionChunkSchema, Frame_Kind, Remesh } from "../gen/dynremesh/v1/remesh_pb.js";

const url = process.env.WEB_URL;
const meshDir = process.env.MESH_DIR ?? "../shared/meshes";
if (!url) {
  console.error("gateway.test: set WEB_URL");
  process.exit(2);
}
const baseUrl = url.replace(/\/$/, "");
const connect = createClient(Remesh, createConnectTransport({ baseUrl, httpVersion: "1.1" }));
const grpcWeb = createClient(Remesh, createGrpcWebTransport({ baseUrl, httpVersion: "1.1" }));
let failed = 0;

async function check(name, fn) {
  try {
    await fn();
    console.log(`ok   ${name}`);
  } catch (e) {
    ++failed;
    console.log(`FAIL ${name}: ${e.stack}`);
  }
}

async function* chunks(bytes, params, size = 16384) {
  yield create(CreateSessionChunkSchema, { params, data: bytes.subarray(0, size) });
  for (let at = size; at < bytes.length; at += size) yield create(CreateSessionChunkSchema, { data: bytes.subarray(at, at + size) });
}

async function expectCode(code, fn) {
  try {
    await fn();
  } catch (e) {
    assert.equal(ConnectError.from(e).code, code, `code of: ${e.message}`);
    return ConnectError.from(e);
  }
  assert.fail(`expected ${Code[code]}`);
}

const kitten = readFileSync(join(meshDir, "kitten.off"));
const params = { format: "off", name: "kitten.off", iterations: 3, targets: { choice: { case: "targetEdgeRel", value: 1 } } };
let ref;

const timer = setTimeout(() => {
  console.error("gateway.test: timeout");
  process.exit(1);
}, 120000);

await check("CreateSession streamed in 16 kB chunks through the gateway (Connect)", async () => {
  const r = await connect.createSession(chunks(kitten, params));
  assert.equal(r.numFaces, 5000);
  assert.equal(r.iterations, 3);
  ref = { sessionId: r.sessionId, token: r.token };
});

await check("Attach over gRPC-web: a keyframe with the session's faces, then deltas to the cap", async () => {
  const abort = new AbortController();
  await connect.resume({ session: ref, seq: 1n });
  let n = 0;
  for await (const f of grpcWeb.attach({ session: ref }, { signal: abort.signal, timeoutMs: 60000 })) {
    if (n === 0) {
      assert.equal(f.kind, Frame_Kind.KEYFRAME);
      assert.ok(f.patch.facesDraco.length > 0);
    }
    ++n;
    if (f.iteration === 3 && f.kind !== Frame_Kind.HEARTBEAT) break;
  }
  abort.abort();
  assert.ok(n >= 2, `${n} frames`);
});

await check("errors keep their codes and messages: wrong token, unknown session, old seq, bad upload", async () => {
  await expectCode(Code.PermissionDenied, () => connect.pause({ session: { ...ref, token: "wrong" }, seq: 9n }));
  await expectCode(Code.NotFound, () => grpcWeb.pause({ session: { sessionId: "nope", token: "x" }, seq: 1n }));
  await connect.pause({ session: ref, seq: 5n });
  await expectCode(Code.FailedPrecondition, () => connect.pause({ session: ref, seq: 2n }));
  await expectCode(Code.InvalidArgument, () => connect.pause({ session: ref, seq: 0n }));
  const e = await expectCode(Code.InvalidArgument, () => connect.createSession(chunks(Buffer.from("OFF\n1 1 0\n"), params)));
  assert.match(e.rawMessage, /kitten\.off/);
});

await check("POST /upload answers proto JSON, and Connect's error JSON for a refused file", async () => {
  const q = encodeURIComponent(JSON.stringify({ format: "off", targets: { targetEdgeRel: 1 } }));
  const ok = await fetch(`${baseUrl}/upload?params=${q}`, { method: "POST", body: kitten });
  assert.equal(ok.status, 200);
  assert.equal((await ok.json()).numFaces, 5000);
  const bad = await fetch(`${baseUrl}/upload?params=${q}`, { method: "POST", body: "OFF\n" });
  assert.equal(bad.status, 400);
  assert.equal((await bad.json()).code, "invalid_argument");
  const noParams = await fetch(`${baseUrl}/upload`, { method: "POST", body: kitten });
  assert.equal(noParams.status, 400);
});

await check("CloseSession ends the session", async () => {
  await connect.closeSession({ session: ref, seq: 10n });
  await expectCode(Code.NotFound, () => connect.pause({ session: ref, seq: 11n }));
});

clearTimeout(timer);
console.log(`\ngateway.test: ${failed ? `${failed} failed` : "all passed"}`);
process.exit(failed ? 1 : 0);
