// The rigstream development server: plain node:http, no dependencies. Serves only the folders the
// viewer needs (web/, dist/, node_modules/three/, examples/data/), with correct MIME types
// (application/wasm), ETags and conditional requests, single byte ranges, cache headers (immutable
// live segments, a one-second live manifest, revalidated recordings; docs/manifest.md), CORS for
// data, the package and every error, CORS preflight, a strict CSP on the viewer page, bare module
// specifiers ("three", "rigstream") rewritten to URLs so no inline import map is needed, and a
// Server-Sent Events channel that announces changes of live manifests. Folder URLs (ending in /)
// answer the folder's manifest, or one made by `rigstream manifest` when it has none; a producer's
// folder given with --dir is served at /dir/ with the manifest its watcher writes (folder.mjs).
import http from 'node:http';
import fs from 'node:fs';
import fsp from 'node:fs/promises';
import path from 'node:path';
import crypto from 'node:crypto';
import { pipeline } from 'node:stream';
import { FolderManifests, ManifestListing } from './folder.mjs';
import { hasDotSegment, isManifestName, realInside } from './paths.mjs';
import { notModified, requestedRange } from './conditional.mjs';
import { EventHub } from './events.mjs';
import { ALLOWED_METHODS, CORS_HEADERS, PREFLIGHT_HEADERS, notFound, sendText } from './responses.mjs';

export { isManifestName };

/** The CSP of the viewer page: modules from this origin only, WASM compilation allowed, no eval. */
export const VIEWER_CSP = "script-src 'self' 'wasm-unsafe-eval'";

const MIME = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8', '.json': 'application/json; charset=utf-8',
  '.wasm': 'application/wasm', '.css': 'text/css; charset=utf-8', '.png': 'image/png',
  '.svg': 'image/svg+xml', '.map': 'application/json; charset=utf-8', '.ts': 'text/plain; charset=utf-8',
  '.txt': 'text/plain; charset=utf-8', '.md': 'text/markdown; charset=utf-8', '.bvh': 'text/plain; charset=utf-8',
  '.ico': 'image/x-icon',
};
const MAX_REWRITE_BYTES = 8 * 1024 * 1024;
const FOLDER_READY_WAIT_MS = 15000;  // a request waits this long for the watcher's first manifest
// A live manifest changes every segment: caches may answer it for this long (seconds) before
// revalidating, so an edge cache asks the origin about once a second whatever the audience.
export const LIVE_MANIFEST_MAX_AGE = 1;

/**
 * @param options {root: repository root (required), dataDir: folder served at /examples/data/
 *   (default root/examples/data), csp: CSP header of HTML pages (default VIEWER_CSP),
 *   log: function(line) or null,
 *   cli: the rigstream CLI; with it, a folder URL without manifest.json answers a manifest made
 *     by `rigstream manifest` (without it: 404), folderTimeoutMs (default 20000) and
 *     maxFolderSegments (default MAX_MANIFEST_SEGMENTS) bound that,
 *   folder: {dir, urlPath = '/dir/', label, ready(timeoutMs): Promise<boolean>} a producer's
 *     folder whose DIR/manifest.json a watcher writes (LiveFolder): served at urlPath, only the
 *     files its manifest lists, once ready() (the watcher's first manifest) resolves true},
 *   trustProxy: addresses of reverse proxies (e.g. ['127.0.0.1'] for tools/nginx-cache.sh) whose
 *     X-Real-IP header names the client, for the per-client cap of event streams (default none),
 *   maxEventStreams (default 200), maxEventStreamsPerClient (default 8),
 *   headersTimeoutMs: time a client has to send its request headers (default 20000; slowloris)}
 * @returns an http.Server (not listening yet) with `.close()` also ending SSE streams, and
 *   `.events` (its EventHub).
 */
