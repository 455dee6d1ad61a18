// view.html in a real browser (Debian's headless Chromium, driven over the DevTools protocol on
// a pipe: no network, no npm package):
//   - the page loads with no console error or exception, and reports its load time;
//   - at a tick where log.csv's closest pair includes a hand in the yellow or red zone, the
//     screenshot shows that hand's capsule at the pixel where log.csv's hand tip projects, in the
//     zone's colour; at a green tick, in green;
//   - dragging the time slider to the other tick moves the hand there.
// The projection is computed here from the camera the test sets through the URL fragment.
//
// node view_browser_test.mjs --chromium /usr/bin/chromium --run RUN_DIR [--max-load-ms 2000]
//                            [--screenshot OUT.png]
import { spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { inflateSync } from 'node:zlib';

const args = Object.fromEntries(process.argv.slice(2).reduce((pairs, a, i, all) => {
  if (a.startsWith('--')) pairs.push([a.slice(2), all[i + 1] && !all[i + 1].startsWith('--') ? all[i + 1] : 'true']);
  return pairs;
}, []));
const runDir = resolve(args.run);
const maxLoadMs = Number(args['max-load-ms'] || 0);
let passed = 0;
let failed = 0;
function check(ok, what) {
  console.log(`${ok ? 'PASS' : 'FAIL'}: ${what}`);
  if (ok) ++passed; else ++failed;
  return ok;
}

// --- log.csv: the ticks and points the checks use ------------------------------------------
function readLog(path) {
  const lines = readFileSync(path, 'utf8').trim().split('\n');
  const header = lines[0].split(',');
  const col = (name) => {
    const i = header.indexOf(name);
    if (i < 0) throw new Error(`${path}: no column '${name}'`);
    return i;
  };
  const rows = lines.slice(1).map((l) => l.split(','));
  return { rows, col };
}

function chooseTicks(log) {
  const zone = log.col('zone');
  const a = log.col('closest_a');
  const b = log.col('closest_b');
  const t = log.col('t_ns');
  const handOf = (row) => {
    for (const s of [row[a], row[b]]) {
      if (s === 'r_hand') return 'right';
      if (s === 'l_hand') return 'left';
    }
    return null;
  };
  // The middle of the longest stretch with a hand in the closest pair, out of the green zone.
  let best = null;
  let start = -1;
  for (let i = 0; i <= log.rows.length; ++i) {
    const row = log.rows[i];
    const ok = row && row[zone] !== 'green' && handOf(row) !== null &&
      (start < 0 || (row[zone] === log.rows[start][zone] && handOf(row) === handOf(log.rows[start])));
    if (ok && start < 0) start = i;
    if (!ok && start >= 0) {
      if (!best || i - start > best.length) best = { start, length: i - start };
      start = row && row[zone] !== 'green' && handOf(row) !== null ? i : -1;
    }
  }
  if (!best) throw new Error('log.csv has no tick with a hand in a yellow or red closest pair');
  const coloured = best.start + (best.length >> 1);
  const hand = handOf(log.rows[coloured]);
  const green = log.rows.findIndex((row) => row[zone] === 'green');
  if (green < 0) throw new Error('log.csv has no green tick');
  const tip = (i) => ['x', 'y', 'z'].map((axis) => Number(log.rows[i][log.col(`hand_${hand}_${axis}`)]));
  const t0 = BigInt(log.rows[0][t]);
  const time = (i) => Number(BigInt(log.rows[i][t]) - t0) * 1e-9;
  return { hand, ticks: [
    { tick: coloured, zone: log.rows[coloured][zone], tip: tip(coloured), time: time(coloured) },
    { tick: green, zone: 'green', tip: tip(green), time: time(green) },
  ] };
}

// --- the camera the test sets, and its projection (three.js' PerspectiveCamera, z up) -------
const sub = (p, q) => p.map((v, i) => v - q[i]);
const dot = (p, q) => p.reduce((s, v, i) => s + v * q[i], 0);
const cross = (p, q) => [p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]];
const unit = (p) => { const n = Math.hypot(...p); return p.map((v) => v / n); };
function project(camera, p, width, height) {
  const f = unit(sub(camera.target, camera.position));
  const r = unit(cross(f, [0, 0, 1]));
  const u = cross(r, f);
  const v = sub(p, camera.position);
  const depth = dot(v, f);
  const tan = Math.tan((camera.fov * Math.PI) / 360);
  return { x: (dot(v, r) / (depth * tan * (width / height)) + 1) / 2 * width, y: (1 - dot(v, u) / (depth * tan)) / 2 * height,
           depth, pixelsPerMetre: height / 2 / (depth * tan) };
}

