// Conditional and range requests (RFC 9110 sections 13 and 14) for the server's responses:
// If-None-Match with weak comparison, lists and `*`; If-Modified-Since when there is no
// If-None-Match; one byte range per request (a list of ranges is answered with the whole
// representation, which the RFC allows); If-Range with a strong ETag or the exact Last-Modified date.

const MAX_CONDITION_CHARS = 8192;   // node caps the whole header block; this bounds our own parsing

/** The opaque tags of an If-None-Match / If-Range value ('*' for the wildcard), weak ones marked;
 *  null when the value is not a valid entity-tag list (the condition is then ignored). */
export function parseEntityTags(value) {
  if (typeof value !== 'string' || value.length > MAX_CONDITION_CHARS) return null;
  const text = value.trim();
  if (text === '*') return '*';
  const tags = [];
  const re = /\s*(W\/)?("[\x21\x23-\x7e\x80-\xff]*")\s*(,|$)/gy;
  let match;
  while (re.lastIndex < text.length && (match = re.exec(text))) {
    tags.push({ weak: Boolean(match[1]), opaque: match[2] });
    if (!match[3]) break;
  }
  return re.lastIndex === text.length && tags.length ? tags : null;
}

/** Does If-None-Match `value` match `etag` (weak comparison: W/ ignored on both sides)? */
export function noneMatchHits(value, etag) {
  const tags = parseEntityTags(value);
  if (tags === '*') return true;
  if (!tags || !etag) return false;
  const opaque = etag.replace(/^W\//, '');
  return tags.some((t) => t.opaque === opaque);
}

/** Should the request get 304 Not Modified? If-None-Match decides when present, else
 *  If-Modified-Since against `lastModified` (a Date; HTTP dates have whole seconds). */
export function notModified(headers, etag, lastModified) {
  if (headers['if-none-match'] !== undefined) return noneMatchHits(headers['if-none-match'], etag);
  const since = httpDate(headers['if-modified-since']);
  return since !== null && lastModified instanceof Date && Math.floor(lastModified.getTime() / 1000) * 1000 <= since;
}

function httpDate(value) {
  if (typeof value !== 'string' || value.length > 64) return null;
  const ms = Date.parse(value);
  return Number.isFinite(ms) ? ms : null;
}

/**
 * The byte range a GET asks for, for a representation of `size` bytes:
 * null (no Range, not `bytes`, malformed, several ranges, or If-Range failed: send everything),
 * 'unsatisfiable' (416), or {start, end} (inclusive, within the file).
 */
export function requestedRange(headers, size, etag, lastModified) {
  const value = headers.range;
  if (typeof value !== 'string' || value.length > 256) return null;
  if (headers['if-range'] !== undefined && !ifRangeHolds(headers['if-range'], etag, lastModified)) return null;
  const match = /^bytes=\s*(\d*)-(\d*)\s*$/.exec(value);
  if (!match || (match[1] === '' && match[2] === '')) return null;
  if (match[1] === '') {                      // suffix: the last N bytes
    const length = Number(match[2]);
    if (length === 0 || size === 0) return 'unsatisfiable';
    return { start: Math.max(0, size - length), end: size - 1 };
  }
  const start = Number(match[1]);
  const last = match[2] === '' ? Infinity : Number(match[2]);
  if (last < start) return null;              // invalid range-spec: ignored, as RFC 9110 says
  if (start >= size) return 'unsatisfiable';
  return { start, end: Math.min(last, size - 1) };
}

// If-Range: a strong ETag must equal ours exactly; a date must equal Last-Modified.
function ifRangeHolds(value, etag, lastModified) {
  const text = typeof value === 'string' ? value.trim() : '';
  if (text.startsWith('"') || text.startsWith('W/')) return !text.startsWith('W/') && text === etag;
  const date = httpDate(text);
  return date !== null && lastModified instanceof Date && Math.floor(lastModified.getTime() / 1000) * 1000 === date;
}
