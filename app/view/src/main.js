// pointguard view: a recorded run in 3-D, with its Fig. 7 curves. Everything is in this one
// file; nothing is fetched. The URL fragment sets the state, e.g.
//   view.html#t=4.5&camera=2.3,-1.7,1.5&target=0.15,0,0.75&fov=40&play=1
// and window.pointguardView reports it (ready, the tick shown, the load time) for tests.
import { loadRun, tickAt } from './data.js';
import { Fig7Plots } from './plots.js';
import { RunScene, kDefaultView } from './scene.js';

const kBarHeight = 36;
const kPlotHeight = 240;

function parseFragment(hash) {
  const params = new URLSearchParams(hash.replace(/^#/, ''));
  const vector = (name) => {
    const text = params.get(name);
    if (text === null) return null;
    const v = text.split(',').map(Number);
    return v.length === 3 && v.every(Number.isFinite) ? v : null;
  };
  const number = (name) => {
    const v = params.has(name) ? Number(params.get(name)) : NaN;
    return Number.isFinite(v) ? v : null;
  };
  return { t: number('t'), camera: vector('camera'), target: vector('target'), fov: number('fov'),
           play: params.get('play') === '1', gaze: params.get('gaze') !== '0' };
}

function formatMm(d) { return Number.isFinite(d) ? `${(1e3 * d).toFixed(1)} mm` : '-'; }

async function main() {
  const hook = (window.pointguardView = { ready: false, phasesMs: { script: performance.now() } });
  const { meta, arrays } = await loadRun(document);
  hook.phasesMs.data = performance.now();
  const view = document.getElementById('view');
  const scene = new RunScene(view, meta, arrays);
  const plots = new Fig7Plots(document.getElementById('plots'), meta, arrays, (t) => seek(t));
  const slider = document.getElementById('slider');
  const playButton = document.getElementById('play');
  const timeLabel = document.getElementById('time');
  const info = document.getElementById('info');
  const label = document.getElementById('label');
  const speed = document.getElementById('speed');
  const gaze = document.getElementById('gaze');
  const times = arrays.t;
  const duration = times[times.length - 1];
  slider.max = String(times.length - 1);

  let tick = 0;
  let time = 0;
  let playing = false;
  let dirty = true;
  let lastFrame = null;

  const show = (i) => {
    tick = i;
    slider.value = String(i);
    dirty = true;
  };
  const seek = (t) => {
    time = Math.max(0, Math.min(duration, t));
    show(tickAt(times, time));
  };
  const setPlaying = (on) => {
    playing = on && times.length > 1;
    if (playing && time >= duration) seek(0);
    playButton.innerHTML = playing ? '&#10074;&#10074;' : '&#9654;';
    lastFrame = null;
  };
  const applyFragment = () => {
    const f = parseFragment(location.hash);
    scene.setView({ position: f.camera || kDefaultView.position, target: f.target || kDefaultView.target,
                    fov: f.fov || kDefaultView.fov });
    gaze.checked = f.gaze;
    seek(f.t === null ? 0 : f.t);
    setPlaying(f.play);
  };
  const layout = () => {
    const width = window.innerWidth;
    const height = Math.max(120, window.innerHeight - kBarHeight - kPlotHeight);
    view.style.height = `${height}px`;
    scene.resize(width, height);
    plots.resize(width, kPlotHeight);
    dirty = true;
  };

  slider.addEventListener('input', () => {
    setPlaying(false);
    time = times[Number(slider.value)];
    show(Number(slider.value));
  });
  playButton.addEventListener('click', () => setPlaying(!playing));
  gaze.addEventListener('change', () => { dirty = true; });
  window.addEventListener('keydown', (e) => {
    if (e.code === 'Space' && e.target.tagName !== 'INPUT') { e.preventDefault(); setPlaying(!playing); }
  });
  window.addEventListener('resize', layout);
  window.addEventListener('hashchange', applyFragment);
  scene.onChange = () => { dirty = true; };

  const draw = () => {
    scene.setTick(tick);
    for (const p of scene.primitives) if (!p.robot && !gaze.checked) p.group.visible = false;
    scene.render();
    plots.drawCursor(times[tick]);
    const pair = arrays.closest_pair[tick];
    const names = pair >= 0 ? meta.pairs[pair] : null;
    timeLabel.textContent = `t = ${times[tick].toFixed(3)} s / ${duration.toFixed(3)} s`;
    info.textContent = `${meta.title}\nclosest: ${names ? names.join(' - ') : '-'}   d = ${formatMm(arrays.d[tick])}` +
      `   f(d) = ${arrays.f[tick].toFixed(3)}   F = ${arrays.F[tick].toFixed(3)} m/s`;
    const at = names ? scene.project(scene.closestMidpoint(tick)) : null;
    label.style.display = at ? 'block' : 'none';
    if (at) {
      label.style.left = `${at[0]}px`;
      label.style.top = `${at[1]}px`;
      label.textContent = formatMm(arrays.closest[7 * tick + 6]);
    }
    Object.assign(hook, { tick, time: times[tick], playing });
  };

  const frame = (now) => {
    if (playing) {
      if (lastFrame !== null) seek(time + ((now - lastFrame) / 1000) * Number(speed.value));  // real time at 1x
      lastFrame = now;
      if (time >= duration) setPlaying(false);
    }
    if (dirty) {
      dirty = false;
      draw();
    }
    requestAnimationFrame(frame);
  };

  hook.phasesMs.scene = performance.now();
  layout();
  applyFragment();
  draw();
  hook.phasesMs.firstFrame = performance.now();
  dirty = false;
  Object.assign(hook, {
    ready: true,
    loadMs: performance.now(),
    ticks: times.length,
    duration,
    canvasRect: () => scene.canvas.getBoundingClientRect().toJSON(),
    project: (p) => scene.project(p),
  });
  requestAnimationFrame(frame);
}

main().catch((error) => {
  document.body.insertAdjacentHTML('afterbegin', '<div id="error"></div>');
  document.getElementById('error').textContent = `pointguard view: ${error.message}`;
  console.error(error);
});
