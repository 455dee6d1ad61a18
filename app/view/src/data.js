// The run's data as `pointguard view` embeds it: a JSON description and one base64 block of
// little-endian typed arrays (meta.arrays names each one's type, byte offset and length).

const kTypes = { f32: Float32Array, i16: Int16Array, u8: Uint8Array };

async function decodeBase64(text) {
  // fetch() of a data: URL decodes natively, far faster than atob() and a copy loop.
  try {
    const response = await fetch('data:application/octet-stream;base64,' + text);
    return new Uint8Array(await response.arrayBuffer());
  } catch (error) {
    const binary = atob(text);
    const bytes = new Uint8Array(binary.length);
    for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
    return bytes;
  }
}

export async function loadRun(doc) {
  const meta = JSON.parse(doc.getElementById('pointguard-meta').textContent);
  const bytes = await decodeBase64(doc.getElementById('pointguard-data').textContent.trim());
  const arrays = {};
  for (const [name, spec] of Object.entries(meta.arrays)) {
    const Type = kTypes[spec.type];
    if (!Type) throw new Error(`view data: array '${name}' has unknown type '${spec.type}'`);
    if (spec.offset % Type.BYTES_PER_ELEMENT !== 0 || spec.offset + spec.length * Type.BYTES_PER_ELEMENT > bytes.length) {
      throw new Error(`view data: array '${name}' (offset ${spec.offset}, length ${spec.length}) is outside the data`);
    }
    arrays[name] = new Type(bytes.buffer, bytes.byteOffset + spec.offset, spec.length);
  }
  return { meta, arrays };
}

// The tick shown at time t [s]: the last one at or before t (binary search; t is sorted). Times
// are float32: 1 us of slack keeps a tick's own time, printed in decimal, on that tick.
export function tickAt(times, time) {
  const t = time + 1e-6;
  let lo = 0;
  let hi = times.length - 1;
  if (!(t > times[0])) return 0;
  if (t >= times[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid;
    else hi = mid;
  }
  return lo;
}
