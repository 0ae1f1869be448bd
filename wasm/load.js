// Finding the compiled WebAssembly module for an entry point: the options every entry accepts
// (wasmModule, wasmBinary, wasmUrl), then the entry's own default (a file next to the package's
// JS, or the module embedded in inline.js). Compiled modules are cached per URL, so decoders and
// worker pools created one after another compile once.
import { chooseVariant, compileBytes } from './runtime.js';

/**
 * @param defaultSource(variant) -> URL of the entry's .wasm, or a function returning its bytes
 * @param readUrl(url) -> Promise<bytes>, throwing wasmLoadError with what came back
 * @returns loadModule(options) -> Promise<{ module, variant }>
 */
export function moduleLoader({ defaultSource, readUrl }) {
  const compiled = new Map();  // URL or 'embedded:variant' -> Promise<WebAssembly.Module>
  const cached = (key, compile) => {
    let promise = compiled.get(key);
    if (!promise) {
      promise = compile();
      compiled.set(key, promise);
      promise.catch(() => compiled.delete(key));  // a failed load may be retried
    }
    return promise;
  };
  return async function loadModule(options = {}) {
    const variant = chooseVariant(options.simd);
    if (options.wasmModule) {
      if (!(options.wasmModule instanceof WebAssembly.Module)) throw new TypeError('rigstream: options.wasmModule must be a WebAssembly.Module');
      return { module: options.wasmModule, variant };
    }
    if (options.wasmBinary) return { module: await compileBytes(options.wasmBinary, 'options.wasmBinary'), variant };
    const source = options.wasmUrl ? resolveUrl(options.wasmUrl) : defaultSource(variant);
    if (typeof source === 'function') {
      return { module: await cached(`embedded:${variant}`, () => compileBytes(source(), `the ${variant} module embedded in rigstream/inline`)), variant };
    }
    return { module: await cached(source.href, async () => compileBytes(await readUrl(source), source.href)), variant };
  };
}

// A relative wasmUrl is relative to the page (or worker script), as URLs in HTML are.
function resolveUrl(url) {
  const base = typeof location !== 'undefined' && location.href ? location.href : undefined;
  try {
    return new URL(url, base);
  } catch {
    throw new TypeError(`rigstream: options.wasmUrl ${JSON.stringify(String(url))} is not a URL (relative URLs need a page to resolve against)`);
  }
}
