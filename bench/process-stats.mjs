// What the Node benches measure besides wall time, for bench/pool-decode.mjs, its ceiling worker and
// bench/worker-messaging.mjs. CPU times and faults come from Linux's /proc (NaN elsewhere).
import { readFileSync } from 'node:fs';
import { performance } from 'node:perf_hooks';

const TICKS_PER_SECOND = 100;  // USER_HZ, 100 on every Linux this runs on

// The fields of a /proc stat file from the 3rd (state) on, or null.
function statFields(path) {
  try {
    const stat = readFileSync(path, 'utf8');
    return stat.slice(stat.lastIndexOf(')') + 2).split(' ');
  } catch {
    return null;
  }
}

/** CPU seconds (user + system) of the calling thread so far. */
export function threadSeconds() {
  const fields = statFields('/proc/thread-self/stat');
  return fields ? (Number(fields[11]) + Number(fields[12])) / TICKS_PER_SECOND : NaN;  // utime, stime
}

/** Minor page faults of the whole process so far: fresh memory touched for the first time (each
 *  costs microseconds in a virtual machine). */
export function minorFaults() {
  const fields = statFields('/proc/self/stat');
  return fields ? Number(fields[7]) : NaN;
}

/**
 * Starts measuring; the returned function gives what passed since: `seconds` of wall time, `cpu`
 * seconds of the whole process (worker threads included), `mainCpu` seconds of the calling thread
 * (what a pool leaves on the main thread: file reads, messages, its collector) and minor `faults`.
 */
export function startMeasure() {
  const cpu0 = process.cpuUsage(), main0 = threadSeconds(), faults0 = minorFaults(), t0 = performance.now();
  return () => {
    const seconds = (performance.now() - t0) / 1000;
    const used = process.cpuUsage(cpu0);
    return { seconds, cpu: (used.user + used.system) / 1e6, mainCpu: threadSeconds() - main0, faults: minorFaults() - faults0 };
  };
}

/** Values of a SegmentArrays: every decoder's results are counted with it. */
export const valueCount = (arrays) => arrays.rigs.reduce((sum, rig) =>
  sum + rig.loc.length + rig.boneRot.length + rig.boneOff.length + rig.boneLen.length, 0);
