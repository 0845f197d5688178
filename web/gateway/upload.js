// POST /upload?params=<SessionParams as proto JSON> with the raw mesh file as the body.
// Browsers cannot stream a request body through fetch over HTTP/1.1, and connect-web offers
// no client-streaming calls, so the page uploads the file with XMLHttpRequest (which reports
// upload progress) and the gateway turns the body into CreateSession's chunk stream: the first
// chunk carries the params, each further chunk at most CHUNK bytes. Answers the
// CreateSessionResponse as proto JSON, or {code, message} in Connect's error format.
import { create, fromJson, toJson } from "@bufbuild/protobuf";
import { Code, ConnectError } from "@connectrpc/connect";
import {
  CreateSessionChunkSchema,
  CreateSessionResponseSchema,
  Remesh,
  SessionParamsSchema,
} from "../gen/dynremesh/v1/remesh_pb.js";

const CHUNK = 1 << 20;

// Connect's HTTP mapping of error codes.
const HTTP_STATUS = {
  [Code.InvalidArgument]: 400,
  [Code.FailedPrecondition]: 400,
  [Code.OutOfRange]: 400,
  [Code.Unauthenticated]: 401,
  [Code.PermissionDenied]: 403,
  [Code.NotFound]: 404,
  [Code.AlreadyExists]: 409,
  [Code.Aborted]: 409,
  [Code.ResourceExhausted]: 429,
  [Code.Canceled]: 499,
  [Code.Unimplemented]: 501,
  [Code.Unavailable]: 503,
  [Code.DeadlineExceeded]: 504,
};

function codeName(code) {
  return Code[code].replace(/[A-Z]/g, (c, i) => (i ? "_" : "") + c.toLowerCase());
}

function sendJson(res, status, body) {
  const text = JSON.stringify(body);
  res.writeHead(status, { "content-type": "application/json", "content-length": Buffer.byteLength(text) });
  res.end(text);
}

function parseParams(url) {
  const raw = url.searchParams.get("params");
  if (!raw) throw new ConnectError("upload: the params query parameter (SessionParams as JSON) is missing", Code.InvalidArgument);
  try {
    return fromJson(SessionParamsSchema, JSON.parse(raw));
  } catch (e) {
    throw new ConnectError(`upload: params is not a valid SessionParams: ${e.message}`, Code.InvalidArgument);
  }
}

// The request body as CreateSession chunks, the params in the first one.
async function* chunks(req, params) {
  let first = true;
  for await (const buf of req) {
    for (let at = 0; at < buf.length; at += CHUNK) {
      const data = buf.subarray(at, Math.min(buf.length, at + CHUNK));
      yield create(CreateSessionChunkSchema, first ? { params, data } : { data });
      first = false;
    }
  }
  if (first) yield create(CreateSessionChunkSchema, { params });
}

export async function handleUpload(upstream, req, res, url) {
  const abort = new AbortController();
  res.on("close", () => {
    if (!res.writableFinished) abort.abort();
  });
  try {
    if (req.method !== "POST") throw new ConnectError("upload: use POST", Code.InvalidArgument);
    const params = parseParams(url);
    const response = await upstream.clientStream(Remesh.method.createSession, chunks(req, params), abort.signal);
    sendJson(res, 200, toJson(CreateSessionResponseSchema, response));
  } catch (e) {
    const err = ConnectError.from(e);
    if (!req.complete) {
      // Answered before the body was read (a limit hit mid-upload): the connection cannot carry
      // another request, since the rest of this body is still on its way. Read the rest (so the
      // browser, still sending, sees the answer instead of a reset), then close.
      res.setHeader("connection", "close");
      req.resume();
    }
    if (!res.headersSent) sendJson(res, HTTP_STATUS[err.code] ?? 500, { code: codeName(err.code), message: err.rawMessage });
  }
}
