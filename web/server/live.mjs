// The live simulated game of `npm start`, kept playable across simulator restarts.
// Segments are cached as immutable (docs/manifest.md), so a restarted simulator must never write
// a segment under a URL an earlier run used. Each run therefore writes into its own folder
// LIVE/run-<id>/, and the stable LIVE/manifest.json the viewer's /live points at is relayed from
// the current run's manifest with every `uri` prefixed by the run folder. A restarted run starts
// again at frame 0 under the same manifest URL, which is how a live restart looks to its followers
// (the dashboard drops the old game and follows the new one). Once the simulator is not restarted
// any more, the stable manifest is ended ("endList": true), so players finish instead of waiting
// at a frozen edge.
import fs from 'node:fs';
import path from 'node:path';

const RELAY_POLL_MS = 100;           // as the SSE poller: well under the shortest segment
const MAX_MANIFEST_BYTES = 64 * 1024 * 1024;

export class LiveRelay {
  /** @param options {dir: the live folder (LIVE), report(line)} */
  constructor({ dir, report }) {
    this.dir = dir;
    this.report = report;
    this.run = null;
    this.stamp = null;
    this.runs = 0;
    this.timer = null;
  }

  get manifestFile() { return path.join(this.dir, 'manifest.json'); }

  /** A fresh folder for the next simulator run (its --out). */
  newRun() {
    this.relay();                    // the previous run's last state first
    this.runs++;
    this.run = `run-${Date.now().toString(36)}-${this.runs}`;
    this.stamp = null;
    const runDir = path.join(this.dir, this.run);
    fs.mkdirSync(runDir, { recursive: true });
    return runDir;
  }

  start() {
    this.timer ??= setInterval(() => this.relay(), RELAY_POLL_MS);
  }

  /** Copies the current run's manifest to the stable one when it changed. */
  relay() {
    if (!this.run) return;
    const source = path.join(this.dir, this.run, 'manifest.json');
    let stat;
    try { stat = fs.statSync(source); } catch { return; }  // the run has not written one yet
    const stamp = `${stat.mtimeMs}:${stat.size}:${stat.ino}`;
    if (stamp === this.stamp || stat.size > MAX_MANIFEST_BYTES) return;
    let manifest;
    try { manifest = JSON.parse(fs.readFileSync(source, 'utf8')); } catch { return; } // replaced meanwhile: next look
    if (!manifest || !Array.isArray(manifest.segments)) return;
    this.stamp = stamp;
    manifest.segments = manifest.segments.map((s) => (s && typeof s.uri === 'string' && isRelative(s.uri) ? { ...s, uri: `${this.run}/${s.uri}` } : s));
    writeAtomically(this.manifestFile, JSON.stringify(manifest));
  }

  /** Ends the stable manifest (once the current run's last state is relayed), if it is live. */
  end() {
    this.relay();
    let manifest;
    try { manifest = JSON.parse(fs.readFileSync(this.manifestFile, 'utf8')); } catch { return; }
    if (!manifest || manifest.endList === true) return;
    manifest.endList = true;
    writeAtomically(this.manifestFile, JSON.stringify(manifest));
    this.report(`live game ${this.run}: stream ended (the simulator is not running)`);
  }

  stop() {
    clearInterval(this.timer);
    this.timer = null;
    this.end();
  }
}

function isRelative(uri) {
  return !uri.startsWith('/') && !/^[a-z][a-z0-9+.-]*:/i.test(uri);
}

// Write then rename, as every live writer must (docs/manifest.md): readers never see half a file.
function writeAtomically(file, text) {
  const tmp = `${file}.tmp`;
  fs.writeFileSync(tmp, text);
  fs.renameSync(tmp, file);
}
