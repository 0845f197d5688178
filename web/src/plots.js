// Small live line plots (one series each, over iterations) drawn on canvases.
export class Plot {
  constructor(canvas, { label, format = (v) => v.toFixed(2), colour = "#6cb6ff" }) {
    this.canvas = canvas;
    this.label = label;
    this.format = format;
    this.colour = colour;
    this.points = []; // [iteration, value]
  }

  clear() {
    this.points = [];
    this.draw();
  }

  // One value per iteration; a repeated iteration replaces its value.
  add(iteration, value) {
    if (!Number.isFinite(value)) return;
    const last = this.points[this.points.length - 1];
    if (last && last[0] === iteration) last[1] = value;
    else if (last && iteration < last[0]) return;
    else this.points.push([iteration, value]);
    this.draw();
  }

  draw() {
    const c = this.canvas;
    const w = (c.width = c.clientWidth || 240);
    const h = (c.height = c.clientHeight || 70);
    const g = c.getContext("2d");
    g.clearRect(0, 0, w, h);
    g.fillStyle = "#9aa4b2";
    g.font = "11px sans-serif";
    const last = this.points[this.points.length - 1];
    g.fillText(`${this.label}${last ? ": " + this.format(last[1]) : ""}`, 4, 12);
    if (this.points.length < 1) return;
    let lo = Infinity, hi = -Infinity;
    for (const [, v] of this.points) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (hi - lo < 1e-12) { lo -= 1; hi += 1; }
    const x0 = this.points[0][0], x1 = Math.max(last[0], x0 + 1);
    const top = 18, bottom = h - 12;
    const X = (i) => 4 + ((i - x0) / (x1 - x0)) * (w - 8);
    const Y = (v) => bottom - ((v - lo) / (hi - lo)) * (bottom - top);
    g.fillText(this.format(lo), 4, h - 1);
    g.fillText(`it ${last[0]}`, w - 44, h - 1);
    g.strokeStyle = this.colour;
    g.lineWidth = 1.5;
    g.beginPath();
    this.points.forEach(([i, v], k) => (k ? g.lineTo(X(i), Y(v)) : g.moveTo(X(i), Y(v))));
    g.stroke();
    if (this.points.length === 1) g.fillRect(X(last[0]) - 1, Y(last[1]) - 1, 3, 3);
  }
}
