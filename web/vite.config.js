import { defineConfig } from "vite";

export default defineConfig({
  build: { outDir: "dist", target: "es2022", chunkSizeWarningLimit: 2000 },
  // The render worker is an ES module (it shares modules with the page).
  worker: { format: "es" },
});
