// The worker side of the package's one worker protocol (pool.js is the other side). Messages,
// one reply per request, matched by `id`:
//   { id, op: 'init', module, variant, options } -> { id, ok: true, result: { variant } }
//       module: the WebAssembly.Module compiled by the main thread (so the worker never fetches
//       or embeds the .wasm and works wherever the main thread could load it); must come first.
//   { id, op: 'decode', input, options, spares, returnInput } -> { id, ok: true, result: PackedSegmentArrays, input }
//       options: decoder.decode()'s ({ fields, rigs, partial }; omitted = defaults)
//       returnInput: the input's ArrayBuffer (or the buffer of the view) was transferred: once
//       its bytes are in WASM memory it goes back in the reply's `input` (transferred), so that
//       the thread that allocated it frees it (in Chromium that made two workers decode a match
//       6-10 % faster: bench/README-wasm.md, "Two workers on two cores").
//       spares: optional ArrayBuffers of earlier replies that the caller released (transferred);
//       the worker keeps a few (spare-buffers.js) and writes later replies into them.
//       result: the segment's SegmentArrays in the flat form of packed.js (its one buffer, which
//       is transferred, plus the header and the C rig table as numbers, the version and the rig
//       text), made without Segment or Rig objects; pool.js unpacks it.
//       Nothing but those spares stays allocated in the worker after a reply and no float is
//       copied on the way back.
//   any failure                                  -> { id, ok: false, error: { name, code, path, detail, message }, input }
//       input: as above, when returnInput was set
import { createDecoderFromModule, decodePacked } from './core.js';

/** A structured-clone-safe description of an error (pool.js revives it). */
export function describeError(error) {
  return {
    name: error && error.name ? String(error.name) : 'Error',
    code: error && error.code !== undefined ? String(error.code) : undefined,
    path: error && error.path !== undefined ? String(error.path) : undefined,
    detail: error && error.detail !== undefined ? String(error.detail) : undefined,
    message: error && error.message ? String(error.message) : String(error),
  };
}

// The ArrayBuffer of a decode input that can go back, or null (a string, a shared buffer).
function inputBuffer(input) {
  const buffer = input instanceof ArrayBuffer ? input : ArrayBuffer.isView(input) ? input.buffer : null;
  return buffer instanceof ArrayBuffer && buffer.byteLength > 0 ? buffer : null;
}

/** Returns the message handler of a worker whose replies go through post(reply, transfer). */
export function serve(post) {
  let decoderPromise = null;
  async function handle(message) {
    if (message.op === 'init') {
      if (decoderPromise) throw new Error('rigstream worker: init was already sent');
      decoderPromise = createDecoderFromModule(message.module, message.variant, message.options || {});
      const decoder = await decoderPromise;
      return { result: { variant: decoder.variant }, transfer: [] };
    }
    if (message.op === 'decode') {
      if (!decoderPromise) throw new Error('rigstream worker: send init before decode');
      const decoder = await decoderPromise;
      if (Array.isArray(message.spares)) for (const buffer of message.spares) decoder.release(buffer);
      const result = decodePacked(decoder, message.input, message.options);
      return { result, transfer: [result.buffer] };
    }
    throw new Error(`rigstream worker: unknown op ${JSON.stringify(message && message.op)}`);
  }
  return async (message) => {
    let reply, transfer;
    try {
      const handled = await handle(message);
      reply = { id: message.id, ok: true, result: handled.result };
      transfer = handled.transfer;
    } catch (error) {
      reply = { id: message && message.id, ok: false, error: describeError(error) };
      transfer = [];
    }
    // Decoded or refused, the bytes are no longer needed here.
    const input = message && message.returnInput ? inputBuffer(message.input) : null;
    if (input) {
      reply.input = input;
      transfer.push(input);
    }
    post(reply, transfer);
  };
}
