// The dashboard builds into web/dist with relative asset paths, so it works from
// any path (endoswarm serve --web-root web/dist serves it at /).
import { defineConfig } from "vite";

export default defineConfig({
  base: "./",
  build: {
    outDir: "dist",
    emptyOutDir: true,
    sourcemap: true,
    chunkSizeWarningLimit: 1500,
  },
  server: {
    // `npm run dev` proxies the API and the WebSocket to a local endoswarm serve.
    proxy: {
      "/api": "http://127.0.0.1:8080",
      "/ws": { target: "ws://127.0.0.1:8080", ws: true },
    },
  },
});
