// Folders of segment files without a manifest (docs/manifest.md, "Producers that write a folder").
// Two ways the server plays them, both through the native CLI's `rigstream manifest`, which lists
// only complete segment files, ordered by their header's startFrame:
//   - FolderManifests: a folder URL (ending in /) under the data root answers a recorded manifest
//     made on demand by `rigstream manifest` (bounded in files and time, cached, never written
//     into the served folder);
//   - LiveFolder: `--dir PATH` keeps `rigstream manifest PATH --watch` running, knows when its
//     manifest is first written, and ends it (endList true) after a time without new files.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import fsp from 'node:fs/promises';
import os from 'node:os';
import path from 'node:path';
import { MAX_MANIFEST_SEGMENTS } from '../three/manifest.js';
import { superviseChild } from './child.mjs';
import { isManifestName, realInside } from './paths.mjs';

export { MAX_MANIFEST_SEGMENTS };
const MAX_MANIFEST_BYTES = 64 * 1024 * 1024;
const MAX_STDERR_BYTES = 16 * 1024;
const LINK_BATCH = 256;
const MAX_PENDING_STATS = 1000;  // unlisted files looked at per poll (a folder of broken files)
const ACTIVITY_POLL_MS = 1000;
const LISTING_SETTLE_MS = 2000;   // the watcher's listing unchanged this long before an end
const QUIET_READY_MAX_MS = 10000; // a quiet folder is served at the latest this long after its first manifest

/** A folder that cannot be listed: `status` is the HTTP status to answer with. */
export class FolderError extends Error {
  constructor(status, message) {
    super(message);
    this.status = status;
  }
}

/** Could this directory entry be a segment file? (*.json, no dotfile, no manifest) */
export function isSegmentName(name) {
  return !name.startsWith('.') && name.endsWith('.json') && !isManifestName(name);
}

/**
 * The candidate segment files of `dir` (regular files and symlinks named *.json), without reading
 * them. Bounded: throws FolderError 413 past `maxSegments` candidates or `maxEntries` entries,
 * 504 past `deadline` (a Date.now() value).
 */
export async function listSegmentFiles(dir, { maxSegments = MAX_MANIFEST_SEGMENTS, maxEntries = 4 * maxSegments, deadline = Infinity } = {}) {
  const files = [];
  let entries = 0;
  for await (const entry of await fsp.opendir(dir, { bufferSize: 256 })) {
    if (++entries > maxEntries) throw new FolderError(413, `the folder has more than ${maxEntries} entries`);
    if (entries % 1024 === 0 && Date.now() > deadline) throw new FolderError(504, 'listing the folder took too long');
    if (!isSegmentName(entry.name) || !(entry.isFile() || entry.isSymbolicLink())) continue;
    if (files.length >= maxSegments) throw new FolderError(413, `the folder has more than ${maxSegments} segment files (the most a manifest may list)`);
    files.push({ name: entry.name, symlink: entry.isSymbolicLink() });
  }
  return files;
}

/** Runs the CLI with a time limit; resolves {code, signal, stderr, timedOut}. */
export function runCli(cli, args, timeoutMs) {
  return new Promise((resolve) => {
    const child = spawn(cli, args, { stdio: ['ignore', 'ignore', 'pipe'] });
    let stderr = '';
    let timedOut = false;
    const timer = setTimeout(() => { timedOut = true; child.kill('SIGKILL'); }, Math.max(1, timeoutMs));
    child.stderr.setEncoding('utf8');
    child.stderr.on('data', (chunk) => { if (stderr.length < MAX_STDERR_BYTES) stderr += chunk.slice(0, MAX_STDERR_BYTES - stderr.length); });
    child.on('error', (err) => { clearTimeout(timer); resolve({ code: null, signal: null, stderr: err.message, timedOut: false }); });
    child.on('close', (code, signal) => { clearTimeout(timer); resolve({ code, signal, stderr, timedOut }); });
  });
}

