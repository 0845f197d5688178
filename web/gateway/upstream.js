// The gateway's side towards dynremesh-server: a plain @grpc/grpc-js client that (de)serializes
// with the protobuf-es schemas generated from proto/, so there is one set of stubs for the page
// and the gateway and no second protobuf runtime in between.
import * as grpc from "@grpc/grpc-js";
import { create, fromBinary, toBinary } from "@bufbuild/protobuf";
import { Code, ConnectError } from "@connectrpc/connect";
import { once } from "node:events";

// The C++ server sends keyframes of several MB for large meshes; the default 4 MB cap is too small.
const CHANNEL_OPTIONS = {
  "grpc.max_receive_message_length": -1,
  "grpc.max_send_message_length": -1,
  "grpc.keepalive_time_ms": 30000,
};

// gRPC status codes and Connect codes share their numbers (1 = canceled … 16 = unauthenticated).
export function toConnectError(err, what) {
  if (err instanceof ConnectError) return err;
  const code = typeof err?.code === "number" && err.code > 0 && err.code <= 16 ? err.code : Code.Unknown;
  let message = err?.details || err?.message || String(err);
  if (code === Code.Unavailable) message = `${what}: dynremesh-server is unreachable (${message})`;
  return new ConnectError(message, code);
}

export class Upstream {
  constructor(address, service) {
    this.address = address;
    this.service = service;
    this.client = new grpc.Client(address, grpc.credentials.createInsecure(), CHANNEL_OPTIONS);
  }

  close() {
    this.client.close();
  }

  path(method) {
    return `/${this.service.typeName}/${method.name}`;
  }

  static codec(method) {
    return {
      serialize: (msg) => Buffer.from(toBinary(method.input, create(method.input, msg))),
      deserialize: (bytes) => fromBinary(method.output, bytes),
    };
  }

  static options(signal, timeoutMs) {
    const o = {};
    if (timeoutMs !== undefined) o.deadline = new Date(Date.now() + timeoutMs);
    return o;
  }

  // One request, one response; the call is cancelled when `signal` aborts.
  unary(method, request, signal, timeoutMs) {
    const { serialize, deserialize } = Upstream.codec(method);
    return new Promise((resolve, reject) => {
      const call = this.client.makeUnaryRequest(
        this.path(method), serialize, deserialize, request, new grpc.Metadata(),
        Upstream.options(signal, timeoutMs),
        (err, response) => (err ? reject(toConnectError(err, method.name)) : resolve(response)),
      );
      cancelOnAbort(signal, call);
    });
  }

  // One request, a stream of responses. Node's stream back-pressure reaches the server through
  // HTTP/2 flow control, so a slow browser makes the server send fewer, larger deltas.
  async *serverStream(method, request, signal, timeoutMs) {
    const { serialize, deserialize } = Upstream.codec(method);
    const call = this.client.makeServerStreamRequest(
      this.path(method), serialize, deserialize, request, new grpc.Metadata(),
      Upstream.options(signal, timeoutMs),
    );
    const detach = cancelOnAbort(signal, call);
    try {
      for await (const message of call) yield message;
    } catch (err) {
      throw toConnectError(err, method.name);
    } finally {
      detach();
      call.cancel();
    }
  }

  // A stream of requests (any async iterable), one response.
  clientStream(method, requests, signal, timeoutMs) {
    const { serialize, deserialize } = Upstream.codec(method);
    let call;
    const done = new Promise((resolve, reject) => {
      call = this.client.makeClientStreamRequest(
        this.path(method), serialize, deserialize, new grpc.Metadata(),
        Upstream.options(signal, timeoutMs),
        (err, response) => (err ? reject(toConnectError(err, method.name)) : resolve(response)),
      );
    });
    const detach = cancelOnAbort(signal, call);
    const pump = (async () => {
      try {
        for await (const r of requests) {
          if (!call.write(r)) await Promise.race([once(call, "drain"), done]);
        }
        call.end();
      } catch (err) {
        call.cancel();
        throw err;
      }
    })();
    // A failed pump (the browser's upload broke) wins over the server's CANCELLED answer.
    return Promise.all([pump, done]).then(([, response]) => response).finally(detach);
  }
}

function cancelOnAbort(signal, call) {
  if (!signal) return () => {};
  const onAbort = () => call.cancel();
  if (signal.aborted) onAbort();
  signal.addEventListener("abort", onAbort, { once: true });
  return () => signal.removeEventListener("abort", onAbort);
}
