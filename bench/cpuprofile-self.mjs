// Reads a `node --cpu-prof` profile (a tool, not a test): self time per function, the largest
// first, and the time of the decode split into parts (zfp, the JSON pass, base64, payload cut,
// memory, JS glue) by function name. Only samples under the package's decode() count for the
// split, so a benchmark's own work around it does not.
//
// Usage: node bench/cpuprofile-self.mjs FILE.cpuprofile [--top N]
// (the module needs a names section: tools/build-wasm.sh --profiling, bench/README-wasm.md)
import { readFileSync } from 'node:fs';

const args = process.argv.slice(2);
const top = args.includes('--top') ? Number(args[args.indexOf('--top') + 1]) : 25;
const profile = JSON.parse(readFileSync(args[0], 'utf8'));
const nodes = new Map(profile.nodes.map((node) => [node.id, node]));
const parents = new Map();
for (const node of profile.nodes) for (const child of node.children || []) parents.set(child, node.id);
const nameOf = (node) => node.callFrame.functionName || '(anonymous)';
const fileOf = (node) => node.callFrame.url.split('/').pop();

// Parts of a decode, by function name; the first match wins.
const PARTS = [
  ['zfp', /zfp::|decode_int|decode_ints|BlockDecoder|decode_blocks/],
  ['JSON stage 1 (simdjson)', /stage1|structural_indexer/],
  ['base64', /base64|sextet/],
  ['payload cut', /PayloadCut|plain_end|string_end/],
  ['memcpy, memset, malloc', /memcpy|memset|memmove|malloc|free|sbrk|operator new|operator delete/],
];

const underDecode = new Map();
function isUnderDecode(id) {
  if (!underDecode.has(id)) {
    const node = nodes.get(id);
    const own = nameOf(node) === 'decode' && fileOf(node) === 'core.js';
    underDecode.set(id, own || (parents.has(id) && isUnderDecode(parents.get(id))));
  }
  return underDecode.get(id);
}

function partOf(node) {
  const name = nameOf(node);
  const part = PARTS.find(([, pattern]) => pattern.test(name));
  if (part) return part[0];
  return /\.m?js$/.test(fileOf(node)) || name === '(garbage collector)' ? 'JS glue and GC' : 'other WASM (JSON walk, checks, ...)';
}

const self = new Map(), parts = new Map();
let total = 0, decodeTotal = 0;
profile.samples.forEach((id, i) => {
  const node = nodes.get(id), dt = profile.timeDeltas[i] || 0;
  const key = `${nameOf(node)}  ${fileOf(node)}`;
  self.set(key, (self.get(key) || 0) + dt);
  total += dt;
  if (isUnderDecode(id)) {
    parts.set(partOf(node), (parts.get(partOf(node)) || 0) + dt);
    decodeTotal += dt;
  }
});

const percent = (t, of) => `${((100 * t) / of).toFixed(1).padStart(5)} %`;
console.log(`self time, ${(total / 1000).toFixed(0)} ms in all:`);
for (const [key, t] of [...self].sort((a, b) => b[1] - a[1]).slice(0, top)) {
  console.log(`${(t / 1000).toFixed(1).padStart(9)} ms ${percent(t, total)}  ${key.slice(0, 150)}`);
}
console.log(`\nunder decode(), ${(decodeTotal / 1000).toFixed(0)} ms:`);
for (const [part, t] of [...parts].sort((a, b) => b[1] - a[1])) console.log(`${percent(t, decodeTotal)}  ${part}`);
