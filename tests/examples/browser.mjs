// Opens an example app in Debian's headless Chromium and collects what it reports
// (window.exampleResult / window.exampleError) and everything that went wrong on the way: page
// errors, console errors (page and workers), failed requests and HTTP errors.
import fs from 'node:fs';
import { chromium } from 'playwright-core';
import { CHROMIUM_ARGS } from '../browser/support.mjs';

const EXECUTABLE = process.env.RIGSTREAM_CHROMIUM || '/usr/bin/chromium';
const RESULT_TIMEOUT_MS = 60000;
// A page that has reported a problem and then shows no progress for this long has given up.
const QUIET_AFTER_PROBLEM_MS = 15000;

function watchProblems(context) {
  const problems = [];
  context.on('weberror', (error) => problems.push(`page error: ${error.error().message}`));
  context.on('console', (message) => {
    if (message.type() !== 'error') return;
    const where = message.worker() ? `worker ${message.worker().url()}` : 'console';
    problems.push(`${where}: ${message.text()}`);
  });
  // Chromium reports some fetches whose 200 response and body the page did receive as
  // net::ERR_ABORTED (seen on the player's segment fetches, at random): not failures. An HTTP
  // error is reported once, as such.
  const answered = new WeakSet();
  context.on('response', (response) => {
    if (response.status() >= 400) problems.push(`HTTP ${response.status()}: ${response.url()}`);
    answered.add(response.request());
  });
  context.on('requestfailed', (request) => {
    const reason = request.failure()?.errorText;
    if (reason === 'net::ERR_ABORTED' && answered.has(request)) return;
    problems.push(`request failed: ${request.url()} (${reason})`);
  });
  return problems;
}

// What the page has reported so far; null while it is navigating (a dev server may reload it).
async function readReport(page) {
  try {
    return await page.evaluate(() => ({
      result: window.exampleResult ?? null,
      error: window.exampleError ?? null,
      status: document.querySelector('#status')?.textContent ?? '',
    }));
  } catch {
    return null;
  }
}

async function waitForReport(page, problems) {
  const started = Date.now();
  let last = { status: '', problems: 0, at: started };
  for (;;) {
    const report = await readReport(page);
    if (report && (report.result || report.error)) return { ...report, timedOut: false };
    const now = Date.now();
    if (report && (report.status !== last.status || problems.length !== last.problems)) {
      last = { status: report.status, problems: problems.length, at: now };
    }
    const gaveUp = problems.length && now - last.at > QUIET_AFTER_PROBLEM_MS;
    if (gaveUp || now - started > RESULT_TIMEOUT_MS) {
      return { result: null, error: null, status: report?.status ?? last.status, timedOut: true, seconds: (now - started) / 1000 };
    }
    await new Promise((resolve) => setTimeout(resolve, 250));
  }
}

/** Debian's Chromium, headless. Playwright gives every launch a fresh temporary profile
 *  (--user-data-dir); a persistent profile made Chromium report finished fetches as
 *  net::ERR_ABORTED. */
export async function launchBrowser() {
  if (!fs.existsSync(EXECUTABLE)) throw new Error(`${EXECUTABLE} not found: install Debian's chromium (tools/setup.sh)`);
  return chromium.launch({ executablePath: EXECUTABLE, headless: true, args: [...CHROMIUM_ARGS, '--disable-quic'] });
}

/**
 * Loads `url` in a new browser context (no cache or storage shared with other pages) and waits
 * (bounded) for the app's report. Resolves to {result, error, status, timedOut, problems[]}.
 */
export async function openExample(browser, url) {
  const context = await browser.newContext({ viewport: { width: 800, height: 500 } });
  try {
    const problems = watchProblems(context);
    const page = await context.newPage();
    try {
      await page.goto(url, { timeout: 30000 });
    } catch (error) {
      problems.push(`navigation: ${error.message.split('\n')[0]}`);
    }
    const report = await waitForReport(page, problems);
    await new Promise((resolve) => setTimeout(resolve, 300));  // late errors of the same run
    return { ...report, problems: [...problems] };
  } finally {
    await context.close();
  }
}
