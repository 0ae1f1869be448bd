// The rigstream development server: plain node:http, no dependencies. Serves only the folders the
// viewer needs (web/, dist/, node_modules/three/, examples/data/), with correct MIME types
// (application/wasm), ETags, cache headers (long for segments, no-cache for manifests, immutable
// for live segments), CORS for data and the package, a strict CSP on the viewer page, bare module
// specifiers ("three", "rigstream") rewritten to URLs so no inline import map is needed, and a
// Server-Sent Events channel that announces changes of live manifests. Folder URLs (ending in /)
// answer the folder's manifest, or one made by `rigstream manifest` when it has none; a producer's
// folder given with --dir is served at /dir/ with the manifest its watcher writes (folder.mjs).
import http from 'node:http';
import fs from 'node:fs';
import fsp from 'node:fs/promises';
import path from 'node:path';
import crypto from 'node:crypto';
import { FolderManifests, ManifestListing } from './folder.mjs';
import { hasDotSegment, isManifestName, realInside } from './paths.mjs';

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
const MAX_SSE_CLIENTS = 200;
const MAX_REWRITE_BYTES = 8 * 1024 * 1024;
const FOLDER_READY_WAIT_MS = 15000;  // a request waits this long for the watcher's first manifest
const TEXT = 'text/plain; charset=utf-8';