/** Does this CLI have the `manifest` command? (`rigstream manifest --help` exits 0) */
export async function cliHasManifest(cli) {
  if (!cli || !fs.existsSync(cli)) return false;
  const run = await runCli(cli, ['manifest', '--help'], 5000);
  return run.code === 0;
}

function stampOf(file) {
  try {
    const st = fs.statSync(file);
    return `${st.ino}:${st.mtimeMs}:${st.size}`;
  } catch {
    return null;
  }
}

/**
 * Manifests made on demand for folder URLs. `get(folder, root)` answers
 * {status: 200, body: Buffer, complete} or {status, message}. At most `concurrency` CLI runs at
 * once, `maxQueue` waiting, one run per folder at a time (concurrent requests share it); answers
 * are reused while the folder's entries are unchanged (keepMs).
 */
export class FolderManifests {
  constructor({ cli, timeoutMs = 20000, maxSegments = MAX_MANIFEST_SEGMENTS, concurrency = 2, maxQueue = 32, log = null }) {
    Object.assign(this, { cli, timeoutMs, maxSegments, concurrency, maxQueue, log });
    this.cache = new Map();
    this.inflight = new Map();
    this.active = 0;
    this.waiting = [];
    this.capability = null;     // {ok, at}: whether the CLI has `manifest`
  }

  async get(folder, root) {
    const st = await fsp.stat(folder);
    const stamp = `${st.ino}:${st.mtimeMs}`;
    const hit = this.cache.get(folder);
    if (hit && hit.stamp === stamp && Date.now() - hit.at < keepMs(hit.result)) return hit.result;
    let pending = this.inflight.get(folder);
    if (!pending) {
      pending = this._queued(() => this._generate(folder, root)).then((result) => {
        if (result.status !== 503) this._remember(folder, stamp, result);
        return result;
      }).finally(() => this.inflight.delete(folder));
      this.inflight.set(folder, pending);
    }
    return pending;
  }

  _remember(folder, stamp, result) {
    this.cache.delete(folder);
    this.cache.set(folder, { stamp, at: Date.now(), result });
    if (this.cache.size > 64) this.cache.delete(this.cache.keys().next().value);
  }

  // A finished task hands its slot to the next waiting one, so `active` never passes `concurrency`.
  async _queued(task) {
    if (this.active < this.concurrency) this.active++;
    else if (this.waiting.length >= this.maxQueue) return { status: 503, message: 'too many folder listings at once; try again' };
    else await new Promise((resolve) => this.waiting.push(resolve));
    try {
      return await task();
    } finally {
      const next = this.waiting.shift();
      if (next) next(); else this.active--;
    }
  }

  // A CLI without `manifest` is asked again after 10 s: it may be rebuilt while the server runs.
  async _hasManifestCommand() {
    if (!this.capability || (!this.capability.ok && Date.now() - this.capability.at > 10000)) {
      this.capability = { ok: await cliHasManifest(this.cli), at: Date.now() };
    }
    return this.capability.ok;
  }

  async _generate(folder, root) {
    const deadline = Date.now() + this.timeoutMs;
    if (!(await this._hasManifestCommand())) {
      return { status: 501, message: `listing a folder needs the \`rigstream manifest\` command, which ${this.cli || 'the server\'s CLI'} does not have (rebuild it: tools/native-build.sh build)` };
    }
    let files;
    try {
      files = await listSegmentFiles(folder, { maxSegments: this.maxSegments, deadline });
    } catch (err) {
      if (err instanceof FolderError) return { status: err.status, message: err.message };
      throw err;
    }
    if (!files.length) return { status: 404, message: 'no segment files (*.json) in this folder' };
    // The CLI writes DIR/manifest.json; a private folder of links keeps the served folder as it is.
    const farm = await fsp.mkdtemp(path.join(os.tmpdir(), 'rigstream-folder-'));
    try {
      const names = await linkFiles(folder, root, files, farm);
      if (Date.now() > deadline) return timedOut(this.timeoutMs, files.length);
      const run = await runCli(this.cli, ['manifest', farm], deadline - Date.now());
      if (run.timedOut) return timedOut(this.timeoutMs, files.length);
      this._logStderr(run.stderr, farm, folder);
      if (run.code !== 0 && run.code !== 3) {
        return { status: 500, message: `rigstream manifest failed (${run.signal || `status ${run.code}`}): ${firstLine(run.stderr, farm, folder)}` };
      }
      return await readGenerated(path.join(farm, 'manifest.json'), names, run.code === 0, files.length);
    } finally {
      await fsp.rm(farm, { recursive: true, force: true });
    }
  }

