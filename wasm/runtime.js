// Loading the WebAssembly module: variant choice, compilation (cached per URL), instantiation
// through Emscripten's MODULARIZE glue, and the two runtime imports that touch the heap.
//
// Why we replace two imports: Segment#free() detaches every outstanding view by calling
// memory.grow(0) (see "View lifetime" in docs/npm.md). Emscripten 3.1.6's glue caches HEAPU8 and
// only refreshes it when *it* grows the heap, so its memcpy and resize imports would use a detached
// buffer afterwards. Ours always read memory.buffer afresh.

// (module (func (result v128) i32.const 0 i8x16.splat)) — valid only where WASM SIMD is.
const SIMD_PROBE = new Uint8Array([
  0x00, 0x61, 0x73, 0x6d, 0x01, 0x00, 0x00, 0x00,  // magic, version 1
  0x01, 0x05, 0x01, 0x60, 0x00, 0x01, 0x7b,        // type section: () -> v128
  0x03, 0x02, 0x01, 0x00,                          // function section: one function of type 0
  0x0a, 0x08, 0x01, 0x06, 0x00,                    // code section: one body, no locals
  0x41, 0x00, 0xfd, 0x0f, 0x0b,                    // i32.const 0; i8x16.splat; end
]);

const PAGE_BYTES = 65536;
const MAX_HEAP_BYTES = 2147483648;  // -sMAXIMUM_MEMORY in cmake/RigstreamWasm.cmake
// The only imports the module may have ("module.name"); tests/node checks the built modules
// against this list. environ_* come from getenv() (simdjson reads SIMDJSON_FORCE_IMPLEMENTATION).
export const EXPECTED_IMPORTS = Object.freeze([
  'env.abort', 'env.emscripten_memcpy_big', 'env.emscripten_resize_heap',
  'wasi_snapshot_preview1.environ_get', 'wasi_snapshot_preview1.environ_sizes_get',
]);

const isNode = typeof process !== 'undefined' && !!(process.versions && process.versions.node);
const compiledModules = new Map();  // URL -> Promise<WebAssembly.Module>

/** True when this engine validates WASM SIMD (the probe module above). */
export function simdSupported() {
  try {
    return WebAssembly.validate(SIMD_PROBE);
  } catch {
    return false;
  }
}

function chooseVariant(simd) {
  if (simd === undefined || simd === null) return simdSupported() ? 'simd' : 'scalar';
  if (simd && !simdSupported()) throw new Error('rigstream: WASM SIMD was requested but this engine lacks it');
  return simd ? 'simd' : 'scalar';
}

function importGlue(variant) {
  // Two literal specifiers so that bundlers see both files.
  return variant === 'simd' ? import('./rigstream-simd.mjs') : import('./rigstream-scalar.mjs');
}

async function fetchBytes(url) {
  if (isNode && url.protocol === 'file:') {
    const { readFile } = await import('node:fs/promises');
    return readFile(url);
  }
  const response = await fetch(url, { credentials: 'same-origin' });
  if (!response.ok) throw new Error(`rigstream: cannot load ${url.href}: HTTP ${response.status}`);
  return response.arrayBuffer();
}

async function compileFromUrl(url) {
  if (!(isNode && url.protocol === 'file:') && typeof WebAssembly.compileStreaming === 'function') {
    try {
      return await WebAssembly.compileStreaming(fetch(url, { credentials: 'same-origin' }));
    } catch {
      // e.g. a server without the application/wasm MIME type: compile from the bytes instead.
    }
  }
  return WebAssembly.compile(await fetchBytes(url));
}

function compileVariant(variant, options) {
  if (options.wasmModule) return Promise.resolve(options.wasmModule);
  if (options.wasmBinary) return WebAssembly.compile(options.wasmBinary);
  const url = new URL(options.wasmUrl || `./rigstream-${variant}.wasm`, import.meta.url);
  let compiled = compiledModules.get(url.href);
  if (!compiled) {
    compiled = compileFromUrl(url);
    compiledModules.set(url.href, compiled);
    compiled.catch(() => compiledModules.delete(url.href));
  }
  return compiled;
}