// --- PNG (8-bit RGB or RGBA, as Chromium writes) ----------------------------------------------
function decodePng(buffer) {
  let offset = 8;
  let width = 0, height = 0, channels = 0;
  const idat = [];
  while (offset < buffer.length) {
    const length = buffer.readUInt32BE(offset);
    const type = buffer.toString('ascii', offset + 4, offset + 8);
    const data = buffer.subarray(offset + 8, offset + 8 + length);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      if (data[8] !== 8 || data[12] !== 0) throw new Error('PNG: only 8-bit, non-interlaced');
      channels = { 2: 3, 6: 4 }[data[9]];
      if (!channels) throw new Error(`PNG colour type ${data[9]}`);
    } else if (type === 'IDAT') idat.push(data);
    offset += 12 + length;
  }
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  const pixels = Buffer.alloc(height * stride);
  for (let y = 0; y < height; ++y) {
    const filter = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; ++x) {
      const left = x >= channels ? pixels[y * stride + x - channels] : 0;
      const up = y > 0 ? pixels[(y - 1) * stride + x] : 0;
      const upLeft = y > 0 && x >= channels ? pixels[(y - 1) * stride + x - channels] : 0;
      let value = line[x];
      if (filter === 1) value += left;
      else if (filter === 2) value += up;
      else if (filter === 3) value += (left + up) >> 1;
      else if (filter === 4) {
        const p = left + up - upLeft;
        const pa = Math.abs(p - left), pb = Math.abs(p - up), pc = Math.abs(p - upLeft);
        value += pa <= pb && pa <= pc ? left : pb <= pc ? up : upLeft;
      }
      pixels[y * stride + x] = value & 255;
    }
  }
  return { width, height, at: (x, y) => [0, 1, 2].map((c) => pixels[y * stride + x * channels + c]) };
}

// The zone colour class of a pixel by hue (the page's shading changes brightness, not hue).
function colourClass([r, g, b]) {
  const max = Math.max(r, g, b), min = Math.min(r, g, b);
  if (max < 60 || (max - min) / max < 0.45) return 'none';
  let hue;
  if (max === r) hue = (60 * ((g - b) / (max - min)) + 360) % 360;
  else if (max === g) hue = 60 * ((b - r) / (max - min)) + 120;
  else hue = 60 * ((r - g) / (max - min)) + 240;
  if (hue < 22 || hue >= 345) return 'red';
  if (hue >= 35 && hue < 70) return 'yellow';
  if (hue >= 90 && hue < 160) return 'green';
  return 'other';
}
const kClassOfZone = { green: 'green', yellow: 'yellow', orange: 'red' };

// Pixels of each colour class within `radius` of (cx, cy).
function classesAround(png, cx, cy, radius) {
  const counts = { total: 0 };
  for (let y = Math.floor(cy - radius); y <= cy + radius; ++y) {
    for (let x = Math.floor(cx - radius); x <= cx + radius; ++x) {
      if (x < 0 || y < 0 || x >= png.width || y >= png.height || Math.hypot(x - cx, y - cy) > radius) continue;
      const c = colourClass(png.at(x, y));
      counts[c] = (counts[c] || 0) + 1;
      ++counts.total;
    }
  }
  return counts;
}

