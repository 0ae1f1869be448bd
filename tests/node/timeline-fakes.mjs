// Fakes for testing SegmentTimeline and RigPlayer in Node without a server or a browser: a
// fetch that answers from a table (the manifest can be replaced between polls), a loader whose
// segments are made in memory (ball rigs: real typed arrays the player can sample), and an
// EventSource stand-in for the push channel.
export const ORIGIN = 'http://stream.test';

/** Replaces globalThis.fetch with answers from `files` (path -> string, or a number = HTTP status).
 *  Returns {files, requests, restore()}. */
export function fakeFetch(files = new Map()) {
  const original = globalThis.fetch;
  const requests = [];
  globalThis.fetch = async (url, init = {}) => {
    const path = new URL(url).pathname;
    requests.push({ path, cache: init.cache });
    const body = files.get(path);
    if (body === undefined) return new Response('not found', { status: 404 });
    if (typeof body === 'number') return new Response('failure', { status: body });
    return new Response(body, { status: 200 });
  };
  return { files, requests, restore: () => { globalThis.fetch = original; } };
}

/** A manifest's JSON text: segments given as [uri, startFrame, endFrame]. */
export function manifestText(segments, fields = {}) {
  return JSON.stringify({ version: 1, type: 'live', fps: 30, endList: false, ...fields,
    segments: segments.map(([uri, startFrame, endFrame]) => ({ uri, startFrame, endFrame })) });
}

/** Live segments of `frames` frames each, named seg-<i>.json, from `first` (count of them). */
export function liveSegments(count, frames = 30, first = 0) {
  return Array.from({ length: count }, (_, k) => [`seg-${first + k}.json`, (first + k) * frames, (first + k) * frames + frames - 1]);
}

/** A ball rig on [startFrame, endFrame] at height `y` (identity rotation). */
export function ballRig(id, startFrame, endFrame, y = 1) {
  const frames = endFrame - startFrame + 1;
  const loc = new Float32Array(frames * 3);
  const boneRot = new Float32Array(frames * 4);
  for (let i = 0; i < frames; i++) { loc[i * 3 + 1] = y; boneRot[i * 4 + 3] = 1; }
  return { id, type: 'ball', name: id, startFrame, endFrame, numRot: 1, numOff: 0, numLen: 0,
    loc, boneRot, boneOff: new Float32Array(0), boneLen: new Float32Array(0) };
}

/**
 * A loader for SegmentTimeline / RigPlayer: `segments` maps a URL path to a function returning
 * the decoded segment (or throwing); an unknown path is an HTTP 404 RigLoadError-like error.
 * Records every load in `loads` ({path, cache}).
 */
export function fakeLoader(segments = new Map()) {
  const loads = [];
  return {
    segments, loads, maxSegmentBytes: 1 << 26,
    async loadAsync(url, onProgress, init = {}) {
      const path = new URL(url).pathname;
      loads.push({ path, cache: init.cache });
      await Promise.resolve();
      const make = segments.get(path);
      if (!make) throw Object.assign(new Error(`RigLoader: HTTP 404 for ${url}`), { code: 'HTTP_404', path: '', url });
      return make();
    },
    async parseAsync() { throw new Error('not used'); },
    dispose() {},
  };
}

/** A segment with ball rigs `ids` on [startFrame, endFrame]. */
export function ballSegment(startFrame, endFrame, ids = ['ball'], extra = {}) {
  return { version: '0.3.0', startFrame, endFrame, fps: 30, rigs: ids.map((id, k) => ballRig(id, startFrame, endFrame, 1 + k)), ...extra };
}

/** Registers a loadable segment for each [uri, start, end] under /live/. */
export function serveSegments(loader, segments, ids = ['ball']) {
  for (const [uri, start, end] of segments) loader.segments.set(`/live/${uri}`, () => ballSegment(start, end, ids));
}

/** An EventSource stand-in: opens on the next tick, never sends. */
export class FakeEventSource {
  static instances = [];
  constructor(url) {
    this.url = url;
    this.closed = false;
    FakeEventSource.instances.push(this);
    setTimeout(() => { if (!this.closed && this.onopen) this.onopen(); }, 0);
  }
  addEventListener() {}
  close() { this.closed = true; }
}

/** Resolves with the first `type` event of `target`, rejects after `ms` (a hang detector, not a timing assertion). */
export function nextEvent(target, type, ms = 8000) {
  return withTimeout(new Promise((resolve) => target.addEventListener(type, resolve, { once: true })), ms, `no ${type} event`);
}

export function withTimeout(promise, ms, what) {
  let timer;
  const timeout = new Promise((_, reject) => { timer = setTimeout(() => reject(new Error(`${what} within ${ms} ms (hang)`)), ms); });
  return Promise.race([promise, timeout]).finally(() => clearTimeout(timer));
}

export const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

/** Polls `predicate` every 20 ms until true; rejects after `ms`. */
export async function until(predicate, ms = 8000, what = 'condition') {
  const deadline = Date.now() + ms;
  while (!predicate()) {
    if (Date.now() > deadline) throw new Error(`${what} not reached within ${ms} ms`);
    await sleep(20);
  }
}
