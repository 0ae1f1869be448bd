// Child processes of the rigstream server (the live simulator, the folder watcher): started with
// the server, their stderr reported line by line, restarted with back-off when they die (if asked
// to, a bounded number of times in a row), and stopped with SIGTERM (then SIGKILL) when the
// server exits.
import { spawn } from 'node:child_process';

const RESTART_DELAYS_MS = [500, 1000, 2000, 5000, 10000, 30000];
const STABLE_MS = 60000;          // a child that ran this long starts the back-off from the top
const KILL_AFTER_MS = 3000;       // SIGTERM first: the watcher writes its final manifest then

/**
 * Runs `command args` under supervision.
 * @param options {name: label in messages, command, args (an array, or a function giving the
 *   arguments of each start), report(line): where messages go,
 *   restart: restart after an unexpected exit (default false), maxRestarts: give up after this
 *   many restarts in a row without a stable run (default unbounded), delaysMs: back-off steps
 *   (default RESTART_DELAYS_MS), onExit({code, signal, expected}), onGiveUp(): after an
 *   unexpected exit that is not restarted, onSpawn(child)}
 * @returns {stop(): Promise (resolves once the child has exited), kill(): SIGTERM without waiting,
 *   running, lastLines(): the last stderr lines, child}
 */
export function superviseChild(options) {
  const { name, command, report } = options;
  const delays = options.delaysMs ?? RESTART_DELAYS_MS;
  const maxRestarts = options.maxRestarts ?? Infinity;
  const tail = [];
  let child = null;
  let stopping = false;
  let failures = 0;
  let restartTimer = null;
  let exited = Promise.resolve();

  function start() {
    const startedAt = Date.now();
    const args = typeof options.args === 'function' ? options.args() : options.args;
    const proc = spawn(command, args, { stdio: ['ignore', 'ignore', 'pipe'] });
    child = proc;
    let resolveExit;
    exited = new Promise((resolve) => { resolveExit = resolve; });
    forwardLines(proc.stderr, (line) => {
      tail.push(line);
      if (tail.length > 20) tail.shift();
      report(`${name}: ${line}`);
    });
    proc.on('error', (err) => report(`${name}: cannot start ${command}: ${err.message}`));
    proc.on('close', (code, signal) => {
      child = null;
      resolveExit();
      const expected = stopping;
      options.onExit?.({ code, signal, expected });
      if (expected) return;
      // 2 is a usage error (e.g. a CLI without this command): starting it again cannot help.
      if (!options.restart || code === 2 || code === 0) {
        report(`${name} exited (${signal || `status ${code}`})${code === 2 ? ': usage error, not restarted' : ''}`);
        options.onGiveUp?.();
        return;
      }
      if (Date.now() - startedAt > STABLE_MS) failures = 0;
      if (failures >= maxRestarts) {
        report(`${name} exited (${signal || `status ${code}`}); not restarted again after ${failures} restarts in a row`);
        options.onGiveUp?.();
        return;
      }
      const delay = delays[Math.min(failures++, delays.length - 1)];
      report(`${name} exited (${signal || `status ${code}`}); restarting in ${delay / 1000} s`);
      restartTimer = setTimeout(() => { restartTimer = null; if (!stopping) start(); }, delay);
    });
    options.onSpawn?.(proc);
  }

  async function stop() {
    stopping = true;
    clearTimeout(restartTimer);
    const proc = child;
    if (!proc) return;
    proc.kill('SIGTERM');
    const killer = setTimeout(() => proc.kill('SIGKILL'), KILL_AFTER_MS);
    await exited;
    clearTimeout(killer);
  }

  // Synchronous last resort for process 'exit' handlers, which cannot wait for the child.
  function kill() {
    stopping = true;
    clearTimeout(restartTimer);
    if (child) child.kill('SIGTERM');
  }

  start();
  return {
    stop,
    kill,
    get running() { return child !== null; },
    get child() { return child; },
    lastLines: () => tail.slice(),
  };
}

/** Calls `onLine` for every complete line of a readable stream (a last unterminated one too). */
export function forwardLines(stream, onLine) {
  let rest = '';
  stream.setEncoding('utf8');
  stream.on('data', (chunk) => {
    rest += chunk;
    const lines = rest.split('\n');
    rest = lines.pop();
    if (rest.length > 65536) { lines.push(rest); rest = ''; }   // a child that never ends a line
    for (const line of lines) if (line.trim()) onLine(line.trimEnd());
  });
  stream.on('end', () => { if (rest.trim()) onLine(rest.trimEnd()); });
}
