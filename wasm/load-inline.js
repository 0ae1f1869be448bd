// The module embedded in the JavaScript (rigstream/inline): base64 text generated into
// dist/wasm-inline.js by tools/build-wasm.sh, so no bundler, server or CDN has to know about
// .wasm files. A wasmUrl option still fetches.
import { moduleLoader } from './load.js';
import { fetchWasm } from './load-url.js';
import { SIMD_WASM_BASE64, SCALAR_WASM_BASE64 } from './wasm-inline.js';

function decodeBase64(text) {
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

function defaultSource(variant) {
  return () => decodeBase64(variant === 'simd' ? SIMD_WASM_BASE64 : SCALAR_WASM_BASE64);
}

export const loadModule = moduleLoader({ defaultSource, readUrl: fetchWasm });