// --- Chromium over the DevTools protocol on fds 3 (in) and 4 (out) ---------------------------
class Browser {
  constructor(executable, profile) {
    this.process = spawn(executable, [
      '--headless', '--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--disable-quic',
      '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--disable-default-apps', '--mute-audio', `--user-data-dir=${profile}`, '--remote-debugging-pipe',
      'about:blank',
    ], { stdio: ['ignore', 'ignore', 'pipe', 'pipe', 'pipe'] });
    this.process.stderr.on('data', () => {});
    this.next = 1;
    this.pending = new Map();
    this.listeners = [];
    let buffered = Buffer.alloc(0);
    this.process.stdio[4].on('data', (chunk) => {
      buffered = Buffer.concat([buffered, chunk]);
      for (let end; (end = buffered.indexOf(0)) >= 0; buffered = buffered.subarray(end + 1)) {
        const message = JSON.parse(buffered.subarray(0, end).toString('utf8'));
        if (message.id && this.pending.has(message.id)) {
          const { resolve: ok, reject } = this.pending.get(message.id);
          this.pending.delete(message.id);
          if (message.error) reject(new Error(`${message.error.message} (${message.error.code})`));
          else ok(message.result);
        } else if (message.method) {
          for (const listen of this.listeners) listen(message);
        }
      }
    });
  }
  send(method, params = {}, sessionId = undefined) {
    const id = this.next++;
    this.process.stdio[3].write(JSON.stringify({ id, method, params, sessionId }) + '\0');
    return new Promise((ok, reject) => {
      this.pending.set(id, { resolve: ok, reject });
      setTimeout(() => { if (this.pending.delete(id)) reject(new Error(`${method}: no answer in 60 s`)); }, 60000);
    });
  }
  // Ends our own child and waits until it has exited. Browser.close first: Chromium then ends
  // its own helper processes and stops writing its profile (after a bare SIGKILL they could
  // still write there while the profile was being removed); SIGKILL by handle if it hangs.
  async close() {
    if (this.process.exitCode !== null || this.process.signalCode !== null) return;
    const exited = new Promise((ok) => this.process.once('exit', ok));
    this.send('Browser.close').catch(() => {});
    const timer = setTimeout(() => this.process.kill('SIGKILL'), 5000);
    await exited;
    clearTimeout(timer);
  }
}

