// Drawing: the scene to scale, and two small charts. Own canvas code rather than a chart library:
// the lab needs one line chart and one grouped bar chart, about 100 lines, and no dependency.

const LOW = '#cfe3f7';   // the slippery band
const HIGH = '#f7d9cf';  // the rough band
const UNIFORM = '#e9e4d4';
const LOW_PATH = '#1f6fb4';
const HIGH_PATH = '#c0392b';

export function drawScene(canvas, config, frame, episode) {
  const ctx = canvas.getContext('2d');
  const room = config.room;
  const pad = 14;
  const sx = (canvas.width - 2 * pad) / (room.x_max - room.x_min);
  const sy = (canvas.height - 2 * pad) / (room.y_max - room.y_min);
  const s = Math.min(sx, sy);
  const X = (x) => pad + (x - room.x_min) * s;
  const Y = (y) => canvas.height - pad - (y - room.y_min) * s;
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  // Floor bands.
  const floor = config.floor;
  const split = Math.min(Math.max(floor.split_y, room.y_min), room.y_max);
  const uniform = floor.mu_below === floor.mu_above;
  ctx.fillStyle = uniform ? UNIFORM : HIGH;
  ctx.fillRect(X(room.x_min), Y(room.y_max), (room.x_max - room.x_min) * s, (room.y_max - room.y_min) * s);
  if (!uniform) {
    ctx.fillStyle = LOW;
    ctx.fillRect(X(room.x_min), Y(split), (room.x_max - room.x_min) * s, (split - room.y_min) * s);
  }
  ctx.fillStyle = '#333';
  ctx.font = '13px sans-serif';
  if (uniform) {
    ctx.fillText(`mu = ${floor.mu_below}`, X(room.x_min) + 6, Y(room.y_max) + 16);
  } else {
    ctx.fillText(`mu = ${floor.mu_above}`, X(room.x_min) + 6, Y(room.y_max) + 16);
    ctx.fillText(`mu = ${floor.mu_below}`, X(room.x_min) + 6, Y(room.y_min) - 6);
  }
  // Walls.
  ctx.strokeStyle = '#222';
  ctx.lineWidth = 3;
  ctx.strokeRect(X(room.x_min), Y(room.y_max), (room.x_max - room.x_min) * s, (room.y_max - room.y_min) * s);
  for (const o of config.obstacles || []) {
    rect(ctx, X(o.pose.x), Y(o.pose.y), o.size_x * s, o.size_y * s, o.pose.angle, '#777', null);
  }
  // Goal.
  ctx.setLineDash([6, 4]);
  ctx.strokeStyle = '#2a8a3a';
  ctx.lineWidth = 2;
  if (config.goal.kind === 'region') {
    const g = config.goal.region;
    ctx.strokeRect(X(g.x_min), Y(g.y_max), (g.x_max - g.x_min) * s, (g.y_max - g.y_min) * s);
    ctx.fillStyle = '#2a8a3a';
    ctx.fillText('goal', X(g.x_min) + 6, Y(g.y_max) + 16);
  } else {
    ctx.beginPath();
    ctx.arc(X(config.robot_start.x), Y(config.robot_start.y), config.goal.radius * s, 0, 2 * Math.PI);
    ctx.stroke();
  }
  ctx.setLineDash([]);
  // Trajectories: the robot's in grey, each box's coloured by the band under it.
  if (episode) {
    path(ctx, episode.robotPath, X, Y, () => '#888');
    for (const p of episode.boxPaths) {
      path(ctx, p, X, Y, (a, b) => (uniform ? '#555' : ((a[1] + b[1]) / 2 < floor.split_y ? LOW_PATH : HIGH_PATH)));
    }
  }
  // Boxes with their masses.
  config.boxes.forEach((b, i) => {
    const [x, y, a] = [frame[3 + 3 * i], frame[4 + 3 * i], frame[5 + 3 * i]];
    const shade = b.mass > 30 ? '#6b4f2a' : '#b08850';
    rect(ctx, X(x), Y(y), b.size_x * s, b.size_y * s, a, shade, `${b.mass} kg`);
  });
  // The robot with its heading.
  const [rx, ry, rh] = [frame[0], frame[1], frame[2]];
  const r = config.robot.radius * s;
  ctx.fillStyle = '#3b4a6b';
  ctx.beginPath();
  ctx.arc(X(rx), Y(ry), r, 0, 2 * Math.PI);
  ctx.fill();
  ctx.strokeStyle = '#ffd34d';
  ctx.lineWidth = 3;
  ctx.beginPath();
  ctx.moveTo(X(rx), Y(ry));
  ctx.lineTo(X(rx) + Math.cos(rh) * r, Y(ry) - Math.sin(rh) * r);
  ctx.stroke();
}

