#!/usr/bin/env node
// Takes docs/dashboard.png: the dashboard on the recorded example (examples/data/recorded/; when
// absent, the same match simulated by the native CLI into a temp folder) 40 s in, two players
// selected (speed chart, trails) and the home team's heatmap.
// Usage: node tests/browser/dashboard-screenshot.mjs [OUT.png]
import fs from 'node:fs';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { root, cli, tempDir, startServer, launchBrowser } from './support.mjs';

const out = path.resolve(process.argv[2] || path.join(root, 'docs', 'dashboard.png'));
let dataDir = path.join(root, 'examples', 'data');
if (!fs.existsSync(path.join(dataDir, 'recorded', 'manifest.json'))) {
  dataDir = tempDir();
  const r = spawnSync(cli, ['simulate', '--seed', '1', '--seconds', '60', '--segment', '1', '--out', path.join(dataDir, 'recorded')], { stdio: 'inherit' });
  if (r.status !== 0) throw new Error(`rigstream simulate failed (${r.status})`);
}
const srv = await startServer(dataDir);
const browser = await launchBrowser();
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 760 } });
  await page.goto(`${srv.base}/dashboard?src=/examples/data/recorded/manifest.json&paused`);
  await page.waitForFunction(() => window.rigstreamDashboard, null, { timeout: 30000 });
  if (!(await page.evaluate(() => window.rigstreamDashboard.ready))) throw new Error('the dashboard did not load');
  await page.waitForFunction(() => window.rigstreamDashboard.state().complete, null, { timeout: 60000 });
  await page.evaluate(() => {
    const d = window.rigstreamDashboard.dashboard;
    d.seek(40 * 30);
    const rows = d.state().rigs.filter((r) => r.type !== 'ball').sort((a, b) => b.distance - a.distance);
    d.select(rows[0].id);
    d.select(rows.find((r) => r.team !== rows[0].team).id, true);
    d.setHeatmap(rows[0].team);
  });
  await page.waitForTimeout(500);
  await page.screenshot({ path: out });
  console.log(`wrote ${out}`);
} finally {
  await browser.close();
  await srv.close();
}
