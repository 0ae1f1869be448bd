// The /dashboard page under the viewer's strict CSP: on a simulated match (the example match's
// command, `rigstream simulate --seed 1 --segment 1`, shorter), its table and state at segment ends
// equal what the native `rigstream metrics` prints over the same first segments, its heatmap equals
// the CLI's grid; on a live stream it keeps updating, notices a stall and a restart, and ends;
// and it follows the real `npm start` server's simulated live game.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { cli, root, tempDir, writeManifest, startServer, launchBrowser } from './support.mjs';

const SECONDS = 20;
let srv, browser, data, files;

function metricsCli(paths, extra = []) {
  const r = spawnSync(cli, ['metrics', ...extra, ...paths], { encoding: 'utf8', maxBuffer: 1 << 26 });
  assert.equal(r.status, 0, r.stderr);
  return JSON.parse(r.stdout);
}

before(async () => {
  data = tempDir();
  const r = spawnSync(cli, ['simulate', '--seed', '1', '--seconds', String(SECONDS), '--segment', '1', '--out', path.join(data, 'match')], { encoding: 'utf8' });
  assert.equal(r.status, 0, r.stderr);
  files = fs.readdirSync(path.join(data, 'match')).filter((f) => f.startsWith('seg-')).sort().map((f) => path.join(data, 'match', f));
  assert.equal(files.length, SECONDS);
  srv = await startServer(data);   // the default CSP: the viewer's
  browser = await launchBrowser();
});
after(async () => { await browser?.close(); await srv?.close(); });

async function openDashboard(src, query = '') {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  page.problems = [];
  page.on('pageerror', (e) => page.problems.push(`pageerror: ${e.message}`));
  page.on('console', (m) => { if (m.type() === 'error') page.problems.push(`console: ${m.text()}`); });
  await page.addInitScript(() => {
    window.__violations = [];
    document.addEventListener('securitypolicyviolation', (e) => window.__violations.push(`${e.violatedDirective} ${e.blockedURI}`));
  });
  const response = await page.goto(`${srv.base}/dashboard?src=${encodeURIComponent(src)}${query ? `&${query}` : ''}`);
  assert.equal(response.headers()['content-security-policy'], "script-src 'self' 'wasm-unsafe-eval'");
  await page.waitForFunction(() => window.rigstreamDashboard, null, { timeout: 30000 });
  assert.equal(await page.evaluate(() => window.rigstreamDashboard.ready), true, 'the source loaded');
  return page;
}

// The state's row of a rig next to the CLI's: every figure the table shows, to the last bit.
function expectedRow(rig) {
  return { id: rig.id, team: rig.team, type: rig.type, distance: rig.distance, speed: rig.speed, topSpeed: rig.topSpeed,
    sprints: rig.sprints, highSpeedDistance: rig.bands.run + rig.bands.sprint, accelerations: rig.accelerations,
    decelerations: rig.decelerations, lastFrame: rig.lastFrame };
}

