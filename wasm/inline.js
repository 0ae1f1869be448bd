// rigstream/inline — the same API as `rigstream` with the WebAssembly module embedded in the
// JavaScript (dist/wasm-inline.js), for toolchains without asset handling (esbuild, Rollup with
// no plugins, a <script type="module"> from a CDN). Workers: the pool sends them the module, so
// only the worker script must be reachable — next to this file by default (a CDN), or wherever
// { workerUrl } says (a bundle of 'rigstream/worker').
import { entryPoints } from './entry.js';
import { loadModule } from './load-inline.js';
import { spawnBrowserWorker, browserCores } from './browser-worker.js';

export * from './common.js';

export const { createDecoder, createWorkerDecoder } = entryPoints({
  loadModule, spawnWorker: spawnBrowserWorker, hardwareConcurrency: browserCores,
});
