#!/usr/bin/env node
// N simulated viewers follow a live simulated game through nginx (tools/nginx-cache.sh) in front
// of the rigstream server, and the figures of bench/serving.md are printed:
//   node tests/load/follow.mjs [--viewers N] [--seconds S] [--segment S] [--json]
// Needs nginx (tools/setup.sh) and the native CLI ($RIGSTREAM_CLI or build/rigstream).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { liveThroughCache } from './harness.mjs';

const USAGE = 'usage: node tests/load/follow.mjs [--viewers N (1..2000, default 100)] [--seconds S (5..600, default 20)] [--segment S (0.25..10, default 1)] [--json]';

function parseArgs(argv) {
  const opts = { viewers: 100, seconds: 20, segment: 1, json: false };
  const number = (name, text, min, max) => {
    const v = Number(text);
    if (!Number.isFinite(v) || v < min || v > max) { process.stderr.write(`${name} must be in [${min}, ${max}]\n${USAGE}\n`); process.exit(2); }
    return v;
  };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--viewers') opts.viewers = Math.round(number(a, argv[++i], 1, 2000));
    else if (a === '--seconds') opts.seconds = number(a, argv[++i], 5, 600);
    else if (a === '--segment') opts.segment = number(a, argv[++i], 0.25, 10);
    else if (a === '--json') opts.json = true;
    else { process.stderr.write(`unknown option ${a}\n${USAGE}\n`); process.exit(2); }
  }
  return opts;
}

const opts = parseArgs(process.argv.slice(2));
const dataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'rigstream-load-'));
try {
  const r = await liveThroughCache({ ...opts, dataDir, log: (line) => process.stderr.write(`${line}\n`) });
  if (opts.json) {
    process.stdout.write(`${JSON.stringify(r, null, 2)}\n`);
  } else {
    const s = (x) => x.toFixed(2);
    process.stdout.write([
      `viewers ${r.viewers}, ${r.seconds} s, ${r.segments} segments of ${r.segmentSeconds} s, target latency ${r.targetLatency} s`,
      `origin hits: segments ${r.originSegmentRequests} for ${r.segments} segments (max ${r.maxHitsPerSegment} per segment), manifest ${r.originManifestHits}`,
      `viewer requests ${r.requests} (${r.manifestPolls} manifest polls, ${r.segmentsFetched} segments), hit ratio ${(r.hitRatio * 100).toFixed(2)} %`,
      `latency to the live edge: p50 ${s(r.latencyP50)} s, p95 ${s(r.latencyP95)} s, max ${s(r.latencyMax)} s; manifest staleness p95 ${s(r.stalenessP95)} s`,
      `errors ${r.errors.length}${r.errors.length ? ` (${r.errors.slice(0, 3).join('; ')})` : ''}, missing or wrong segments ${r.problems.length}`,
    ].join('\n') + '\n');
  }
  process.exitCode = r.problems.length ? 1 : 0;
} finally {
  fs.rmSync(dataDir, { recursive: true, force: true });
}