function rect(ctx, cx, cy, w, h, angle, fill, label) {
  ctx.save();
  ctx.translate(cx, cy);
  ctx.rotate(-angle);
  ctx.fillStyle = fill;
  ctx.fillRect(-w / 2, -h / 2, w, h);
  ctx.strokeStyle = '#222';
  ctx.lineWidth = 1;
  ctx.strokeRect(-w / 2, -h / 2, w, h);
  if (label) {
    ctx.fillStyle = 'white';
    ctx.font = '11px sans-serif';
    ctx.textAlign = 'center';
    ctx.fillText(label, 0, 4);
    ctx.textAlign = 'start';
  }
  ctx.restore();
}

function path(ctx, pts, X, Y, color) {
  ctx.lineWidth = 2;
  for (let i = 1; i < pts.length; i++) {
    ctx.strokeStyle = color(pts[i - 1], pts[i]);
    ctx.beginPath();
    ctx.moveTo(X(pts[i - 1][0]), Y(pts[i - 1][1]));
    ctx.lineTo(X(pts[i][0]), Y(pts[i][1]));
    ctx.stroke();
  }
}

function axes(ctx, w, h, m) {
  ctx.clearRect(0, 0, w, h);
  ctx.strokeStyle = '#999';
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.moveTo(m, 4);
  ctx.lineTo(m, h - m);
  ctx.lineTo(w - 4, h - m);
  ctx.stroke();
}

// Line chart of several series (arrays of numbers, NaN for gaps) over their index.
export function lineChart(canvas, series, { yMin = 0, yMax = 1, label = '' } = {}) {
  const ctx = canvas.getContext('2d');
  const [w, h, m] = [canvas.width, canvas.height, 24];
  axes(ctx, w, h, m);
  ctx.fillStyle = '#555';
  ctx.font = '10px sans-serif';
  ctx.fillText(String(yMax), 2, 12);
  ctx.fillText(String(yMin), 2, h - m);
  if (label) ctx.fillText(label, m + 6, 12);
  const n = Math.max(2, ...series.map((s) => s.values.length));
  canvas.dataset.points = String(Math.max(0, ...series.map((s) => s.values.length)));
  for (const s of series) {
    ctx.strokeStyle = s.color;
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    let pen = false;
    s.values.forEach((v, i) => {
      if (!Number.isFinite(v)) {
        pen = false;
        return;
      }
      const x = m + (i / (n - 1)) * (w - m - 6);
      const y = h - m - ((v - yMin) / (yMax - yMin)) * (h - m - 6);
      if (pen) ctx.lineTo(x, y);
      else ctx.moveTo(x, y);
      pen = true;
    });
    ctx.stroke();
  }
}

// Grouped bar chart: series of counts over shared bin labels.
export function barChart(canvas, series, labels) {
  const ctx = canvas.getContext('2d');
  const [w, h, m] = [canvas.width, canvas.height, 24];
  axes(ctx, w, h, m);
  const max = Math.max(1, ...series.flatMap((s) => s.counts));
  const bins = labels.length;
  const bw = (w - m - 8) / bins;
  ctx.font = '10px sans-serif';
  labels.forEach((l, i) => {
    ctx.fillStyle = '#555';
    ctx.fillText(l, m + i * bw + 2, h - 8);
    series.forEach((s, k) => {
      const v = s.counts[i] || 0;
      const bh = (v / max) * (h - m - 10);
      ctx.fillStyle = s.color;
      ctx.fillRect(m + i * bw + 2 + (k * (bw - 4)) / series.length, h - m - bh, (bw - 4) / series.length - 1, bh);
    });
  });
  ctx.fillStyle = '#555';
  ctx.fillText(`max ${max}`, 2, 12);
  series.forEach((s, k) => {
    ctx.fillStyle = s.color;
    ctx.fillText(s.label, w - 150, 14 + 12 * k);
  });
  canvas.dataset.bars = String(series.reduce((a, s) => a + s.counts.reduce((x, y) => x + y, 0), 0));
}
