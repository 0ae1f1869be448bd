// Module worker of RigLoader: decodes rig JSON off the main thread and transfers the arrays back.
// Protocol: in {id, bytes: ArrayBuffer, limits: DecoderLimits}; out {id, segment} or {id, error: {name,message,code,path}}.
import { decodeToPlain, transferList, describeError } from './decode-core.js';

self.onmessage = async (event) => {
  const { id, bytes, limits } = event.data || {};
  try {
    const segment = await decodeToPlain(new Uint8Array(bytes), limits || {});
    self.postMessage({ id, segment }, transferList(segment));
  } catch (err) {
    self.postMessage({ id, error: describeError(err) });
  }
};
self.postMessage({ ready: true });