  _logStderr(stderr, farm, folder) {
    if (!this.log) return;
    for (const line of stderr.split('\n')) if (line.trim()) this.log(`rigstream manifest ${folder}: ${line.split(farm).join(folder)}`);
  }
}

// How long an answer is reused while the folder's entries are unchanged: a listing that left
// files out or found none may change as soon as a file is complete; a folder too big or too slow
// to list is not listed again at every request.
function keepMs(result) {
  if (result.status === 200) return result.complete ? 10000 : 1000;
  if (result.status === 404) return 1000;
  return result.status === 504 ? 30000 : 10000;
}

function timedOut(timeoutMs, count) {
  return { status: 504, message: `listing the folder (${count} files) took longer than ${timeoutMs / 1000} s` };
}

function firstLine(text, farm, folder) {
  return (text.split('\n').find((l) => l.trim()) || 'no message').split(farm).join(folder);
}

// Links the candidate files into `farm`; a symlink counts only when its target is a file inside
// `root` (the data folder). Returns the set of names linked.
async function linkFiles(folder, root, files, farm) {
  const names = new Set();
  for (let i = 0; i < files.length; i += LINK_BATCH) {
    await Promise.all(files.slice(i, i + LINK_BATCH).map(async (f) => {
      let target = path.join(folder, f.name);
      if (f.symlink) {
        target = await realInside(target, root);
        if (!target || !(await fsp.stat(target).catch(() => null))?.isFile()) return;
      }
      await fsp.symlink(target, path.join(farm, f.name));
      names.add(f.name);
    }));
  }
  return names;
}

// The CLI's manifest, reduced to the files we linked, as a recorded (complete, seekable) stream.
async function readGenerated(file, names, complete, candidates) {
  const st = await fsp.stat(file).catch(() => null);
  if (!st || st.size > MAX_MANIFEST_BYTES) return { status: 500, message: 'rigstream manifest wrote no usable manifest' };
  let manifest;
  try { manifest = JSON.parse(await fsp.readFile(file, 'utf8')); } catch { return { status: 500, message: 'rigstream manifest wrote invalid JSON' }; }
  if (!manifest || !Array.isArray(manifest.segments)) return { status: 500, message: 'rigstream manifest wrote no segments array' };
  const segments = manifest.segments.filter((s) => s && typeof s.uri === 'string' && names.has(safeDecode(s.uri)));
  if (!segments.length) return { status: 404, message: `no complete segment in this folder (${candidates} files, none decodes)` };
  const body = Buffer.from(JSON.stringify({ ...manifest, type: 'recorded', endList: true, segments, push: undefined }));
  return { status: 200, body, complete };
}

function safeDecode(uri) {
  try { return decodeURIComponent(uri); } catch { return uri; }
}

/**
 * The URL paths a manifest file lists (resolved against `urlPath`, the manifest's own URL path),
 * re-read only when the file changes. `current()` -> {paths: Set, count, endList} or null.
 */
export class ManifestListing {
  constructor(file, urlPath) {
    this.file = file;
    this.base = new URL(urlPath, 'http://listing.invalid');
    this.stamp = undefined;
    this.value = null;
  }

  async current() {
    const stamp = stampOf(this.file);
    if (stamp === this.stamp) return this.value;
    let json;
    try { json = JSON.parse(await fsp.readFile(this.file, 'utf8')); } catch { return this.value; } // replaced meanwhile
    this.stamp = stamp;
    const paths = new Set();
    for (const s of Array.isArray(json?.segments) ? json.segments : []) {
      if (!s || typeof s.uri !== 'string') continue;
      try {
        const u = new URL(s.uri, this.base);
        if (u.origin === this.base.origin) paths.add(path.posix.normalize(decodeURIComponent(u.pathname)));
      } catch { /* not a URL: the player skips it too */ }
    }
    this.value = { paths, count: paths.size, endList: json?.endList === true };
    return this.value;
  }
}

