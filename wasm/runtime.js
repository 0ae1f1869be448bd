// The WebAssembly runtime of the package: variant choice, instantiation of a compiled module with
// the package's own imports, and the diagnostics for a .wasm that could not be loaded.
//
// No Emscripten glue is loaded: the module needs five imports (EXPECTED_IMPORTS) and one call to
// its static constructors, which is all this file does. So nothing here fetches, evals or
// depends on a bundler, and the same code runs in pages, workers and Node.js. How the bytes are
// found is the business of the entry points (load-url.js, load-node.js, load-inline.js).
//
// Why the heap imports are ours: Segment#free() detaches every outstanding view by calling
// memory.grow(0) (see "View lifetime" in docs/npm.md), so these imports always read
// memory.buffer afresh instead of caching a view of it.

import { MAX_HEAP_BYTES } from './constants.js';

// (module (func (result v128) i32.const 0 i8x16.splat)) — valid only where WASM SIMD is.
const SIMD_PROBE = new Uint8Array([
  0x00, 0x61, 0x73, 0x6d, 0x01, 0x00, 0x00, 0x00,  // magic, version 1
  0x01, 0x05, 0x01, 0x60, 0x00, 0x01, 0x7b,        // type section: () -> v128
  0x03, 0x02, 0x01, 0x00,                          // function section: one function of type 0
  0x0a, 0x08, 0x01, 0x06, 0x00,                    // code section: one body, no locals
  0x41, 0x00, 0xfd, 0x0f, 0x0b,                    // i32.const 0; i8x16.splat; end
]);
const WASM_MAGIC = [0x00, 0x61, 0x73, 0x6d];
const PAGE_BYTES = 65536;


/** True when this engine validates WASM SIMD (the probe module above). */
export function simdSupported() {
  try {
    return WebAssembly.validate(SIMD_PROBE);
  } catch {
    return false;
  }
}

/** 'simd' or 'scalar' for the `simd` option (undefined: the best this engine runs). */
export function chooseVariant(simd) {
  if (simd === undefined || simd === null) return simdSupported() ? 'simd' : 'scalar';
  if (simd && !simdSupported()) throw new Error('rigstream: WASM SIMD was requested (simd: true) but this engine lacks it; omit the option to use the scalar module');
  return simd ? 'simd' : 'scalar';
}

/** Does `bytes` start like a WebAssembly binary? */
export function looksLikeWasm(bytes) {
  return bytes.length >= 4 && WASM_MAGIC.every((b, i) => bytes[i] === b);
}

function hexPrefix(bytes) {
  return Array.from(bytes.subarray(0, 8), (b) => b.toString(16).padStart(2, '0')).join(' ');
}

function textPrefix(bytes) {
  const text = new TextDecoder('utf-8', { fatal: false }).decode(bytes.subarray(0, 40));
  return text.replace(/[^\x20-\x7e]/g, '.');
}

/**
 * The Error for a .wasm that could not be used: which URL, what came back, and what to do.
 * `status`/`contentType` are those of the HTTP response (omit for files); `bytes` what arrived.
 */
export function wasmLoadError(url, { status, contentType, bytes, cause } = {}) {
  const what = [];
  if (status !== undefined) what.push(`HTTP ${status}`);
  if (contentType) what.push(`content-type ${contentType}`);
  if (bytes) what.push(bytes.length ? `${bytes.length} bytes starting ${hexPrefix(bytes)} ("${textPrefix(bytes)}")` : 'an empty body');
  if (cause) what.push(String(cause.message || cause));
  const html = bytes && /^\s*</.test(textPrefix(bytes));
  const hint = html
    ? 'the server answered with a page instead of the file (a dev server or SPA fallback that does not know the asset)'
    : 'the file is missing or not served as it was built';
  const error = new Error(
    `rigstream: cannot load the WebAssembly decoder from ${url}: got ${what.join(', ') || 'nothing'}. ` +
    `Likely ${hint}. Fix: serve dist/rigstream-*.wasm of the package at that URL, pass ` +
    "{ wasmUrl } (e.g. import wasmUrl from 'rigstream/dist/rigstream-simd.wasm?url'), pass " +
    "{ wasmBinary }, or import 'rigstream/inline', which embeds the module and needs no file.");
  error.name = 'RigWasmLoadError';
  error.code = 'WASM_LOAD';
  error.url = String(url);
  return error;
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

// The module's imports; `memoryOf()` returns its memory once it exists.
function moduleImports(memoryOf) {
  let bytes = null;
  return {
    env: {
      abort() { throw new Error('rigstream: the WebAssembly module aborted'); },
      emscripten_memcpy_big(dest, src, count) {
        const buffer = memoryOf().buffer;
        if (!bytes || bytes.buffer !== buffer) bytes = new Uint8Array(buffer);
        bytes.copyWithin(dest >>> 0, src >>> 0, (src >>> 0) + (count >>> 0));
      },
      emscripten_resize_heap: (requested) => growHeap(memoryOf(), requested >>> 0),
    },
    wasi_snapshot_preview1: {
      // An empty environment: the decoder's behaviour must not depend on the host's variables.
      environ_sizes_get(countPointer, sizePointer) {
        const words = new Uint32Array(memoryOf().buffer);
        words[(countPointer >>> 0) / 4] = 0;
        words[(sizePointer >>> 0) / 4] = 0;
        return 0;
      },
      environ_get: () => 0,
    },
  };
}

/** The only imports the module may have ("module.name"): the ones moduleImports provides.
 *  tests/node checks the built modules against this list. */
export const EXPECTED_IMPORTS = Object.freeze(Object.entries(moduleImports(() => null))
  .flatMap(([module, names]) => Object.keys(names).map((name) => `${module}.${name}`)));

function checkImports(wasmModule) {
  for (const entry of WebAssembly.Module.imports(wasmModule)) {
    if (!EXPECTED_IMPORTS.includes(`${entry.module}.${entry.name}`)) {
      throw new Error(`rigstream: unexpected WebAssembly import ${entry.module}.${entry.name} (a module of another build?)`);
    }
  }
}

/**
 * Instantiates a compiled module and runs its static constructors.
 * Resolves to { exports, memory, module }.
 */
export async function instantiate(wasmModule) {
  if (!(wasmModule instanceof WebAssembly.Module)) throw new TypeError('rigstream: instantiate() needs a WebAssembly.Module');
  checkImports(wasmModule);
  let memory = null;
  const instance = await WebAssembly.instantiate(wasmModule, moduleImports(() => memory));
  const exports = instance.exports;
  memory = exports.memory;
  if (typeof exports.__wasm_call_ctors === 'function') exports.__wasm_call_ctors();
  return { exports, memory, module: wasmModule };
}

/** Compiles bytes with a clear error when they are not a module. */
export async function compileBytes(bytes, source) {
  const view = bytes instanceof Uint8Array ? bytes : ArrayBuffer.isView(bytes)
    ? new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength) : new Uint8Array(bytes);
  if (!looksLikeWasm(view)) throw wasmLoadError(source, { bytes: view });
  return WebAssembly.compile(view);
}
