// A small 3D view on a 2D canvas: the coordinate axes, the rotation axis, the point before and
// after and the path between them. Orthographic, turned by dragging or by the arrow keys.

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const mul = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];

/** Rodrigues: p rotated by angle (radians) about the axis through c along unit u. */
export function rotateAbout(p, c, u, angle) {
  const v = sub(p, c);
  const cos = Math.cos(angle);
  const sin = Math.sin(angle);
  const r = add(add(mul(v, cos), mul(cross(u, v), sin)), mul(u, dot(u, v) * (1 - cos)));
  return add(r, c);
}

export function createView3d(canvas) {
  let yaw = -0.6;
  let pitch = 0.35;
  let scene = null;
  const ctx = canvas.getContext('2d');

  function project(p, scale) {
    // Turn about y (yaw) then x (pitch); world y is up on the screen.
    const cy = Math.cos(yaw); const sy = Math.sin(yaw);
    const x1 = cy * p[0] + sy * p[2];
    const z1 = -sy * p[0] + cy * p[2];
    const cp = Math.cos(pitch); const sp = Math.sin(pitch);
    const y2 = cp * p[1] - sp * z1;
    const z2 = sp * p[1] + cp * z1;
    return { x: canvas.width / 2 + x1 * scale, y: canvas.height / 2 - y2 * scale, depth: z2 };
  }

  function draw() {
    const dpr = 1;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#fbfcfd';
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    if (!scene) return;
    const { before, after, axis } = scene;
    const pts = [before, after, [0, 0, 0]];
    if (axis) pts.push(axis.c);
    const extent = Math.max(1, ...pts.map((p) => Math.hypot(...p))) * 1.25;
    const scale = (Math.min(canvas.width, canvas.height) / 2 - 18) / extent;
    const line = (a, b, color, width = 1.5, dash = []) => {
      const pa = project(a, scale);
      const pb = project(b, scale);
      ctx.strokeStyle = color;
      ctx.lineWidth = width;
      ctx.setLineDash(dash);
      ctx.beginPath();
      ctx.moveTo(pa.x, pa.y);
      ctx.lineTo(pb.x, pb.y);
      ctx.stroke();
      ctx.setLineDash([]);
    };
    const label = (p, text, color) => {
      const q = project(p, scale);
      ctx.fillStyle = color;
      ctx.font = '600 15px system-ui, sans-serif';
      ctx.fillText(text, q.x + 6, q.y - 6);
    };
    // Coordinate axes
    for (const [dir, name] of [[[1, 0, 0], 'x'], [[0, 1, 0], 'y'], [[0, 0, 1], 'z']]) {
      line(mul(dir, -extent * 0.35), mul(dir, extent), '#9aa5b1', 1.5);
      label(mul(dir, extent), name, '#52606d');
    }
    // The rotation axis, through its point, both ways
    if (axis) {
      line(add(axis.c, mul(axis.u, -extent * 1.4)), add(axis.c, mul(axis.u, extent * 1.4)), '#e8590c', 2.5);
      if (Math.hypot(...axis.c) > 1e-9) {
        const q = project(axis.c, scale);
        ctx.fillStyle = '#e8590c';
        ctx.beginPath();
        ctx.arc(q.x, q.y, 4, 0, 2 * Math.PI);
        ctx.fill();
        label(axis.c, 'c', '#e8590c');
      }
      // The path of the point: the arc the rotation sweeps
      ctx.strokeStyle = '#495057';
      ctx.lineWidth = 1.5;
      ctx.setLineDash([5, 4]);
      ctx.beginPath();
      for (let k = 0; k <= 48; k++) {
        const q = project(rotateAbout(before, axis.c, axis.u, (axis.angle * k) / 48), scale);
        if (k) ctx.lineTo(q.x, q.y); else ctx.moveTo(q.x, q.y);
      }
      ctx.stroke();
      ctx.setLineDash([]);
      // Perpendiculars from the axis to both points show the angle
      const foot = add(axis.c, mul(axis.u, dot(sub(before, axis.c), axis.u)));
      line(foot, before, '#adb5bd', 1, [2, 3]);
      line(foot, after, '#adb5bd', 1, [2, 3]);
    }
    for (const [p, color, name] of [[before, '#1c7ed6', 'P'], [after, '#c92a2a', 'P′']]) {
      const q = project(p, scale);
      ctx.fillStyle = color;
      ctx.beginPath();
      ctx.arc(q.x, q.y, 6, 0, 2 * Math.PI);
      ctx.fill();
      label(p, name, color);
    }
  }

  let drag = null;
  canvas.addEventListener('pointerdown', (e) => {
    canvas.setPointerCapture(e.pointerId);
    drag = { x: e.clientX, y: e.clientY, yaw, pitch };
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    yaw = drag.yaw + (e.clientX - drag.x) * 0.01;
    pitch = Math.max(-1.5, Math.min(1.5, drag.pitch + (e.clientY - drag.y) * 0.01));
    draw();
  });
  canvas.addEventListener('pointerup', () => { drag = null; });
  canvas.addEventListener('keydown', (e) => {
    const d = { ArrowLeft: [-0.1, 0], ArrowRight: [0.1, 0], ArrowUp: [0, -0.1], ArrowDown: [0, 0.1] }[e.key];
    if (!d) return;
    e.preventDefault();
    yaw += d[0];
    pitch = Math.max(-1.5, Math.min(1.5, pitch + d[1]));
    draw();
  });

  return {
    /** before, after: points; axis: {c, u (unit), angle (radians)} or null. */
    set(next) {
      scene = next;
      draw();
    },
  };
}
