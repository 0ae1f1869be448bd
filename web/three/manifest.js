// Manifest parsing (docs/manifest.md): {"version":1,"type":"recorded"|"live","fps":30,
// "segments":[{"uri","startFrame","endFrame"}],"endList":bool,"targetLatency"?,"push"?,"stream"?}.
// Manifests come from the network: every field is checked, errors name the JSON path.

export const MAX_MANIFEST_SEGMENTS = 100000;
const MAX_FRAME = 2 ** 31 - 1;
const MAX_STREAM_ID = 256;

/** Error of a manifest that cannot be used; `path` names the offending field. */
export class ManifestError extends Error {
  constructor(path, message) {
    super(`${path}: ${message}`);
    this.name = 'ManifestError';
    this.code = 'BAD_MANIFEST';
    this.path = path;
  }
}

/** Does this parsed JSON look like a manifest rather than a segment? */
export function looksLikeManifest(json) {
  return json !== null && typeof json === 'object' && Array.isArray(json.segments) && !('rigs' in json);
}

function isFrame(v) {
  return Number.isInteger(v) && Math.abs(v) <= MAX_FRAME;
}

/**
 * Validates a parsed manifest and resolves segment uris against `baseUrl`. Returns
 * {type, live, fps, endList, targetLatency, push, stream, segments:[{url,startFrame,endFrame}]} with
 * segments sorted by startFrame. Throws ManifestError for a manifest that cannot be used at all;
 * individual bad segment entries are skipped and reported in `problems` (path + message).
 */
export function parseManifest(json, baseUrl) {
  if (json === null || typeof json !== 'object' || Array.isArray(json)) throw new ManifestError('$', 'manifest must be a JSON object');
  if (json.version !== 1) throw new ManifestError('version', `unsupported manifest version ${JSON.stringify(json.version)} (expected 1)`);
  const type = json.type === undefined ? 'recorded' : json.type;
  if (type !== 'recorded' && type !== 'live') throw new ManifestError('type', 'must be "recorded" or "live"');
  if (!Array.isArray(json.segments)) throw new ManifestError('segments', 'must be an array');
  if (json.segments.length > MAX_MANIFEST_SEGMENTS) throw new ManifestError('segments', `more than ${MAX_MANIFEST_SEGMENTS} entries`);
  let fps = null;
  if (json.fps !== undefined) {
    if (typeof json.fps !== 'number' || !(json.fps > 0 && json.fps <= 1000)) throw new ManifestError('fps', 'must be a number in (0, 1000]');
    fps = json.fps;
  }
  const endList = json.endList === undefined ? type === 'recorded' : json.endList === true;
  let targetLatency = null;
  if (typeof json.targetLatency === 'number' && json.targetLatency > 0 && json.targetLatency < 600) targetLatency = json.targetLatency;
  let push = null;
  if (typeof json.push === 'string' && json.push.length < 2048) push = safeUrl(json.push, baseUrl);
  // A live stream's identity: a new value means the stream restarted (docs/manifest.md).
  let stream = null;
  if (typeof json.stream === 'string' && json.stream.length > 0 && json.stream.length <= MAX_STREAM_ID) stream = json.stream;
  const problems = [];
  if (json.stream !== undefined && stream === null) problems.push({ path: 'stream', message: `must be a non-empty string of at most ${MAX_STREAM_ID} characters` });
  const segments = [];
  json.segments.forEach((s, i) => {
    const path = `segments[${i}]`;
    if (s === null || typeof s !== 'object') { problems.push({ path, message: 'must be an object' }); return; }
    if (typeof s.uri !== 'string' || s.uri.length === 0 || s.uri.length > 2048) { problems.push({ path: `${path}.uri`, message: 'must be a non-empty string' }); return; }
    if (!isFrame(s.startFrame)) { problems.push({ path: `${path}.startFrame`, message: 'must be an integer frame' }); return; }
    if (!isFrame(s.endFrame) || s.endFrame < s.startFrame) { problems.push({ path: `${path}.endFrame`, message: 'must be an integer frame >= startFrame' }); return; }
    const url = safeUrl(s.uri, baseUrl);
    if (!url) { problems.push({ path: `${path}.uri`, message: 'is not a valid URL' }); return; }
    segments.push({ url, startFrame: s.startFrame, endFrame: s.endFrame });
  });
  segments.sort((a, b) => a.startFrame - b.startFrame || a.endFrame - b.endFrame);
  return { type, live: type === 'live' && !endList, fps, endList, targetLatency, push, stream, segments, problems };
}

function safeUrl(uri, base) {
  try {
    const u = new URL(uri, base);
    return u.protocol === 'http:' || u.protocol === 'https:' || u.protocol === 'file:' ? u.href : null;
  } catch {
    return null;
  }
}

/** The largest endFrame of a manifest's segments, or null for none (a loop: 100 000 arguments
 *  would overflow a spread). */
export function newestFrame(segments) {
  let newest = null;
  for (const s of segments) if (newest === null || s.endFrame > newest) newest = s.endFrame;
  return newest;
}

/** The parsed JSON of `bytes` when they are a manifest, else null (a segment, or not JSON): a
 *  manifest is small JSON with a "segments" array and no "rigs", so only candidates are parsed. */
export function sniffManifest(bytes) {
  if (bytes.length > 16 * 1024 * 1024) return null;
  const text = new TextDecoder().decode(bytes);
  if (!text.includes('"segments"')) return null;
  let json;
  try { json = JSON.parse(text); } catch { return null; }
  return looksLikeManifest(json) ? json : null;
}

/**
 * Why the parsed manifest `m` is a new stream rather than the next state of the one a client
 * follows (docs/manifest.md, "Restarts"), or null when it is not. `known`: {streamId (or null),
 * endFrame (newest frame listed so far, or null), rangeOf(url) -> {startFrame, endFrame} | null}.
 * A sliding window drops old entries but never moves its newest frame back.
 */
export function restartReason(known, m) {
  if (m.stream !== null && known.streamId !== null && m.stream !== known.streamId) return `stream changed from ${known.streamId} to ${m.stream}`;
  const newest = newestFrame(m.segments);
  if (newest !== null && known.endFrame !== null && newest < known.endFrame) return `newest frame moved back from ${known.endFrame} to ${newest}`;
  for (const s of m.segments) {
    const range = known.rangeOf(s.url);
    if (range && (range.startFrame !== s.startFrame || range.endFrame !== s.endFrame)) {
      return `${s.url} now covers frames ${s.startFrame}-${s.endFrame} instead of ${range.startFrame}-${range.endFrame}`;
    }
  }
  return null;
}
