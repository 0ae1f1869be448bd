// Live game at scale, bounded: the rigstream server (origin) with a live simulated game, nginx
// in front (tools/nginx-cache.sh), VIEWERS simulated viewers following it through nginx as the
// player does. Every viewer gets every segment byte for byte; the origin sees about one request
// per segment whatever the audience, and manifest revalidations in proportion to time, not to
// viewers; the live edge reaches viewers within the target latency. Figures for other N:
// tests/load/follow.mjs and bench/serving.md.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { liveThroughCache } from './harness.mjs';
import { LIVE_MANIFEST_MAX_AGE } from '../../web/server/server.mjs';

const VIEWERS = 100;
const SECONDS = 24;
// Two-second segments: nginx keeps time in whole seconds, so a one-second max-age is 1-2 s at the
// edge; the default target (3 segments) then leaves room for it and the player's half-segment poll.
const SEGMENT = 2;

test(`${VIEWERS} viewers follow a live game through nginx: every segment, ~1 origin hit each, within the target latency`, async () => {
  const dataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'rigstream-load-'));
  try {
    const r = await liveThroughCache({ viewers: VIEWERS, seconds: SECONDS, segment: SEGMENT, dataDir });
    const figures = `${JSON.stringify({ ...r, originSegmentHits: undefined, errors: r.errors.slice(0, 5), problems: r.problems.slice(0, 5) })}`;
    assert.deepEqual(r.problems, [], 'every viewer got every segment, equal to the origin file');
    assert.deepEqual(r.errors, []);
    assert.ok(r.segments >= SECONDS / SEGMENT, figures);
    assert.ok(r.segmentsFetched >= VIEWERS * (SECONDS / SEGMENT), figures);
    // O(segments), not O(viewers x segments): proxy_cache_lock lets one request through
    assert.equal(r.maxHitsPerSegment, 1, figures);
    assert.ok(r.originSegmentRequests <= r.segments + 2, figures);
    // The manifest is revalidated about once per max-age (whole seconds at nginx: 1-2 s), not per poll.
    const maxAgeAtEdge = LIVE_MANIFEST_MAX_AGE + 1;
    assert.ok(r.originManifestHits <= SECONDS / LIVE_MANIFEST_MAX_AGE + 5, figures);
    assert.ok(r.originManifestHits >= SECONDS / maxAgeAtEdge - 4, `revalidated every ${maxAgeAtEdge} s or sooner: ${figures}`);
    assert.ok(r.manifestPolls >= 10 * r.originManifestHits, figures);
    assert.ok(r.stalenessP95 <= maxAgeAtEdge + SEGMENT / 2 + 0.5, `manifest staleness: ${figures}`);
    assert.ok(r.latencyP95 <= r.targetLatency, `latency to the live edge: ${figures}`);
  } finally {
    fs.rmSync(dataDir, { recursive: true, force: true });
  }
});
