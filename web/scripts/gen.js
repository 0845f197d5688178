// Generates the protobuf-es stubs (gen/dynremesh/v1/remesh_pb.js) from ../proto with Debian's
// protoc and the pinned @bufbuild/protoc-gen-es. The gateway and the page import the same file.
import { execFileSync } from "node:child_process";
import { mkdirSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const web = join(dirname(fileURLToPath(import.meta.url)), "..");
const plugin = join(web, "node_modules", ".bin", "protoc-gen-es");
mkdirSync(join(web, "gen"), { recursive: true });
execFileSync(
  "protoc",
  [
    `--plugin=protoc-gen-es=${plugin}`,
    `--es_out=${join(web, "gen")}`,
    "--es_opt=target=js+dts,import_extension=js",
    `-I${join(web, "..", "proto")}`,
    "dynremesh/v1/remesh.proto",
  ],
  { stdio: "inherit" },
);
console.log("gen: web/gen/dynremesh/v1/remesh_pb.js");