export function createRigServer(options) {
  const root = path.resolve(options.root);
  const mounts = [
    { prefix: '/web/', dir: path.join(root, 'web'), kind: 'app' },
    { prefix: '/dist/', dir: path.join(root, 'dist'), kind: 'package' },
    { prefix: '/node_modules/three/', dir: path.join(root, 'node_modules', 'three'), kind: 'app' },
    { prefix: '/node_modules/uplot/', dir: path.join(root, 'node_modules', 'uplot'), kind: 'app' },  // the dashboard's charts
    { prefix: '/examples/data/', dir: path.resolve(options.dataDir ?? path.join(root, 'examples', 'data')), kind: 'data' },
  ];
  const folder = options.folder ? { urlPath: '/dir/', ready: async () => true, ...options.folder } : null;
  if (folder) {
    if (!/^\/[a-z0-9_-]+\/$/.test(folder.urlPath) || mounts.some((m) => m.prefix.startsWith(folder.urlPath))) throw new TypeError(`folder.urlPath ${folder.urlPath}: must be a free /name/`);
    mounts.push({ prefix: folder.urlPath, dir: path.resolve(folder.dir), kind: 'folder' });
    folder.listing = new ManifestListing(path.join(path.resolve(folder.dir), 'manifest.json'), `${folder.urlPath}manifest.json`);
  }
  const csp = options.csp ?? VIEWER_CSP;
  const log = options.log ?? null;
  const specifiers = bareSpecifierMap(root);
  const events = new EventHub(mounts, { maxStreams: options.maxEventStreams, maxStreamsPerClient: options.maxEventStreamsPerClient });
  const trustedProxies = new Set(options.trustProxy ?? []);
  const folderManifests = options.cli ? new FolderManifests({ cli: options.cli, timeoutMs: options.folderTimeoutMs,
    maxSegments: options.maxFolderSegments, log }) : null;

  // Slowloris: a client trickling its headers is cut off after headersTimeoutMs (node checks
  // every connectionsCheckingInterval, 30 s by default: too coarse for that).
  const headersTimeout = options.headersTimeoutMs ?? 20000;
  const timeouts = { headersTimeout, requestTimeout: Math.max(headersTimeout, 60000), connectionsCheckingInterval: Math.min(1000, headersTimeout) };
  const server = http.createServer(timeouts, (req, res) => {
    handle(req, res).catch((err) => {
      if (log) log(`error ${req.url}: ${err.stack || err}`);
      if (!res.headersSent) sendText(res, 500, 'internal error\n');
      else res.destroy();
    });
  });

  async function handle(req, res) {
    if (req.method !== 'GET' && req.method !== 'HEAD' && req.method !== 'OPTIONS') {
      return sendText(res, 405, 'method not allowed\n', { Allow: ALLOWED_METHODS });
    }
    let url;
    try { url = new URL(req.url, 'http://localhost'); } catch { return sendText(res, 400, 'bad request\n'); }
    let pathname;
    try { pathname = decodeURIComponent(url.pathname); } catch { return sendText(res, 400, 'bad request\n'); }
    if (pathname.includes('\0') || pathname.includes('\\')) return sendText(res, 400, 'bad request\n');
    if (log) log(`${req.method} ${req.url}`);
    if (req.method === 'OPTIONS') return answerOptions(res, pathname);
    if (pathname === '/' && folder && !url.searchParams.has('src')) return redirect(res, `/?${withSrc(url.searchParams, `${folder.urlPath}manifest.json`)}`);
    if (pathname === '/' || pathname === '/index.html') return serveFile(req, res, path.join(root, 'web', 'viewer', 'index.html'), mounts[0], '/');
    if (pathname === '/live') return redirect(res, '/?src=/examples/data/live/manifest.json');
    if (pathname === '/dashboard' || pathname === '/dashboard/') return serveFile(req, res, path.join(root, 'web', 'dashboard', 'index.html'), mounts[0], '/dashboard');
    if (pathname === '/events') return events.open(req, res, url.searchParams.get('path'), clientAddress(req));
    if (pathname === '/sources.json') return sendJson(res, await listSources(mounts.find((m) => m.kind === 'data').dir, folder));
    const normal = path.posix.normalize(pathname);
    const mount = mounts.find((m) => normal.startsWith(m.prefix));
    if (!mount || hasDotSegment(normal)) return notFound(res);
    if (mount.kind === 'folder') return serveProducerFolder(req, res, mount, normal);
    if (normal.endsWith('/') && mount.kind === 'data') return serveFolderUrl(req, res, mount, normal);
    const file = path.join(mount.dir, ...normal.slice(mount.prefix.length).split('/'));
    return serveFile(req, res, file, mount, normal);
  }

  // OPTIONS: a CORS preflight is allowed where responses carry CORS (data, package, events).
  function answerOptions(res, pathname) {
    const normal = path.posix.normalize(pathname);
    const mount = mounts.find((m) => normal.startsWith(m.prefix));
    const cors = pathname === '/events' || pathname === '/sources.json' || (mount && mount.kind !== 'app');
    res.writeHead(204, { Allow: ALLOWED_METHODS, ...(cors ? PREFLIGHT_HEADERS : {}), 'Content-Length': 0 });
    res.end();
  }

  // The address event streams are counted under: the peer, or what a trusted proxy says it is.
  function clientAddress(req) {
    const peer = req.socket.remoteAddress ?? '';
    const forwarded = req.headers['x-real-ip'];
    return trustedProxies.has(peer) && typeof forwarded === 'string' && forwarded.length <= 64 ? forwarded : peer;
  }

  // A folder URL under the data root: its manifest.json, else a manifest made from its files.
  async function serveFolderUrl(req, res, mount, normal) {
    const dir = await realInside(path.join(mount.dir, ...normal.slice(mount.prefix.length).split('/')), mount.dir);
    if (!dir || !(await fsp.stat(dir)).isDirectory()) return notFound(res);
    const manifestFile = path.join(dir, 'manifest.json');
    if (await realInside(manifestFile, mount.dir)) return serveFile(req, res, manifestFile, mount, `${normal}manifest.json`);
    if (!folderManifests) return notFound(res);
    const result = await folderManifests.get(dir, await fsp.realpath(mount.dir));
    if (result.status !== 200) {
      if (log) log(`folder ${normal}: ${result.status} ${result.message}`);
      return sendText(res, result.status, `${normal}: ${result.message}\n`);
    }
    return sendBody(req, res, result.body, { 'Content-Type': MIME['.json'], 'Cache-Control': 'no-cache', ...CORS_HEADERS });
  }

  // The --dir folder: nothing before the watcher's manifest is there, then only what it lists
  // (complete files), so a file still being written is never served.
  async function serveProducerFolder(req, res, mount, normal) {
    if (!(await folder.ready(FOLDER_READY_WAIT_MS))) {
      return sendText(res, 503, `${folder.urlPath}: the folder's manifest is not written yet (rigstream manifest --watch: see the server's messages)\n`, { 'Retry-After': '1' });
    }
    const manifestFile = path.join(mount.dir, 'manifest.json');
    if (normal === mount.prefix || normal === `${mount.prefix}manifest.json`) return serveFile(req, res, manifestFile, mount, `${mount.prefix}manifest.json`);
    const listing = await folder.listing.current();
    if (!listing || !listing.paths.has(normal)) return notFound(res);
    return serveFile(req, res, path.join(mount.dir, ...normal.slice(mount.prefix.length).split('/')), mount, normal);
  }

  async function serveFile(req, res, file, mount, urlPath) {
    const real = await realInside(file, mount.dir);
    if (!real) return notFound(res);
    const stat = await fsp.stat(real);
    if (!stat.isFile()) return notFound(res);
    const ext = path.extname(real).toLowerCase();
    const headers = { 'Content-Type': MIME[ext] ?? 'application/octet-stream', 'X-Content-Type-Options': 'nosniff',
      'Last-Modified': stat.mtime.toUTCString() };
    if (ext === '.html') headers['Content-Security-Policy'] = csp;
    if (mount.kind !== 'app') Object.assign(headers, CORS_HEADERS);
    const manifest = (mount.kind === 'data' || mount.kind === 'folder') && isManifestName(real);
    if (manifest) {
      const { body, live } = await manifestBody(real, urlPath);
      return sendBody(req, res, body, { ...headers, 'Cache-Control': manifestCacheControl(live) });
    }
    headers['Cache-Control'] = cacheControl(mount, urlPath);
    if ((ext === '.js' || ext === '.mjs') && mount.kind !== 'data' && stat.size <= MAX_REWRITE_BYTES) {
      return sendBody(req, res, Buffer.from(rewriteBareImports(await fsp.readFile(real, 'utf8'), specifiers)), headers);
    }
    headers.ETag = `"${stat.size.toString(36)}-${Math.floor(stat.mtimeMs).toString(36)}"`;
    return sendFileBytes(req, res, real, stat, headers);
  }

  // A file as it is on disk, whole or one byte range of it. The read stream is destroyed when
  // the client goes away (pipeline), so an aborted download never keeps its file open.
  function sendFileBytes(req, res, real, stat, headers) {
    if (notModified(req.headers, headers.ETag, stat.mtime)) return sendNotModified(res, headers);
    headers['Accept-Ranges'] = 'bytes';
    const range = req.method === 'GET' ? requestedRange(req.headers, stat.size, headers.ETag, stat.mtime) : null;
    if (range === 'unsatisfiable') return sendText(res, 416, 'range not satisfiable\n', { 'Content-Range': `bytes */${stat.size}` });
    const { start, end } = range ?? { start: 0, end: stat.size - 1 };
    if (range) headers['Content-Range'] = `bytes ${start}-${end}/${stat.size}`;
    headers['Content-Length'] = Math.max(0, end - start + 1);
    res.writeHead(range ? 206 : 200, headers);
    if (req.method === 'HEAD' || stat.size === 0) return res.end();
    pipeline(fs.createReadStream(real, { start, end }), res, (err) => {
      if (err && log && err.code !== 'ERR_STREAM_PREMATURE_CLOSE') log(`error ${req.url}: ${err.message}`);
    });
    return undefined;
  }

  const close = server.close.bind(server);
  server.close = (cb) => { events.closeAll(); server.closeAllConnections?.(); return close(cb); };
  server.events = events;
  return server;
}

