// rigstream — decoding rig JSON v0.3.0 segments in browsers and Web Workers through the
// WebAssembly build of the C++ decoder. This is the entry of browsers and bundlers (the
// `default` condition); Node.js gets node.js, and rigstream/inline is inline.js.
//
// The .wasm files and the worker are referenced with literal `new URL('./…', import.meta.url)`
// patterns (load-url.js and below), which Vite and webpack 5 follow with no configuration.
// View lifetime of decoded data: core.js and docs/npm.md.
import { entryPoints } from './entry.js';
import { loadModule } from './load-url.js';
import { spawnBrowserWorker, browserCores } from './browser-worker.js';

export * from './common.js';

export const { createDecoder, createWorkerDecoder } = entryPoints({
  loadModule, spawnWorker: spawnBrowserWorker, hardwareConcurrency: browserCores,
});
