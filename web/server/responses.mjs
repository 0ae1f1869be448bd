// Response helpers shared by the server's routes: the CORS headers (one owner) and plain-text
// answers. Every error carries CORS too, so a player on another origin sees "HTTP 404" (and can
// retry a segment that is listed but not uploaded yet) instead of an opaque network error, and
// `no-store`, so no cache in front keeps an answer that is only true for a moment.

/** Headers every data, package, event and error response carries. */
export const CORS_HEADERS = Object.freeze({
  'Access-Control-Allow-Origin': '*',
  // readable by cross-origin scripts (the CORS-safelisted ones need no mention)
  'Access-Control-Expose-Headers': 'ETag, Content-Range, Accept-Ranges, Retry-After',
});

/** The answer to a CORS preflight (OPTIONS with Access-Control-Request-Method). */
export const PREFLIGHT_HEADERS = Object.freeze({
  ...CORS_HEADERS,
  'Access-Control-Allow-Methods': 'GET, HEAD, OPTIONS',
  // the conditional and range headers a player or a cache may send; Last-Event-ID for SSE
  'Access-Control-Allow-Headers': 'If-None-Match, If-Modified-Since, If-Range, Range, Cache-Control, Last-Event-ID',
  'Access-Control-Max-Age': '86400',
});

/** The methods every URL answers. */
export const ALLOWED_METHODS = 'GET, HEAD, OPTIONS';

export const TEXT = 'text/plain; charset=utf-8';

/** A plain-text answer; `extra` adds headers (Retry-After, Allow, Content-Range). */
export function sendText(res, status, text, extra = {}) {
  const headers = { 'Content-Type': TEXT, 'Content-Length': Buffer.byteLength(text), 'X-Content-Type-Options': 'nosniff', ...CORS_HEADERS };
  if (status >= 400) headers['Cache-Control'] = 'no-store';
  res.writeHead(status, { ...headers, ...extra });
  res.end(res.req?.method === 'HEAD' ? undefined : text);
}

export function notFound(res) {
  sendText(res, 404, 'not found\n');
}