// Emscripten's growth policy (+20 %, at most 96 MiB beyond the request, smaller steps on failure).
function growHeap(memory, requestedBytes) {
  const current = memory.buffer.byteLength;
  if (requestedBytes > MAX_HEAP_BYTES) return 0;
  for (let divisor = 1; divisor <= 4; divisor *= 2) {
    let target = Math.min(current * (1 + 0.2 / divisor), requestedBytes + 100663296);
    target = Math.max(target, requestedBytes, current + PAGE_BYTES);
    const size = Math.min(MAX_HEAP_BYTES, Math.ceil(target / PAGE_BYTES) * PAGE_BYTES);
    try {
      memory.grow((size - current) / PAGE_BYTES);
      return 1;
    } catch {
      // try a smaller step
    }
  }
  return 0;
}

// Replaces every glue import that touches memory; `imports` is the glue's import object.
function installHeapImports(imports, memoryOf) {
  const env = imports.env;
  const wasi = imports.wasi_snapshot_preview1;
  for (const name of ['emscripten_memcpy_big', 'emscripten_resize_heap']) {
    if (!env || typeof env[name] !== 'function') throw new Error(`rigstream: the WebAssembly glue lacks ${name}`);
  }
  if (wasi) {
    // An empty environment: the decoder's behaviour must not depend on the host's variables.
    wasi.environ_sizes_get = (countPointer, sizePointer) => {
      const words = new Uint32Array(memoryOf().buffer);
      words[(countPointer >>> 0) / 4] = 0;
      words[(sizePointer >>> 0) / 4] = 0;
      return 0;
    };
    wasi.environ_get = () => 0;
  }
  let bytes = null;
  env.emscripten_memcpy_big = (dest, src, count) => {
    const buffer = memoryOf().buffer;
    if (!bytes || bytes.buffer !== buffer) bytes = new Uint8Array(buffer);
    bytes.copyWithin(dest >>> 0, src >>> 0, (src >>> 0) + (count >>> 0));
  };
  env.emscripten_resize_heap = (requested) => growHeap(memoryOf(), requested >>> 0);
}

function checkImports(wasmModule) {
  for (const entry of WebAssembly.Module.imports(wasmModule)) {
    if (!EXPECTED_IMPORTS.includes(`${entry.module}.${entry.name}`)) {
      throw new Error(`rigstream: unexpected WebAssembly import ${entry.module}.${entry.name}`);
    }
  }
}

/**
 * Compiles (once per URL) and instantiates the module.
 * options: { simd?: boolean, wasmUrl?: string|URL, wasmBinary?: BufferSource, wasmModule?: WebAssembly.Module }
 * Resolves to { exports, memory, variant }.
 */
export async function instantiate(options = {}) {
  const variant = chooseVariant(options.simd);
  const [glue, wasmModule] = await Promise.all([importGlue(variant), compileVariant(variant, options)]);
  checkImports(wasmModule);
  let memory = null;
  let wasmExports = null;
  let failInstantiation;
  const failed = new Promise((_, reject) => { failInstantiation = reject; });
  const moduleArgs = {
    print() {},
    printErr() {},
    instantiateWasm(imports, receiveInstance) {
      installHeapImports(imports, () => memory);
      WebAssembly.instantiate(wasmModule, imports).then((instance) => {
        wasmExports = instance.exports;
        memory = wasmExports.memory;
        receiveInstance(instance, wasmModule);
      }, failInstantiation);
      return {};
    },
  };
  // The glue resolves once the runtime is initialised (static constructors have run).
  await Promise.race([glue.default(moduleArgs), failed]);
  return { exports: wasmExports, memory, variant };
}
