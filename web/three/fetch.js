// Fetching segments and manifests with a size cap, progress, and errors that say what failed.
// No three.js here: the player's loader and timeline and the 2D dashboard all fetch through it.
import { DEFAULT_LIMITS } from 'rigstream';

/** Error of a segment that could not be loaded or decoded: `code` is the decoder's error code
 *  name (e.g. "ZFP_TRUNCATED") or "HTTP_<status>" / "NETWORK" / "WORKER", `path` the JSON path
 *  inside the segment ('' when none), `url` the segment. `message` already names the path. */
export class RigLoadError extends Error {
  constructor({ message, code, path = '', url = '' }) {
    super(message);
    this.name = 'RigLoadError';
    this.code = code;
    this.path = path;
    this.url = url;
  }
}

// A ProgressEvent like three's FileLoader gives, where the platform has the class (pages,
// workers); a plain object with the same fields elsewhere (Node.js).
function progressEvent(loaded, total) {
  const init = { loaded, total, lengthComputable: total > 0 };
  return typeof ProgressEvent === 'function' ? new ProgressEvent('progress', init) : init;
}

/** Fetches `url` into a Uint8Array of at most `maxBytes`, streaming (with onProgress(ProgressEvent) when
 *  given) so that a body without Content-Length is cut at the cap.
 *  Failures are RigLoadError with code NETWORK, HTTP_<status> or TOO_LARGE and a message prefixed
 *  with `who` (the class doing the fetch). Shared by RigLoader and SegmentTimeline. */
export async function fetchBytes(url, { who, init = {}, maxBytes = DEFAULT_LIMITS.maxInputBytes, onProgress } = {}) {
  const fail = (message, code) => new RigLoadError({ message: `${who}: ${message}`, code, url });
  let response;
  try {
    response = await fetch(url, init);
  } catch (err) {
    throw fail(`cannot fetch ${url}: ${err.message}`, 'NETWORK');
  }
  // A body that will not be read is cancelled, so that its connection is not held open.
  const discard = () => { if (response.body) response.body.cancel().catch(() => {}); };
  if (!response.ok) {
    discard();
    throw fail(`HTTP ${response.status}${response.statusText ? ` ${response.statusText}` : ''} for ${url}`, `HTTP_${response.status}`);
  }
  const tooLarge = () => fail(`${url}: larger than ${maxBytes} bytes`, 'TOO_LARGE');
  const total = Number(response.headers.get('content-length')) || 0;
  if (total > maxBytes) { discard(); throw tooLarge(); }
  if (!response.body) {                     // no stream to cut short: check once it is all here
    const bytes = new Uint8Array(await response.arrayBuffer());
    if (bytes.length > maxBytes) throw tooLarge();
    return bytes;
  }
  const reader = response.body.getReader();
  const chunks = [];
  let loaded = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    loaded += value.length;
    if (loaded > maxBytes) { reader.cancel().catch(() => {}); throw tooLarge(); }
    chunks.push(value);
    if (onProgress) onProgress(progressEvent(loaded, total));
  }
  const bytes = new Uint8Array(loaded);
  let at = 0;
  for (const c of chunks) { bytes.set(c, at); at += c.length; }
  return bytes;
}