// A body made here (a manifest, rewritten JavaScript): ETag from its bytes, 304 when unchanged.
function sendBody(req, res, body, headers) {
  const etag = `"${crypto.createHash('sha1').update(body).digest('base64url')}"`;
  const all = { 'X-Content-Type-Options': 'nosniff', ...headers, ETag: etag };
  if (notModified(req.headers, etag, null)) return sendNotModified(res, all);
  res.writeHead(200, { ...all, 'Content-Length': body.length });
  res.end(req.method === 'HEAD' ? undefined : body);
  return undefined;
}

// 304 keeps the validators and caching headers of the 200 it stands for, not its body's.
function sendNotModified(res, headers) {
  const kept = { ...headers };
  delete kept['Content-Length'];
  delete kept['Content-Type'];
  res.writeHead(304, kept);
  res.end();
}

function redirect(res, location) {
  res.writeHead(302, { Location: location, 'Content-Length': 0 });
  res.end();
}

// The query with `src` set (the viewer's other parameters kept).
function withSrc(params, src) {
  const query = new URLSearchParams(params);
  query.set('src', src);
  return query.toString();
}

// Why each lifetime: live segments are written once under a unique name (the simulator's run
// folder, docs/manifest.md "Live streams"), so any cache may keep them; recorded examples may be
// regenerated under the same names, so caches keep them briefly and then revalidate (ETag); a
// producer's folder may be rewritten by a new run at any time.
function cacheControl(mount, urlPath) {
  if (mount.kind === 'folder') return 'no-cache';
  if (mount.kind === 'data') {
    if (urlPath.startsWith('/examples/data/live/')) return 'public, max-age=31536000, immutable';
    return 'public, max-age=60, must-revalidate';
  }
  return 'no-cache'; // app and package files: revalidate (ETag) so rebuilds show up at once
}

