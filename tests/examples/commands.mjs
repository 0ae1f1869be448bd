// Running the tools the example harness needs (npm, the bundlers, the native CLI) with a time
// limit, keeping their output for the report.
import { spawn } from 'node:child_process';

/** The last `count` non-empty lines of a command's output, indented for the report. */
export function tail(text, count = 25) {
  const lines = String(text).split('\n').map((line) => line.trimEnd()).filter(Boolean);
  const kept = lines.slice(-count);
  return (lines.length > count ? [`… ${lines.length - count} lines before`] : []).concat(kept);
}

// npm run from inside `npm test` would hand its own package's settings to the child npm; the
// examples are separate packages.
function childEnv(extra) {
  const env = { ...process.env, ...extra };
  for (const key of Object.keys(env)) {
    if (/^npm_(package|lifecycle)_/.test(key) || key === 'npm_config_local_prefix') delete env[key];
  }
  return env;
}

/**
 * Runs `command args` in `cwd`; resolves to {ok, code, output (stdout and stderr), stdout, seconds}
 * (never rejects).
 * The command is killed (its whole process group) after `timeoutMs`.
 */
export function run(command, args, { cwd, timeoutMs = 180000, env } = {}) {
  const started = Date.now();
  return new Promise((resolve) => {
    const child = spawn(command, args, { cwd, env: childEnv(env), detached: true, stdio: ['ignore', 'pipe', 'pipe'] });
    let output = '', stdout = '';
    child.stdout.on('data', (chunk) => { output += chunk; stdout += chunk; });
    child.stderr.on('data', (chunk) => { output += chunk; });
    const timer = setTimeout(() => {
      output += `\n(killed after ${timeoutMs / 1000} s)`;
      killGroup(child);
    }, timeoutMs);
    const finish = (code, error) => {
      clearTimeout(timer);
      if (error) output += `\n${error.message}`;
      resolve({ ok: code === 0, code, output, stdout, seconds: (Date.now() - started) / 1000 });
    };
    child.on('error', (error) => finish(-1, error));
    child.on('close', (code) => finish(code));
  });
}

/** Starts a long-running command (a dev server); the caller stops it with killGroup(child). */
export function start(command, args, { cwd, env } = {}) {
  const child = spawn(command, args, { cwd, env: childEnv(env), detached: true, stdio: ['ignore', 'pipe', 'pipe'] });
  child.output = '';
  child.stdout.on('data', (chunk) => { child.output += chunk; });
  child.stderr.on('data', (chunk) => { child.output += chunk; });
  child.on('error', (error) => { child.output += `\n${error.message}`; });
  return child;
}

/** Ends a child we started and everything it started (it leads its own process group). */
export function killGroup(child) {
  if (child.exitCode !== null || child.signalCode !== null) return;
  try {
    process.kill(-child.pid, 'SIGTERM');
  } catch {
    // already gone
  }
}