/**
 * `--dir PATH`: runs `rigstream manifest PATH --watch` (restarted when it dies), and ends the
 * stream (SIGTERM: the watcher writes endList true and exits) once, for `endAfterSeconds`, no new
 * file appeared and no unlisted file changed (0: only when the server stops), or once someone
 * else ended the manifest (`rigstream manifest PATH --end`). A folder already
 * that quiet when the server starts is a recording: it is ended as soon as the watcher has listed
 * it, before anyone is served, so players see it recorded from its first frame.
 * @param options {cli, dir, urlPath (where the server serves the folder), endAfterSeconds,
 *   pollMs, targetLatency, report(line)}
 */
export class LiveFolder {
  constructor(options) {
    Object.assign(this, { endAfterSeconds: 30, pollMs: null, targetLatency: null }, options);
    this.manifestFile = path.join(this.dir, 'manifest.json');
    this.listing = new ManifestListing(this.manifestFile, `${this.urlPath}manifest.json`);
    this.written = false;       // the watcher's first manifest is there
    this.ended = false;
    this.lastActivity = 0;      // Date.now() time of the last new or changing file
    this._known = new Set();    // every file name seen
    this._polls = 0;
    this._listedCount = 0;
    this._listedAt = 0;
    this._readyWaiters = [];
    this._isReady = false;
  }

  start() {
    this._before = stampOf(this.manifestFile);   // a previous run's manifest does not count
    const args = ['manifest', this.dir, '--watch'];
    if (this.pollMs) args.push('--poll-ms', String(this.pollMs));
    if (this.targetLatency) args.push('--target-latency', String(this.targetLatency));
    this.watcher = superviseChild({ name: 'rigstream manifest --watch', command: this.cli, args, restart: true, report: this.report });
    this._schedule(0);
  }

  /** Resolves true once the folder may be served (see _readyNow), false after `timeoutMs`. */
  ready(timeoutMs) {
    if (this._isReady) return Promise.resolve(true);
    return new Promise((resolve) => {
      const timer = setTimeout(() => resolve(false), timeoutMs);
      this._readyWaiters.push(() => { clearTimeout(timer); resolve(true); });
    });
  }

  /** Stops watching; the watcher writes its final manifest (endList true). */
  async stop() {
    this._stopped = true;
    clearTimeout(this._timer);
    await this._end();
  }

  /** For a process 'exit' handler: SIGTERM without waiting. */
  kill() {
    this._stopped = true;
    clearTimeout(this._timer);
    this.watcher?.kill();
  }

  _schedule(ms) {
    if (this._stopped) return;
    this._timer = setTimeout(() => {
      this._tick().catch((err) => this.report(`watching ${this.dir}: ${err.message}`))
        .finally(() => this._schedule(this._isReady ? ACTIVITY_POLL_MS : 100));
    }, ms);
  }

  async _tick() {
    if (!this.written) {
      if (stampOf(this.manifestFile) === this._before || !(await this.listing.current())) return;
      this.written = true;
      this._writtenAt = Date.now();
    }
    await this._watchActivity();
    if (!this._isReady && this._readyNow(Date.now())) {
      this._isReady = true;
      for (const wake of this._readyWaiters.splice(0)) wake();
    }
  }

  // Serving starts once the watcher's manifest shows the folder as it is: something listed (or
  // nothing to list, or 3 s to list it); a quiet folder once it is ended. Bounded either way.
  _readyNow(now) {
    if (this.ended) return true;
    const since = now - this._writtenAt;
    if (this._quietAtStart) return since >= QUIET_READY_MAX_MS;
    return this._listedCount > 0 || this._startFiles === 0 || since >= 3000;
  }