// A live manifest may be answered from a cache for a second (see LIVE_MANIFEST_MAX_AGE); recorded
// and ended ones are always revalidated, so a regenerated recording shows up at once.
function manifestCacheControl(live) {
  return live ? `public, max-age=${LIVE_MANIFEST_MAX_AGE}` : 'no-cache';
}

// A live manifest gets a `push` URL naming this server's SSE channel (unless it has one).
// Returns {body, live: a live manifest that has not ended}.
async function manifestBody(file, urlPath) {
  const text = await fsp.readFile(file);
  let json;
  try { json = JSON.parse(text); } catch { return { body: text, live: false }; }
  const live = Boolean(json) && typeof json === 'object' && json.type === 'live' && json.endList !== true;
  if (!live || json.push !== undefined) return { body: text, live };
  json.push = `/events?path=${encodeURIComponent(urlPath)}`;
  return { body: Buffer.from(JSON.stringify(json)), live };
}

/** The streams under the data folder, for the viewer's source menu: the --dir folder, the
 *  recorded match, the live game and the converted clips (clips/index.json), each {label, src}
 *  when its manifest exists. */
async function listSources(dataDir, folder) {
  const sources = [];
  if (folder) sources.push({ label: folder.label ?? `folder: ${path.basename(path.resolve(folder.dir))}`, src: `${folder.urlPath}manifest.json` });
  const exists = (rel) => fsp.stat(path.join(dataDir, rel)).then((st) => st.isFile(), () => false);
  if (await exists('recorded/manifest.json')) sources.push({ label: 'recorded match', src: '/examples/data/recorded/manifest.json' });
  if (await exists('live/manifest.json')) sources.push({ label: 'live game', src: '/examples/data/live/manifest.json' });
  try {
    const clips = JSON.parse(await fsp.readFile(path.join(dataDir, 'clips', 'index.json'), 'utf8'));
    for (const c of Array.isArray(clips) ? clips.slice(0, 500) : []) {
      if (!c || typeof c.name !== 'string' || typeof c.manifest !== 'string') continue;
      const rel = path.posix.normalize(`clips/${c.manifest}`);
      if (rel.startsWith('clips/') && !hasDotSegment(rel) && await exists(rel)) {
        sources.push({ label: `clip: ${c.name}`, src: `/examples/data/${rel}` });
      }
    }
  } catch { /* no clips */ }
  return { sources };
}

