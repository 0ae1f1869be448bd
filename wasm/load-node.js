// The .wasm under Node.js: read from the package folder (file: URLs), fetched otherwise.
import { readFile } from 'node:fs/promises';
import { fileURLToPath } from 'node:url';
import { moduleLoader } from './load.js';
import { wasmLoadError } from './runtime.js';
import { fetchWasm, defaultSource } from './load-url.js';

async function readUrl(url) {
  if (url.protocol !== 'file:') return fetchWasm(url);
  try {
    return await readFile(fileURLToPath(url));
  } catch (cause) {
    throw wasmLoadError(url.href, { cause });
  }
}

export const loadModule = moduleLoader({ defaultSource, readUrl });