  async _files() {
    try {
      return await listSegmentFiles(this.dir);
    } catch (err) {
      if (!this._listWarned) this.report(`cannot list ${this.dir}: ${err.message}`);
      this._listWarned = true;
      return [];
    }
  }

  // Activity: a file name not seen before, or an unlisted file (being written) modified. Listed
  // files are complete: they are not looked at again.
  async _watchActivity() {
    const now = Date.now();
    const listing = await this.listing.current();
    const listed = listing ? listing.paths : new Set();
    if (listed.size !== this._listedCount) { this._listedCount = listed.size; this._listedAt = now; }
    const files = await this._files();
    if (this._polls++ === 0) this._firstLook(files, await newestMtime(this.dir, files), now);
    const unlisted = [];
    for (const f of files) {
      if (!this._known.has(f.name)) {
        this._known.add(f.name);
        this.lastActivity = now;
        if (this.ended) this.report(`${f.name} appeared in ${this.dir} after its stream ended: restart the server to play it`);
      }
      if (!listed.has(`${this.urlPath}${f.name}`)) unlisted.push(f);
    }
    for (const st of await statAll(this.dir, unlisted.slice(0, MAX_PENDING_STATS))) {
      if (st) this.lastActivity = Math.max(this.lastActivity, Math.min(st.mtimeMs, now));
    }
    if (!this.ended && listing?.endList) {
      // Someone ended it (`rigstream manifest PATH --end`: the producer is done); the watcher
      // would undo that with its next rewrite, so it is stopped (it writes endList true too).
      this.report(`${this.manifestFile} was ended (endList true): stopping the watcher`);
      await this._end();
    }
    if (!this.ended && this._endDue(now)) {
      this.report(`no new file in ${this.dir} for ${Math.round((now - this.lastActivity) / 1000)} s (--dir-end-after ${this.endAfterSeconds}): ending its manifest (endList true)`);
      await this._end();
    }
  }

  // The folder as found: its age is that of its newest file.
  _firstLook(files, newest, now) {
    for (const f of files) this._known.add(f.name);
    this._startFiles = files.length;
    this.lastActivity = files.length ? Math.min(newest, now) : now;
    this._quietAtStart = this.endAfterSeconds > 0 && files.length > 0 && now - this.lastActivity >= this.endAfterSeconds * 1000;
  }

  // Quiet long enough, something listed, and the listing itself settled (the watcher may still
  // be catching up with files that were complete before it started).
  _endDue(now) {
    return this.endAfterSeconds > 0 && this._listedCount > 0 && now - this.lastActivity >= this.endAfterSeconds * 1000
      && now - this._listedAt >= LISTING_SETTLE_MS;
  }

  async _end() {
    if (!this._ending) {
      this._ending = (async () => {
        await this.watcher?.stop();
        this.ended = true;
        await this._checkEnded();
      })();
    }
    return this._ending;
  }

  // The watcher writes endList true when it is stopped; should it not have (killed, crashed),
  // the server sets it, so that players never wait forever on a stream that cannot grow.
  async _checkEnded() {
    let json;
    try { json = JSON.parse(await fsp.readFile(this.manifestFile, 'utf8')); } catch { return; }
    if (!json || json.endList === true) return;
    json.endList = true;
    const tmp = `${this.manifestFile}.server.tmp`;
    await fsp.writeFile(tmp, JSON.stringify(json));
    await fsp.rename(tmp, this.manifestFile);
    this.report(`the watcher did not end ${this.manifestFile}; the server set endList true`);
  }
}

async function statAll(dir, files) {
  const out = [];
  for (let i = 0; i < files.length; i += LINK_BATCH) {
    out.push(...await Promise.all(files.slice(i, i + LINK_BATCH).map((f) => fsp.stat(path.join(dir, f.name)).catch(() => null))));
  }
  return out;
}

// Newest modification time of `files` in `dir` (0 when there are none).
async function newestMtime(dir, files) {
  let newest = 0;
  for (const st of await statAll(dir, files)) if (st) newest = Math.max(newest, st.mtimeMs);
  return newest;
}