test('recorded: the table and state equal rigstream metrics at every segment end sampled', async () => {
  const page = await openDashboard('/examples/data/match/manifest.json', 'paused');
  await page.waitForFunction(() => window.rigstreamDashboard.state().complete, null, { timeout: 60000 });
  for (const k of [0, 6, SECONDS - 1]) {
    const state = await page.evaluate((frame) => { const d = window.rigstreamDashboard.dashboard; d.seek(frame); return d.state(); }, (k + 1) * 30 - 1);
    const cli = metricsCli(files.slice(0, k + 1));
    assert.equal(state.figuresFrame, (k + 1) * 30 - 1);
    const byId = (a, b) => a.id.localeCompare(b.id);
    assert.deepEqual(state.rigs.map(({ id, team, type, distance, speed, topSpeed, sprints, highSpeedDistance, accelerations, decelerations, lastFrame }) =>
      ({ id, team, type, distance, speed, topSpeed, sprints, highSpeedDistance, accelerations, decelerations, lastFrame })).sort(byId),
    cli.rigs.map(expectedRow).sort(byId), `rigs after ${k + 1} segments`);
    assert.deepEqual(state.teams.map((t) => [t.id, t.players, t.centroidX, t.centroidZ, t.width, t.depth, t.meanDistance]),
      cli.teams.map((t) => [t.id, t.players, t.centroid[0], t.centroid[1], t.width, t.depth, t.meanDistance]), `teams after ${k + 1} segments`);
  }
  // The table shows those numbers, sorted by distance; a click on "top" sorts by top speed.
  const last = metricsCli(files);
  const players = last.rigs.filter((r) => r.type !== 'ball');
  const rows = () => page.$$eval('.rsd-table tbody tr', (trs) => trs.map((tr) => [...tr.cells].map((td) => td.textContent)));
  let shown = await rows();
  assert.equal(shown.length, players.length);
  const farthest = [...players].sort((a, b) => b.distance - a.distance)[0];
  assert.deepEqual(shown[0].slice(0, 3), [farthest.id, farthest.team, farthest.distance.toFixed(0)]);
  await page.click('.rsd-table th[data-key="topSpeed"]');
  shown = await rows();
  const fastest = [...players].sort((a, b) => b.topSpeed - a.topSpeed)[0];
  assert.equal(shown[0][0], fastest.id);
  assert.equal(shown[0][4], fastest.topSpeed.toFixed(1));
  assert.deepEqual(await page.evaluate(() => window.__violations), []);
  assert.deepEqual(page.problems, []);
  await page.close();
});

test('recorded: selection drives the chart, the 3D link and the heatmap (equal to the CLI grid)', async () => {
  const page = await openDashboard('/examples/data/match/manifest.json', 'paused');
  await page.waitForFunction(() => window.rigstreamDashboard.state().complete, null, { timeout: 60000 });
  await page.evaluate(() => window.rigstreamDashboard.dashboard.seek(10 * 30 - 1));
  await page.click('.rsd-table tbody tr[data-id="home-7"]');
  await page.click('.rsd-table tbody tr[data-id="away-2"]', { modifiers: ['Shift'] });
  const state = await page.evaluate(() => window.rigstreamDashboard.state());
  assert.deepEqual(state.selected, ['home-7', 'away-2']);
  const href = await page.getAttribute('.rsd-3d', 'href');
  const link = new URL(href, srv.base);
  assert.equal(link.pathname, '/');
  assert.equal(link.searchParams.get('follow'), 'home-7');
  assert.equal(link.searchParams.get('src'), '/examples/data/match/manifest.json');
  // The chart: one series per selected player, the core's speed at every frame up to the figures.
  const legend = await page.$$eval('.rsd-chart .u-legend .u-series', (els) => els.map((e) => e.textContent));
  assert.ok(legend.some((t) => t.includes('home-7')) && legend.some((t) => t.includes('away-2')), legend.join('|'));
  const series = await page.evaluate(() => window.rigstreamDashboard.dashboard.feed.speedSeries(['home-7'], 10 * 30 - 1));
  assert.equal(series[0].length, 300);
  assert.equal(series[0][299], 299 / 30);
  const cli = metricsCli(files.slice(0, 10));
  assert.equal(series[1][299], cli.rigs.find((r) => r.id === 'home-7').speed, 'the last point is the table\'s speed');
  assert.equal(series[1][269], metricsCli(files.slice(0, 9)).rigs.find((r) => r.id === 'home-7').speed);
  assert.ok(series[1].slice(1).every((v) => v === null || (v >= 0 && v < 12)));
  // Heatmap of one rig: the CLI's grid with the dashboard's defaults (2 m cells bounded to the pitch).
  await page.selectOption('.rsd-heatmap', 'home-7');
  const grid = await page.evaluate(() => { const h = window.rigstreamDashboard.dashboard.feed.heatmap('home-7'); return { ...h, seconds: [...h.seconds] }; });
  const expected = metricsCli(files, ['--cell', '2', '--heatmap-bounds', '-62.5,-44,62.5,44', '--heatmap', 'home-7']).heatmap;
  assert.deepEqual([grid.cell, grid.min, grid.nx, grid.nz], [expected.cell, expected.min, expected.nx, expected.nz]);
  assert.deepEqual(grid.seconds, expected.seconds.flat());
  assert.equal((await page.evaluate(() => window.rigstreamDashboard.state())).heatmap, 'home-7');
  // A team's heatmap is the sum over its players.
  const team = await page.evaluate(() => { const h = window.rigstreamDashboard.dashboard.feed.heatmap('home'); return h.seconds.reduce((a, b) => a + b, 0); });
  const homePlayers = metricsCli(files).rigs.filter((r) => r.team === 'home');
  assert.ok(Math.abs(team - homePlayers.reduce((a, r) => a + r.seconds, 0)) < 1e-6, 'team heatmap holds every home second');
  // The link opens the viewer following that player; the viewer links back to the dashboard.
  const viewer = await browser.newPage({ viewport: { width: 800, height: 500 } });
  await viewer.goto(new URL(`${href}&quality=low`, srv.base).href);
  await viewer.waitForFunction(() => window.rigstreamViewer && window.rigstreamViewer.ready);
  await viewer.evaluate(() => window.rigstreamViewer.ready);
  assert.equal(await viewer.$eval('#camera-mode', (s) => s.value), 'home-7', 'the viewer follows the selected player');
  assert.equal(await viewer.getAttribute('#dashboard-link', 'href'), `/dashboard?src=${encodeURIComponent('/examples/data/match/manifest.json')}`);
  await viewer.close();
  // Playing moves the playhead; the figures follow.
  await page.evaluate(() => window.rigstreamDashboard.dashboard.play());
  await page.waitForFunction(() => window.rigstreamDashboard.state().figuresFrame >= 11 * 30 - 1, null, { timeout: 20000 });
  assert.deepEqual(page.problems, []);
  await page.close();
});

