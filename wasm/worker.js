// rigstream/worker — the module worker of browsers and bundlers (createWorkerDecoder starts it).
// It has no top-level await and no dynamic import, so bundlers can emit it in any worker format.
// Protocol: worker-serve.js.
import { serve } from './worker-serve.js';

const onMessage = serve((reply, transfer) => self.postMessage(reply, transfer));
self.addEventListener('message', (event) => onMessage(event.data));