/**
 * @param options {root: repository root (required), dataDir: folder served at /examples/data/
 *   (default root/examples/data), csp: CSP header of HTML pages (default VIEWER_CSP),
 *   log: function(line) or null,
 *   cli: the rigstream CLI; with it, a folder URL without manifest.json answers a manifest made
 *     by `rigstream manifest` (without it: 404), folderTimeoutMs (default 20000) and
 *     maxFolderSegments (default MAX_MANIFEST_SEGMENTS) bound that,
 *   folder: {dir, urlPath = '/dir/', label, ready(timeoutMs): Promise<boolean>} a producer's
 *     folder whose DIR/manifest.json a watcher writes (LiveFolder): served at urlPath, only the
 *     files its manifest lists, once ready() (the watcher's first manifest) resolves true}
 * @returns an http.Server (not listening yet) with `.close()` also ending SSE streams.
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
  const sse = new SseHub(mounts);
  const folderManifests = options.cli ? new FolderManifests({ cli: options.cli, timeoutMs: options.folderTimeoutMs,
    maxSegments: options.maxFolderSegments, log }) : null;

  const server = http.createServer((req, res) => {
    handle(req, res).catch((err) => {
      if (log) log(`error ${req.url}: ${err.stack || err}`);
      if (!res.headersSent) send(res, 500, 'text/plain; charset=utf-8', 'internal error\n');
      else res.destroy();
    });
  });

  async function handle(req, res) {
    if (req.method !== 'GET' && req.method !== 'HEAD') {
      res.setHeader('Allow', 'GET, HEAD');
      return send(res, 405, 'text/plain; charset=utf-8', 'method not allowed\n');
    }
    let url;
    try { url = new URL(req.url, 'http://localhost'); } catch { return send(res, 400, 'text/plain; charset=utf-8', 'bad request\n'); }
    let pathname;
    try { pathname = decodeURIComponent(url.pathname); } catch { return send(res, 400, 'text/plain; charset=utf-8', 'bad request\n'); }
    if (pathname.includes('\0') || pathname.includes('\\')) return send(res, 400, TEXT, 'bad request\n');
    if (log) log(`${req.method} ${req.url}`);
    if (pathname === '/' && folder && !url.searchParams.has('src')) return redirect(res, `/?${withSrc(url.searchParams, `${folder.urlPath}manifest.json`)}`);
    if (pathname === '/' || pathname === '/index.html') return serveFile(req, res, path.join(root, 'web', 'viewer', 'index.html'), mounts[0], '/');
    if (pathname === '/live') return redirect(res, '/?src=/examples/data/live/manifest.json');
    if (pathname === '/dashboard' || pathname === '/dashboard/') return serveFile(req, res, path.join(root, 'web', 'dashboard', 'index.html'), mounts[0], '/dashboard');
    if (pathname === '/events') return sse.open(req, res, url.searchParams.get('path'));
    if (pathname === '/sources.json') return sendJson(res, await listSources(mounts.find((m) => m.kind === 'data').dir, folder));
    const normal = path.posix.normalize(pathname);
    const mount = mounts.find((m) => normal.startsWith(m.prefix));
    if (!mount || hasDotSegment(normal)) return notFound(res);
    if (mount.kind === 'folder') return serveProducerFolder(req, res, mount, normal);
    if (normal.endsWith('/') && mount.kind === 'data') return serveFolderUrl(req, res, mount, normal);
    const file = path.join(mount.dir, ...normal.slice(mount.prefix.length).split('/'));
    return serveFile(req, res, file, mount, normal);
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
      return send(res, result.status, TEXT, `${normal}: ${result.message}\n`);
    }
    return sendBody(req, res, result.body, { 'Content-Type': MIME['.json'], 'Cache-Control': 'no-cache', 'Access-Control-Allow-Origin': '*' });
  }

  // The --dir folder: nothing before the watcher's manifest is there, then only what it lists
  // (complete files), so a file still being written is never served.
  async function serveProducerFolder(req, res, mount, normal) {
    if (!(await folder.ready(FOLDER_READY_WAIT_MS))) {
      res.setHeader('Retry-After', '1');
      return send(res, 503, TEXT, `${folder.urlPath}: the folder's manifest is not written yet (rigstream manifest --watch: see the server's messages)\n`);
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
    const type = MIME[ext] ?? 'application/octet-stream';
    const headers = { 'Content-Type': type, 'X-Content-Type-Options': 'nosniff' };
    if (ext === '.html') headers['Content-Security-Policy'] = csp;
    if (mount.kind !== 'app') headers['Access-Control-Allow-Origin'] = '*';
    const manifest = (mount.kind === 'data' || mount.kind === 'folder') && isManifestName(real);
    headers['Cache-Control'] = cacheControl(mount, urlPath, manifest);

    let body = null;
    if (manifest) body = await manifestBody(real, urlPath);
    else if ((ext === '.js' || ext === '.mjs') && mount.kind !== 'data' && stat.size <= MAX_REWRITE_BYTES) {
      body = Buffer.from(rewriteBareImports(await fsp.readFile(real, 'utf8'), specifiers));
    }
    headers['Last-Modified'] = stat.mtime.toUTCString();
    if (body) return sendBody(req, res, body, headers);
    const etag = `"${stat.size.toString(36)}-${Math.floor(stat.mtimeMs).toString(36)}"`;
    headers.ETag = etag;
    if (req.headers['if-none-match'] === etag) {
      res.writeHead(304, headers);
      return res.end();
    }
    headers['Content-Length'] = stat.size;
    res.writeHead(200, headers);
    if (req.method === 'HEAD') return res.end();
    fs.createReadStream(real).on('error', () => res.destroy()).pipe(res);
  }

  const close = server.close.bind(server);
  server.close = (cb) => { sse.closeAll(); server.closeAllConnections?.(); return close(cb); };
  return server;
}

// A body made here (a manifest, rewritten JavaScript): ETag from its bytes, 304 when unchanged.
function sendBody(req, res, body, headers) {
  const etag = `"${crypto.createHash('sha1').update(body).digest('base64url')}"`;
  const all = { 'X-Content-Type-Options': 'nosniff', ...headers, ETag: etag };
  if (req.headers['if-none-match'] === etag) {
    res.writeHead(304, all);
    return res.end();
  }
  res.writeHead(200, { ...all, 'Content-Length': body.length });
  res.end(req.method === 'HEAD' ? undefined : body);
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

function cacheControl(mount, urlPath, manifest) {
  // A producer's folder: listed files are complete, but a new run may reuse their names.
  if (mount.kind === 'folder') return 'no-cache';
  if (mount.kind === 'data') {
    if (manifest) return 'no-cache';
    // live segments are written once under a unique name; recorded ones may be regenerated
    if (urlPath.startsWith('/examples/data/live/')) return 'public, max-age=31536000, immutable';
    return 'public, max-age=86400';
  }
  return 'no-cache'; // app and package files: revalidate (ETag) so rebuilds show up at once
}

// A live manifest gets a `push` URL naming this server's SSE channel (unless it has one).
async function manifestBody(file, urlPath) {
  const text = await fsp.readFile(file);
  let json;
  try { json = JSON.parse(text); } catch { return text; }
  if (!json || typeof json !== 'object' || json.type !== 'live' || json.endList === true || json.push !== undefined) return text;
  json.push = `/events?path=${encodeURIComponent(urlPath)}`;
  return Buffer.from(JSON.stringify(json));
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
    'Cache-Control': 'no-cache', 'X-Content-Type-Options': 'nosniff' });
  res.end(body);
}

function notFound(res) {
  send(res, 404, 'text/plain; charset=utf-8', 'not found\n');
}

function send(res, status, type, text) {
  res.writeHead(status, { 'Content-Type': type, 'Content-Length': Buffer.byteLength(text), 'X-Content-Type-Options': 'nosniff' });
  res.end(text);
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

// --- Server-Sent Events: one poller per watched manifest, an event to every client on change.
class SseHub {
  constructor(mounts) {
    this.mounts = mounts.filter((m) => m.kind === 'data' || m.kind === 'folder');
    this.watchers = new Map();
    this.clients = 0;
  }

  async open(req, res, urlPath) {
    const normal = urlPath ? path.posix.normalize(urlPath) : '';
    const mount = this.mounts.find((m) => normal.startsWith(m.prefix));
    if (!mount || !isManifestName(normal) || hasDotSegment(normal)) return notFound(res);
    if (this.clients >= MAX_SSE_CLIENTS) return send(res, 503, TEXT, 'too many event streams\n');
    const file = path.join(mount.dir, ...normal.slice(mount.prefix.length).split('/'));
    res.writeHead(200, {
      'Content-Type': 'text/event-stream; charset=utf-8', 'Cache-Control': 'no-cache',
      'Access-Control-Allow-Origin': '*', 'X-Content-Type-Options': 'nosniff', Connection: 'keep-alive',
    });
    res.write('retry: 1000\n\n');
    this.clients++;
    const watcher = this._watcher(file);
    watcher.clients.add(res);
    const heartbeat = setInterval(() => res.write(': keep-alive\n\n'), 15000);
    const done = () => {
      clearInterval(heartbeat);
      if (!watcher.clients.delete(res)) return;
      this.clients--;
      if (!watcher.clients.size) { clearInterval(watcher.timer); this.watchers.delete(file); }
    };
    req.on('close', done);
    res.on('close', done);
  }

  _watcher(file) {
    let w = this.watchers.get(file);
    if (w) return w;
    w = { clients: new Set(), stamp: null, timer: null };
    // Polling, not fs.watch: manifests are replaced by rename, which inotify watchers lose.
    w.timer = setInterval(async () => {
      let stat;
      try { stat = await fsp.stat(file); } catch { return; }
      const stamp = `${stat.mtimeMs}:${stat.size}:${stat.ino}`;
      if (stamp === w.stamp) return;
      const first = w.stamp === null;
      w.stamp = stamp;
      if (first) return;
      let info = {};
      try {
        const m = JSON.parse(await fsp.readFile(file, 'utf8'));
        const last = Array.isArray(m.segments) ? m.segments[m.segments.length - 1] : null;
        info = { segments: Array.isArray(m.segments) ? m.segments.length : 0, endFrame: last ? last.endFrame : null, endList: m.endList === true };
      } catch { return; } // half-written manifest (a writer without rename): wait for the next change
      const message = `event: segment\ndata: ${JSON.stringify(info)}\n\n`;
      for (const client of w.clients) client.write(message);
    }, 100);
    this.watchers.set(file, w);
    return w;
  }

  closeAll() {
    for (const w of this.watchers.values()) {
      clearInterval(w.timer);
      for (const c of w.clients) c.end();
    }
    this.watchers.clear();
  }
}