test('live: keeps updating with the stream, shows a stall, follows a restart, ends', async () => {
  const dir = path.join(data, 'live');
  fs.mkdirSync(dir, { recursive: true });
  let published = 0;
  const entries = [];
  const publish = (count, { endList = false, restart = false } = {}) => {
    if (restart) { entries.length = 0; published = 0; }
    for (; published < count; published++) {
      const name = `${restart ? 'r' : ''}seg-${String(published).padStart(5, '0')}.json`;
      fs.copyFileSync(files[published], path.join(dir, name));
      entries.push({ uri: name, startFrame: published * 30, endFrame: published * 30 + 29 });
    }
    writeManifest(path.join(dir, 'manifest.json'), { version: 1, type: 'live', fps: 30, endList, targetLatency: 2, segments: entries });
  };
  publish(3);
  const page = await openDashboard('/examples/data/live/manifest.json', 'stalled=2');
  let timer = setInterval(() => { if (published < 12) publish(published + 1); }, 1000);
  try {
    await page.waitForFunction(() => window.rigstreamDashboard.state().live.live, null, { timeout: 20000 });
    await page.waitForFunction(() => window.rigstreamDashboard.state().figuresFrame >= 6 * 30 - 1, null, { timeout: 30000 });
    const early = await page.evaluate(() => window.rigstreamDashboard.state());
    assert.equal(early.live.stalled, false);
    assert.match(await page.textContent('.rsd-live'), /^LIVE/);
    await page.waitForFunction(() => window.rigstreamDashboard.state().figuresFrame >= 10 * 30 - 1, null, { timeout: 30000 });
    const later = await page.evaluate(() => window.rigstreamDashboard.state());
    const distance = (s) => s.rigs.reduce((a, r) => a + r.distance, 0);
    assert.ok(distance(later) > distance(early), 'the figures keep growing with the stream');
    assert.ok(later.live.latency < 6, `latency ${later.live.latency} s to the live edge`);
    const cli = metricsCli(files.slice(0, later.figuresFrame / 30 + 1 | 0));
    assert.deepEqual(Object.fromEntries(later.rigs.map((r) => [r.id, r.distance])), Object.fromEntries(cli.rigs.map((r) => [r.id, r.distance])),
      'live figures equal the CLI over the same segments');
    // No new segment for longer than ?stalled=2: the badge says so.
    clearInterval(timer);
    await page.waitForFunction(() => window.rigstreamDashboard.state().live.stalled, null, { timeout: 20000 });
    assert.match(await page.textContent('.rsd-live'), /not updating/);
    // The producer restarts at frame 0: the dashboard drops the old game and follows the new one.
    publish(2, { restart: true });
    timer = setInterval(() => { if (published < 5) publish(published + 1); }, 1000);
    await page.waitForFunction(() => { const s = window.rigstreamDashboard.state(); return s.endFrame !== null && s.endFrame < 6 * 30 && !s.live.stalled; }, null, { timeout: 20000 });
    assert.ok((await page.evaluate(() => window.rigstreamDashboard.state())).errors.some((e) => /started again/.test(e.message)));
    await page.waitForFunction(() => window.rigstreamDashboard.state().endFrame >= 4 * 30 - 1, null, { timeout: 20000 });
    clearInterval(timer);
    publish(5, { endList: true });
    await page.waitForFunction(() => window.rigstreamDashboard.state().live.ended, null, { timeout: 20000 });
    assert.match(await page.textContent('.rsd-live'), /ENDED/);
    assert.deepEqual(await page.evaluate(() => window.__violations), []);
    assert.deepEqual(page.problems, []);
  } finally {
    clearInterval(timer);
    await page.close();
  }
});

