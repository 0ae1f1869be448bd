// Server-Sent Events: `/events?path=<manifest URL path>` announces every change of a manifest
// under the data mounts. Only manifests that exist and whose real path (symlinks resolved) stays
// inside their mount are accepted, so a link cannot make the server watch a file outside it and
// an unknown path starts nothing. One poller per real manifest file, shared by its subscribers
// and stopped with the last of them. Streams are capped in total and per client address so that
// one client cannot hold every slot.
import fsp from 'node:fs/promises';
import path from 'node:path';
import { hasDotSegment, isManifestName, realInside } from './paths.mjs';
import { CORS_HEADERS, notFound, sendText } from './responses.mjs';

export const MAX_EVENT_STREAMS = 200;
export const MAX_EVENT_STREAMS_PER_CLIENT = 8;
const POLL_MS = 100;
const HEARTBEAT_MS = 15000;          // a comment line keeps proxies from closing an idle stream
const RETRY_AFTER_S = 5;

export class EventHub {
  /** @param mounts the server's mounts (only 'data' and 'folder' ones are watched);
   *  limits {maxStreams, maxStreamsPerClient} */
  constructor(mounts, limits = {}) {
    this.mounts = mounts.filter((m) => m.kind === 'data' || m.kind === 'folder');
    this.maxStreams = limits.maxStreams ?? MAX_EVENT_STREAMS;
    this.maxPerClient = limits.maxStreamsPerClient ?? MAX_EVENT_STREAMS_PER_CLIENT;
    this.pollers = new Map();        // real manifest path -> {subscribers: Set<res>, stamp, timer}
    this.perClient = new Map();      // client address -> open streams
    this.streams = 0;
  }

  /** Number of manifests being polled (for tests: 0 once every subscriber left). */
  get pollerCount() { return this.pollers.size; }

  async open(req, res, urlPath, client) {
    const file = await this._manifestFile(urlPath);
    if (!file) return notFound(res);
    if ((this.perClient.get(client) ?? 0) >= this.maxPerClient) {
      return sendText(res, 429, `at most ${this.maxPerClient} event streams per client\n`, { 'Retry-After': String(RETRY_AFTER_S) });
    }
    if (this.streams >= this.maxStreams) return sendText(res, 503, 'too many event streams\n', { 'Retry-After': String(RETRY_AFTER_S) });
    if (req.destroyed || res.destroyed) return undefined;
    res.writeHead(200, {
      'Content-Type': 'text/event-stream; charset=utf-8', 'Cache-Control': 'no-cache', ...CORS_HEADERS,
      'X-Content-Type-Options': 'nosniff', 'X-Accel-Buffering': 'no', Connection: 'keep-alive',
    });
    res.write('retry: 1000\n\n');
    this._subscribe(file, res, client);
    return undefined;
  }

  // The real path of the manifest `urlPath` names, or null (not a manifest, not in a mount,
  // missing, a folder, or a link leading out of its mount).
  async _manifestFile(urlPath) {
    if (typeof urlPath !== 'string' || urlPath.length > 4096 || urlPath.includes('\0') || urlPath.includes('\\')) return null;
    const normal = path.posix.normalize(urlPath);
    const mount = this.mounts.find((m) => normal.startsWith(m.prefix));
    if (!mount || !isManifestName(normal) || hasDotSegment(normal)) return null;
    const real = await realInside(path.join(mount.dir, ...normal.slice(mount.prefix.length).split('/')), mount.dir);
    if (!real) return null;
    const stat = await fsp.stat(real).catch(() => null);
    return stat && stat.isFile() ? real : null;
  }

  _subscribe(file, res, client) {
    this.streams++;
    this.perClient.set(client, (this.perClient.get(client) ?? 0) + 1);
    const poller = this._poller(file);
    poller.subscribers.add(res);
    const heartbeat = setInterval(() => res.write(': keep-alive\n\n'), HEARTBEAT_MS);
    const done = () => {
      if (!poller.subscribers.delete(res)) return;
      clearInterval(heartbeat);
      this.streams--;
      const left = this.perClient.get(client) - 1;
      if (left > 0) this.perClient.set(client, left); else this.perClient.delete(client);
      if (!poller.subscribers.size) { clearInterval(poller.timer); this.pollers.delete(file); }
    };
    res.on('close', done);
    res.req?.on('close', done);
  }

  _poller(file) {
    let poller = this.pollers.get(file);
    if (poller) return poller;
    poller = { subscribers: new Set(), stamp: null, timer: null };
    // Polling, not fs.watch: manifests are replaced by rename, which inotify watchers lose.
    poller.timer = setInterval(() => this._look(file, poller), POLL_MS);
    this.pollers.set(file, poller);
    return poller;
  }

  async _look(file, poller) {
    const stat = await fsp.stat(file).catch(() => null);
    if (!stat) return;
    const stamp = `${stat.mtimeMs}:${stat.size}:${stat.ino}`;
    if (stamp === poller.stamp) return;
    const first = poller.stamp === null;
    poller.stamp = stamp;
    if (first) return;
    const info = await manifestSummary(file);
    if (!info) return;               // half-written (a writer without rename): wait for the next change
    const message = `event: segment\ndata: ${JSON.stringify(info)}\n\n`;
    for (const subscriber of poller.subscribers) subscriber.write(message);
  }

  closeAll() {
    for (const poller of this.pollers.values()) {
      clearInterval(poller.timer);
      for (const subscriber of poller.subscribers) subscriber.end();
    }
    this.pollers.clear();
  }
}

async function manifestSummary(file) {
  try {
    const m = JSON.parse(await fsp.readFile(file, 'utf8'));
    const segments = Array.isArray(m.segments) ? m.segments : [];
    const last = segments.length ? segments[segments.length - 1] : null;
    return { segments: segments.length, endFrame: last ? last.endFrame : null, endList: m.endList === true };
  } catch {
    return null;
  }
}
