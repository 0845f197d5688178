// Uploads a mesh file to the gateway's /upload endpoint (see web/gateway/upload.js) with
// XMLHttpRequest, which, unlike fetch, reports upload progress.
import { create, fromJson, toJsonString } from "@bufbuild/protobuf";
import { Code, ConnectError } from "@connectrpc/connect";
import { CreateSessionResponseSchema, SessionParamsSchema } from "../gen/dynremesh/v1/remesh_pb.js";
import { fromJsonError } from "./errors.js";

export function createSession(body, params, onProgress) {
  const json = toJsonString(SessionParamsSchema, create(SessionParamsSchema, params));
  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    xhr.open("POST", `/upload?params=${encodeURIComponent(json)}`);
    xhr.setRequestHeader("content-type", "application/octet-stream");
    xhr.upload.onprogress = (e) => e.lengthComputable && onProgress(e.loaded / e.total);
    xhr.onerror = () => reject(new ConnectError("the upload to the gateway failed (network error)", Code.Unavailable));
    xhr.onload = () => {
      let body = null;
      try {
        body = JSON.parse(xhr.responseText);
      } catch {
        /* not JSON: reported below */
      }
      if (xhr.status === 200 && body) resolve(fromJson(CreateSessionResponseSchema, body));
      else reject(fromJsonError(body, xhr.status));
    };
    xhr.send(body);
  });
}
