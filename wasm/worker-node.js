// rigstream/worker under Node.js: the same protocol (worker-serve.js) over worker_threads.
import { parentPort } from 'node:worker_threads';
import { serve } from './worker-serve.js';

if (parentPort) parentPort.on('message', serve((reply, transfer) => parentPort.postMessage(reply, transfer)));
