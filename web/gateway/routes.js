// The Connect / gRPC-web face of the gateway: every method of dynremesh.v1.Remesh, each
// forwarded as is to dynremesh-server. Browsers reach the unary and server-streaming methods
// through @connectrpc/connect-web; the client-streaming uploads (CreateSession, SubmitJob) work
// for non-browser Connect clients here and for browsers through the upload endpoint (upload.js).
import { Remesh } from "../gen/dynremesh/v1/remesh_pb.js";

export function remeshRoutes(upstream) {
  const impl = {};
  for (const method of Remesh.methods) {
    switch (method.methodKind) {
      case "unary":
        impl[method.localName] = (req, ctx) =>
          upstream.unary(method, req, ctx.signal, ctx.timeoutMs());
        break;
      case "server_streaming":
        impl[method.localName] = (req, ctx) =>
          upstream.serverStream(method, req, ctx.signal, ctx.timeoutMs());
        break;
      case "client_streaming":
        impl[method.localName] = (reqs, ctx) =>
          upstream.clientStream(method, reqs, ctx.signal, ctx.timeoutMs());
        break;
      default:
        throw new Error(`gateway: ${method.name} is ${method.methodKind}, which it does not forward`);
    }
  }
  return (router) => router.service(Remesh, impl);
}
