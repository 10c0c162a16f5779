// Request bodies the panels send. Everything here is data for the public API: the service does
// the shading, the filling and the matrices.

const BASE = [0.85, 0.42, 0.3]; // the material's colour, scaled by Kd and Ka

/** The reflection curves W(θ): points [θ in degrees, W], joined linearly (the lecture's a, b, c). */
export const W_CURVES = {
  mirror: { points: [[0, 0.8], [50, 0.85], [75, 0.95], [90, 1.0]] },
  shiny: { points: [[0, 0.4], [45, 0.45], [70, 0.6], [90, 1.0]] },
  dull: { points: [[0, 0.05], [60, 0.08], [90, 0.25]] },
};

export const SHADING_DEFAULTS = {
  n: 20, ks: 0.6, kd: 0.8, ka: 0.3, w: 'const', att: false, k: 1, ip: 1,
  lx: 4, ly: 5, lz: 6, obj: 'sphere', seg: 12, proj: 'perspective', normals: 'vertex',
};

const round = (x) => +x.toFixed(4);
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];

function newell(pts) {
  const n = [0, 0, 0];
  for (let i = 0; i < pts.length; i++) {
    const a = pts[i];
    const b = pts[(i + 1) % pts.length];
    n[0] += (a[1] - b[1]) * (a[2] + b[2]);
    n[1] += (a[2] - b[2]) * (a[0] + b[0]);
    n[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  const len = Math.hypot(...n) || 1;
  return n.map((c) => c / len);
}

/**
 * A Wavefront OBJ text of a closed surface with one normal per face (`f a//k b//k c//k`), so that
 * Gouraud and Phong see the face's normal at every corner: the "face normals" choice.
 * grid(i, j) gives the point of row i (0..rows), column j (0..cols-1, wrapping);
 * inside(p) the point the outward normal points away from.
 */
function faceNormalObj(rows, cols, grid, inside) {
  const v = [];
  const index = [];
  for (let i = 0; i <= rows; i++) {
    index.push([]);
    for (let j = 0; j < cols; j++) {
      index[i].push(v.length + 1);
      v.push(grid(i, j));
    }
  }
  const lines = v.map((p) => `v ${round(p[0])} ${round(p[1])} ${round(p[2])}`);
  const faces = [];
  for (let i = 0; i < rows; i++) {
    for (let j = 0; j < cols; j++) {
      const j1 = (j + 1) % cols;
      let quad = [index[i][j], index[i + 1][j], index[i + 1][j1], index[i][j1]];
      // Poles: drop the repeated corner, keep a triangle.
      quad = quad.filter((id, k) => {
        const p = v[id - 1];
        const q = v[quad[(k + 1) % 4] - 1];
        return Math.hypot(...sub(p, q)) > 1e-9;
      });
      if (quad.length < 3) continue;
      const pts = quad.map((id) => v[id - 1]);
      let n = newell(pts);
      const c = pts.reduce((s, p) => [s[0] + p[0] / pts.length, s[1] + p[1] / pts.length, s[2] + p[2] / pts.length], [0, 0, 0]);
      if (dot(n, sub(c, inside(c))) < 0) {
        quad.reverse();
        n = n.map((x) => -x);
      }
      faces.push({ quad, n });
    }
  }
  faces.forEach(({ n }) => lines.push(`vn ${round(n[0])} ${round(n[1])} ${round(n[2])}`));
  faces.forEach(({ quad }, k) => lines.push(`f ${quad.map((id) => `${id}//${k + 1}`).join(' ')}`));
  return `${lines.join('\n')}\n`;
}

function sphereObj(center, radius, segments) {
  const stacks = Math.max(2, Math.floor(segments / 2));
  return faceNormalObj(stacks, segments, (i, j) => {
    const theta = (Math.PI * i) / stacks;
    const phi = (2 * Math.PI * j) / segments;
    return [center[0] + radius * Math.sin(theta) * Math.cos(phi),
      center[1] + radius * Math.cos(theta),
      center[2] - radius * Math.sin(theta) * Math.sin(phi)];
  }, () => center);
}

function torusObj(center, major, minor, segments, rings) {
  // Rows run around the tube (closing on themselves: row `rings` repeats row 0).
  return faceNormalObj(rings, segments, (i, j) => {
    const a = (2 * Math.PI * j) / segments; // around y
    const b = (2 * Math.PI * i) / rings; // around the tube
    const r = major + minor * Math.cos(b);
    return [center[0] + r * Math.cos(a), center[1] + minor * Math.sin(b), center[2] - r * Math.sin(a)];
  }, (p) => {
    const a = Math.atan2(-(p[2] - center[2]), p[0] - center[0]);
    return [center[0] + major * Math.cos(a), center[1], center[2] - major * Math.sin(a)];
  });
}

function objects(s) {
  const seg = Math.round(s.seg);
  const faces = s.normals === 'face';
  const sphere = (center, radius) => (faces
    ? { type: 'obj', text: sphereObj(center, radius, seg), material: 'm' }
    : { type: 'sphere', center, radius, segments: seg, material: 'm' });
  if (s.obj === 'torus') {
    const rings = Math.max(3, Math.round(seg / 2));
    return [faces
      ? { type: 'obj', text: torusObj([0, 0, 0], 1.1, 0.45, seg, rings), material: 'm' }
      : { type: 'torus', center: [0, 0, 0], major_radius: 1.1, minor_radius: 0.45, segments: seg, rings, material: 'm' }];
  }
  if (s.obj === 'row') return [0, -2.5, -5, -7.5].map((z, i) => sphere([i * 0.6 - 0.9, 0, z], 0.8));
  return [sphere([0, 0, 0], 1.2)];
}

function camera(s) {
  const base = s.obj === 'row'
    ? { eye: [3, 1.2, 5], target: [0, 0, -3.5] }
    : s.obj === 'torus' ? { eye: [0, 2.6, 3.2], target: [0, 0, 0] } : { eye: [0, 0, 4.2], target: [0, 0, 0] };
  return { projection: s.proj, ...base, up: [0, 1, 0], fov_y_deg: 40 };
}

/** The POST /v1/render body of the shading panel, for one shading method. */
export function shadingScene(s, shading, size = 360) {
  const material = {
    ka: BASE.map((c) => round(c * s.ka)),
    kd: BASE.map((c) => round(c * s.kd)),
    shininess: s.n,
  };
  if (s.w === 'const') material.ks = s.ks;
  else material.w_curve = W_CURVES[s.w].points;
  const body = {
    width: size,
    height: size,
    background: [0.07, 0.08, 0.1],
    camera: camera(s),
    ambient: [0.3, 0.3, 0.3],
    lights: [{ type: 'point', position: [s.lx, s.ly, s.lz], intensity: [s.ip, s.ip, s.ip] }],
    materials: { m: material },
    objects: objects(s),
    shading,
  };
  if (s.att) body.attenuation = { enabled: true, k: s.k };
  return body;
}

export const MACH_DEFAULTS = { steps: 8, contrast: 0.6, low: 0.15 };

/**
 * Mach bands: `steps` flat strips side by side, lit head-on by a directional light with no
 * ambient term, strip i of diffuse coefficient low + contrast·i/(steps − 1), so the intensity
 * across the image is an exact staircase.
 */
export function machScene(s, width = 768, height = 160) {
  const steps = Math.round(s.steps);
  const hi = Math.min(1, s.low + s.contrast);
  const aspect = width / height;
  const h = 1;
  const wHalf = h * aspect;
  const vertices = [];
  for (let i = 0; i <= steps; i++) {
    const x = round(-wHalf + (2 * wHalf * i) / steps);
    vertices.push([x, -h, 0], [x, h, 0]);
  }
  const materials = {};
  const objectsOut = [];
  for (let i = 0; i < steps; i++) {
    const kd = round(steps === 1 ? s.low : s.low + ((hi - s.low) * i) / (steps - 1));
    materials[`s${i}`] = { ka: [0, 0, 0], kd: [kd, kd, kd], ks: 0, shininess: 1 };
    const a = 2 * i;
    objectsOut.push({
      type: 'mesh',
      vertices: [vertices[a], vertices[a + 2], vertices[a + 3], vertices[a + 1]],
      faces: [[0, 1, 2, 3]],
      material: `s${i}`,
    });
  }
  return {
    width,
    height,
    background: [0, 0, 0],
    camera: { projection: 'parallel', eye: [0, 0, 5], target: [0, 0, 0], up: [0, 1, 0], view_height: 2 * h },
    ambient: [0, 0, 0],
    lights: [{ type: 'directional', direction: [0, 0, -1], intensity: [1, 1, 1] }],
    materials,
    objects: objectsOut,
    shading: 'flat',
  };
}