async function main() {
  const log = readLog(join(runDir, 'log.csv'));
  const { hand, ticks } = chooseTicks(log);
  const [coloured, green] = ticks;
  console.log(`ticks: ${coloured.tick} (t = ${coloured.time.toFixed(3)} s, ${hand} hand, ${coloured.zone}) and ` +
              `${green.tick} (t = ${green.time.toFixed(3)} s, green)`);
  // Looking at the hand from in front and to its side, both ticks' tips in view.
  const side = hand === 'right' ? -1 : 1;
  const middle = coloured.tip.map((v, i) => (v + green.tip[i]) / 2);
  const camera = { position: [middle[0] + 1.9, middle[1] + side * 1.1, middle[2] + 0.6], target: middle, fov: 50 };
  const fragment = (t) => `#t=${t}&camera=${camera.position.join(',')}&target=${camera.target.join(',')}&fov=${camera.fov}`;

  const profile = mkdtempSync(join(tmpdir(), 'pointguard-chromium-'));
  const browser = new Browser(args.chromium, profile);
  const errors = [];
  browser.listeners.push((m) => {
    if (m.method === 'Runtime.exceptionThrown') errors.push(m.params.exceptionDetails.exception?.description || m.params.exceptionDetails.text);
    if (m.method === 'Runtime.consoleAPICalled' && m.params.type === 'error') errors.push(m.params.args.map((a) => a.value ?? a.description).join(' '));
    if (m.method === 'Log.entryAdded' && m.params.entry.level === 'error') errors.push(`${m.params.entry.source}: ${m.params.entry.text}`);
  });
  try {
    const { targetId } = await browser.send('Target.createTarget', { url: 'about:blank' });
    const { sessionId } = await browser.send('Target.attachToTarget', { targetId, flatten: true });
    const page = (method, params) => browser.send(method, params, sessionId);
    await page('Runtime.enable');
    await page('Log.enable');
    await page('Page.enable');
    await page('Emulation.setDeviceMetricsOverride', { width: 1100, height: 820, deviceScaleFactor: 1, mobile: false });
    const evaluate = async (expression) => (await page('Runtime.evaluate', { expression, returnByValue: true, awaitPromise: true })).result.value;
    const settle = () => evaluate('new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(() => r(true))))');

    const url = 'file://' + join(runDir, 'view.html');
    const started = Date.now();
    await page('Page.navigate', { url: url + fragment(coloured.time) });
    let ready = false;
    while (!ready && Date.now() - started < 60000) {
      ready = await evaluate('Boolean(window.pointguardView && window.pointguardView.ready)').catch(() => false);
      if (!ready) await new Promise((r) => setTimeout(r, 20));
    }
    const loadMs = Date.now() - started;
    const phases = await evaluate('JSON.stringify(window.pointguardView.phasesMs, (k, v) => typeof v === "number" ? Math.round(v) : v)');
    check(ready, `the page is ready (${loadMs} ms from navigation; by the page's clock [ms]: ${phases})`);
    if (maxLoadMs > 0) check(loadMs < maxLoadMs, `it loads in under ${maxLoadMs} ms: ${loadMs} ms`);
    await settle();
    const rect = await evaluate('window.pointguardView.canvasRect()');

    const shot = async (name) => {
      const { data } = await page('Page.captureScreenshot', { format: 'png' });
      const buffer = Buffer.from(data, 'base64');
      if (args.screenshot && name) writeFileSync(args.screenshot.replace(/\.png$/, `${name}.png`), buffer);
      return decodePng(buffer);
    };
    const expectHand = (png, at, what) => {
      const p = project(camera, at.tip, rect.width, rect.height);
      const radius = 0.04 * p.pixelsPerMetre;  // the hand capsule's radius, projected
      const counts = classesAround(png, rect.x + p.x, rect.y + p.y, radius);
      const want = kClassOfZone[at.zone];
      const share = (counts[want] || 0) / counts.total;
      return check(share >= 0.2, `${what}: ${Math.round(100 * share)} % of the ${counts.total} px within the hand's radius of ` +
        `its tip (${p.x.toFixed(0)}, ${p.y.toFixed(0)}) are ${want} (${JSON.stringify(counts)})`);
    };

    check((await evaluate('window.pointguardView.tick')) === coloured.tick, `#t=${coloured.time} shows tick ${coloured.tick}`);
    const first = await shot('_coloured');
    expectHand(first, coloured, `t = ${coloured.time.toFixed(3)} s`);
    const corner = colourClass(first.at(rect.x + 3, rect.y + rect.height - 3));
    check(corner === 'none', `the background is not a zone colour (${corner})`);

    // Drag the slider to the green tick with the mouse, as a person would.
    const slider = await evaluate(`(() => { const s = document.getElementById('slider'); const r = s.getBoundingClientRect();
      return { x: r.x, y: r.y + r.height / 2, width: r.width, max: Number(s.max) }; })()`);
    const thumb = 8;  // half the thumb: the track's ends
    const xOf = (tick) => slider.x + thumb + (tick / slider.max) * (slider.width - 2 * thumb);
    await page('Input.dispatchMouseEvent', { type: 'mousePressed', x: xOf(coloured.tick), y: slider.y, button: 'left', clickCount: 1 });
    await page('Input.dispatchMouseEvent', { type: 'mouseMoved', x: (xOf(coloured.tick) + xOf(green.tick)) / 2, y: slider.y, button: 'left', buttons: 1 });
    await page('Input.dispatchMouseEvent', { type: 'mouseMoved', x: xOf(green.tick), y: slider.y, button: 'left', buttons: 1 });
    await page('Input.dispatchMouseEvent', { type: 'mouseReleased', x: xOf(green.tick), y: slider.y, button: 'left', clickCount: 1 });
    await settle();
    const moved = await evaluate('window.pointguardView.tick');
    const tolerance = Math.max(2, Math.ceil(slider.max / (slider.width - 2 * thumb)));  // one pixel of the track
    check(Math.abs(moved - green.tick) <= tolerance, `the slider moved the view to tick ${moved} (wanted ${green.tick} +- ${tolerance})`);
    // The hand where log.csv has it at the tick now shown.
    const shown = { ...green, tip: ['x', 'y', 'z'].map((a) => Number(log.rows[moved][log.col(`hand_${hand}_${a}`)])),
                    zone: log.rows[moved][log.col('zone')] === 'green' ? 'green' : green.zone };
    const second = await shot('_moved');
    expectHand(second, shown, `after the slider, t = ${(await evaluate('window.pointguardView.time')).toFixed(3)} s`);
    const travelled = Math.hypot(...sub(coloured.tip, shown.tip));
    if (travelled > 0.08) {
      const p = project(camera, coloured.tip, rect.width, rect.height);
      const before = classesAround(second, rect.x + p.x, rect.y + p.y, 0.015 * p.pixelsPerMetre);
      check(!((before[kClassOfZone[coloured.zone]] || 0) / before.total > 0.5),
        `the hand has left where it was (${(100 * travelled).toFixed(0)} cm away): ${JSON.stringify(before)}`);
    }
    check(errors.length === 0, `no console error or exception${errors.length ? ': ' + errors.join(' | ') : ''}`);
  } finally {
    await browser.close();
    rmSync(profile, { recursive: true, force: true, maxRetries: 20, retryDelay: 250 });
  }
  console.log(`${passed} passed, ${failed} failed`);
  process.exit(failed === 0 ? 0 : 1);
}

main().catch((error) => {
  console.log(`FAIL: ${error.stack || error}`);
  console.log(`${passed} passed, ${failed + 1} failed`);
  process.exit(1);
});