function sendJson(res, value) {
  const body = JSON.stringify(value);
  res.writeHead(200, { 'Content-Type': 'application/json; charset=utf-8', 'Content-Length': Buffer.byteLength(body),
    'Cache-Control': 'no-cache', 'X-Content-Type-Options': 'nosniff', ...CORS_HEADERS });
  res.end(body);
}

// --- bare module specifiers -> URLs (what an import map would do, but allowed under a CSP
// without inline scripts, and also inside module workers, which never see import maps).

/** Map of bare specifier -> URL path, from three's layout and the package's "exports". */
export function bareSpecifierMap(root) {
  // Defaults for a checkout whose package.json has no "exports" yet; "exports" entries override.
  const map = new Map([['three', '/node_modules/three/build/three.module.js'], ['rigstream/three', '/web/three/index.js'],
    ['rigstream', '/dist/index.js'], ['rigstream/worker', '/dist/worker.js'],
    ['uplot', '/node_modules/uplot/dist/uPlot.esm.js']]);
  let pkg = {};
  try { pkg = JSON.parse(fs.readFileSync(path.join(root, 'package.json'), 'utf8')); } catch { /* no package.json: no rigstream entries */ }
  const exportsField = pkg.exports ?? {};
  const entries = typeof exportsField === 'string' ? { '.': exportsField } : exportsField;
  for (const [key, value] of Object.entries(entries)) {
    const target = pickExport(value);
    if (!target || !target.startsWith('./') || target.includes('..')) continue;
    const spec = key === '.' ? 'rigstream' : `rigstream/${key.replace(/^\.\//, '')}`;
    if (spec === 'rigstream/three') continue;
    map.set(spec, target.slice(1));
  }
  return map;
}

function pickExport(value) {
  if (typeof value === 'string') return value;
  if (!value || typeof value !== 'object') return null;
  for (const cond of ['browser', 'import', 'default']) {
    const hit = pickExport(value[cond]);
    if (hit) return hit;
  }
  return null;
}

const IMPORT_RE = /(\bfrom\s*|\bimport\s*\(\s*|\bimport\s+)(['"])([^'"\n]+)\2/g;

/** Rewrites `from 'three'`, `import('rigstream')`, `from 'three/addons/x.js'` etc. to URL paths;
 *  relative and absolute specifiers stay as they are. */
export function rewriteBareImports(source, map) {
  return source.replace(IMPORT_RE, (whole, lead, quote, spec) => {
    const target = resolveBare(spec, map);
    return target ? `${lead}${quote}${target}${quote}` : whole;
  });
}

function resolveBare(spec, map) {
  if (map.has(spec)) return map.get(spec);
  const addon = /^three\/(?:addons|examples\/jsm)\/(.+)$/.exec(spec);
  if (addon && !addon[1].includes('..')) return `/node_modules/three/examples/jsm/${addon[1]}`;
  return null;
}
