// The paper's Fig. 7 panels under the 3-D view: closest distance d with d_a and d_b, the
// blending coefficient f(d) and the virtual force F, over the whole run, with a cursor at the
// current time. The curves are drawn once per size; a frame only redraws the cursor.

const kPanels = [
  { key: 'd', label: 'd [mm]', scale: 1e3, color: '#4da3ff' },
  { key: 'f', label: 'f(d)', scale: 1, color: '#ffcc0d', min: 0, max: 1 },
  { key: 'F', label: 'F [m/s]', scale: 1, color: '#ff6f59' },
];
const kLeft = 64;  // px for the axis labels

function range(values, scale, panel) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const v of values) {
    if (!Number.isFinite(v)) continue;
    lo = Math.min(lo, v * scale);
    hi = Math.max(hi, v * scale);
  }
  if (panel.min !== undefined) lo = panel.min;
  if (panel.max !== undefined) hi = panel.max;
  if (!(hi > lo)) { lo = Number.isFinite(lo) ? lo - 1 : 0; hi = lo + 2; }
  return [lo, hi];
}

export class Fig7Plots {
  constructor(canvas, meta, arrays, onSeek) {
    this.canvas = canvas;
    this.meta = meta;
    this.arrays = arrays;
    this.background = document.createElement('canvas');
    this.duration = arrays.t[arrays.t.length - 1] || 1;
    canvas.addEventListener('pointerdown', (e) => this.seek(e, onSeek));
    canvas.addEventListener('pointermove', (e) => { if (e.buttons & 1) this.seek(e, onSeek); });
  }

  seek(event, onSeek) {
    const rect = this.canvas.getBoundingClientRect();
    const x = event.clientX - rect.left - kLeft;
    onSeek(Math.max(0, Math.min(1, x / (rect.width - kLeft - 8))) * this.duration);
  }

  resize(width, height) {
    for (const c of [this.canvas, this.background]) {
      c.width = width;
      c.height = height;
    }
    this.canvas.style.width = `${width}px`;
    this.canvas.style.height = `${height}px`;
    this.drawCurves();
  }

  x(t) { return kLeft + (t / this.duration) * (this.canvas.width - kLeft - 8); }

  drawCurves() {
    const g = this.background.getContext('2d');
    const { width, height } = this.background;
    g.fillStyle = '#15181d';
    g.fillRect(0, 0, width, height);
    g.font = '11px sans-serif';
    const rowHeight = height / kPanels.length;
    const t = this.arrays.t;
    kPanels.forEach((panel, row) => {
      const values = this.arrays[panel.key];
      const [lo, hi] = range(values, panel.scale, panel);
      const top = row * rowHeight + 6;
      const h = rowHeight - 16;
      const y = (v) => top + h - ((v - lo) / (hi - lo)) * h;
      g.strokeStyle = '#3a4048';
      g.strokeRect(kLeft, top, width - kLeft - 8, h);
      g.fillStyle = '#aab2bd';
      g.fillText(panel.label, 4, top + 12);
      g.fillText(hi.toPrecision(3), 4, top + 26);
      g.fillText(lo.toPrecision(3), 4, top + h);
      if (panel.key === 'd') {  // the zones: yellow between d_b and d_a, red below d_b
        const da = this.meta.d_a * 1e3;
        const db = this.meta.d_b * 1e3;
        const clamp = (v) => Math.max(top, Math.min(top + h, y(v)));
        g.fillStyle = 'rgba(255, 204, 13, 0.15)';
        g.fillRect(kLeft, clamp(da), width - kLeft - 8, clamp(db) - clamp(da));
        g.fillStyle = 'rgba(230, 38, 25, 0.15)';
        g.fillRect(kLeft, clamp(db), width - kLeft - 8, clamp(lo) - clamp(db));
      }
      g.strokeStyle = panel.color;
      g.lineWidth = 1.2;
      g.beginPath();
      let pen = false;
      for (let i = 0; i < values.length; ++i) {
        const v = values[i] * panel.scale;
        if (!Number.isFinite(v)) { pen = false; continue; }
        const px = this.x(t[i]);
        const py = Math.max(top, Math.min(top + h, y(v)));
        if (pen) g.lineTo(px, py); else g.moveTo(px, py);
        pen = true;
      }
      g.stroke();
    });
    g.fillStyle = '#aab2bd';
    g.fillText('t [s]', width - 40, height - 2);
  }

  drawCursor(time) {
    const g = this.canvas.getContext('2d');
    g.drawImage(this.background, 0, 0);
    const x = Math.round(this.x(time)) + 0.5;
    g.strokeStyle = '#ffffff';
    g.lineWidth = 1;
    g.beginPath();
    g.moveTo(x, 0);
    g.lineTo(x, this.canvas.height);
    g.stroke();
  }
}
