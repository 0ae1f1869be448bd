// The .wasm of browsers and bundlers: fetched from next to this file. Each variant's URL is a
// literal `new URL('./file.wasm', import.meta.url)`, the pattern Vite and webpack 5 recognise
// statically (examples/ tests both), so they emit both files and rewrite the URLs with
// no configuration.
import { moduleLoader } from './load.js';
import { wasmLoadError, looksLikeWasm } from './runtime.js';

/** The URL of a variant's .wasm next to this file. */
export function defaultSource(variant) {
  return variant === 'simd'
    ? new URL('./rigstream-simd.wasm', import.meta.url)
    : new URL('./rigstream-scalar.wasm', import.meta.url);
}

/** Fetches a .wasm, reporting the URL, status, content type and first bytes when it fails. */
export async function fetchWasm(url) {
  let response;
  try {
    response = await fetch(url, { credentials: 'same-origin' });
  } catch (cause) {
    throw wasmLoadError(url.href, { cause });
  }
  const contentType = response.headers.get('content-type') || '';
  const bytes = new Uint8Array(await response.arrayBuffer());
  // A dev server's SPA fallback answers 200 with its page: say what came back either way.
  if (!response.ok || !looksLikeWasm(bytes)) throw wasmLoadError(url.href, { status: response.status, contentType, bytes });
  return bytes;
}

export const loadModule = moduleLoader({ defaultSource, readUrl: fetchWasm });