test('the live game of the npm start server (its simulator, supervised) plays in the dashboard', async () => {
  const { spawn } = await import('node:child_process');
  const liveData = tempDir();
  const child = spawn(process.execPath, [path.join(root, 'web', 'server', 'main.mjs'), '--port', '0', '--data', liveData, '--cli', cli],
    { stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '';
  child.stdout.on('data', (chunk) => { out += chunk; });
  child.stderr.on('data', (chunk) => { out += chunk; });
  try {
    const deadline = Date.now() + 30000;
    let base = null;
    while (!base && Date.now() < deadline) {
      base = /(http:\/\/127\.0\.0\.1:\d+)\//.exec(out)?.[1] ?? null;
      await new Promise((resolve) => setTimeout(resolve, 100));
    }
    assert.ok(base, `the server did not start: ${out}`);
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    const problems = [];
    page.on('pageerror', (e) => problems.push(e.message));
    // The browser logs the 404s of a manifest not written yet, which the dashboard waits out.
    page.on('console', (m) => { if (m.type() === 'error' && !/status of 404/.test(m.text())) problems.push(m.text()); });
    await page.goto(`${base}/dashboard?src=/examples/data/live/manifest.json`);
    await page.waitForFunction(() => window.rigstreamDashboard && window.rigstreamDashboard.state().figuresFrame !== null, null, { timeout: 30000 });
    const first = await page.evaluate(() => window.rigstreamDashboard.state());
    assert.equal(first.live.live, true);
    assert.equal(first.rigs.filter((r) => r.type !== 'ball').length, 22, 'the simulated match: 22 players and a ball');
    await page.waitForFunction((f) => window.rigstreamDashboard.state().figuresFrame >= f + 60, first.figuresFrame, { timeout: 30000 });
    const later = await page.evaluate(() => window.rigstreamDashboard.state());
    assert.ok(later.live.latency < 6, `latency ${later.live.latency}`);
    assert.match(await page.textContent('.rsd-live'), /^LIVE/);
    assert.deepEqual(problems, []);
    await page.close();
  } finally {
    child.kill('SIGTERM');
    await new Promise((resolve) => child.once('close', resolve));
  }
});
