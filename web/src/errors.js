// Server errors in plain words for the page (codes as in proto/dynremesh/v1/remesh.proto).
import { Code, ConnectError } from "@connectrpc/connect";

const LEAD = {
  [Code.InvalidArgument]: "The server refused this",
  [Code.ResourceExhausted]: "A server limit was reached",
  [Code.NotFound]: "The session no longer exists (closed, or timed out while idle)",
  [Code.PermissionDenied]: "The server did not accept this session's token",
  [Code.FailedPrecondition]: "Not possible right now",
  [Code.Unavailable]: "The remesh server cannot be reached",
  [Code.DeadlineExceeded]: "The server took too long to answer",
  [Code.Canceled]: "Cancelled",
  [Code.Unimplemented]: "This server does not offer that (yet)",
};

export function plainWords(e) {
  const err = ConnectError.from(e);
  const lead = LEAD[err.code] ?? "Something went wrong";
  return err.rawMessage ? `${lead}: ${err.rawMessage}` : `${lead}.`;
}

// Connect's JSON error body ({code: "invalid_argument", message}) as a ConnectError.
export function fromJsonError(body, httpStatus) {
  const name = String(body?.code ?? "").replace(/_([a-z])/g, (_, c) => c.toUpperCase());
  const key = Object.keys(Code).find((k) => k.toLowerCase() === name.toLowerCase());
  const code = key ? Code[key] : Code.Unknown;
  return new ConnectError(body?.message ?? `HTTP ${httpStatus}`, code);
}
