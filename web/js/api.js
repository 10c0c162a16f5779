// The page's client of the public HTTP API: the same routes and bodies any client uses.
// Paths are relative to the page, so the playground also works behind a path prefix.

/** An answer that was not 2xx: the RFC 9457 problem the server sent (or a stand-in). */
export class ApiError extends Error {
  constructor(status, problem) {
    super(problem?.detail || problem?.title || `HTTP ${status}`);
    this.status = status;
    this.problem = problem || {};
  }
}

export function apiUrl(path) {
  return new URL(path, document.baseURI).href;
}

async function problemOf(res) {
  try {
    return await res.json();
  } catch {
    return { title: res.statusText };
  }
}

/** POST a JSON body, answer the parsed JSON. */
export async function postJson(path, body, { signal } = {}) {
  const res = await fetch(apiUrl(path), {
    method: 'POST',
    headers: { 'Content-Type': 'application/json', Accept: 'application/json' },
    body: JSON.stringify(body),
    signal,
  });
  if (!res.ok) throw new ApiError(res.status, await problemOf(res));
  return res.json();
}

export async function getJson(path, { signal } = {}) {
  const res = await fetch(apiUrl(path), { headers: { Accept: 'application/json' }, signal });
  if (!res.ok) throw new ApiError(res.status, await problemOf(res));
  return res.json();
}

/**
 * POST an image request (render or fill) asking for the JSON envelope, so that the answer brings
 * the service's own statistics (time_ms, counts) with the PNG. Answers
 * {src, width, height, stats, roundTripMs}; src is a data: URL of the PNG.
 */
export async function postImage(path, body, { signal } = {}) {
  const t0 = performance.now();
  const env = await postJson(path, body, { signal });
  return {
    src: `data:image/png;base64,${env.png_base64}`,
    width: env.width,
    height: env.height,
    stats: env.stats || {},
    roundTripMs: performance.now() - t0,
    envelope: env,
  };
}

/** The RGBA pixels of a PNG data URL, decoded by the browser. */
export async function pixelsOf(src) {
  const img = new Image();
  img.src = src;
  await img.decode();
  const canvas = document.createElement('canvas');
  canvas.width = img.naturalWidth;
  canvas.height = img.naturalHeight;
  const ctx = canvas.getContext('2d', { willReadFrequently: true });
  ctx.drawImage(img, 0, 0);
  return ctx.getImageData(0, 0, canvas.width, canvas.height);
}

/**
 * Runs the latest of a stream of requests: each call waits `delayMs` for calmer input (debounce)
 * and aborts the one still in flight, so dragging a slider never floods the server and a stale
 * answer never overwrites a newer one.
 */
export class Latest {
  constructor(delayMs = 120) {
    this.delayMs = delayMs;
    this.timer = 0;
    this.controller = null;
    this.generation = 0;
  }

  /** fn(signal) -> Promise; onDone(result) runs only for the newest call. */
  run(fn, onDone, onError) {
    clearTimeout(this.timer);
    const generation = ++this.generation;
    this.timer = setTimeout(async () => {
      this.controller?.abort();
      const controller = new AbortController();
      this.controller = controller;
      try {
        const result = await fn(controller.signal);
        if (generation === this.generation) onDone(result);
      } catch (err) {
        if (err.name === 'AbortError' || generation !== this.generation) return;
        onError?.(err);
      } finally {
        if (this.controller === controller) this.controller = null;
      }
    }, this.delayMs);
  }
}

function base64url(bytes) {
  let binary = '';
  for (let i = 0; i < bytes.length; i += 0x8000) {
    binary += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  }
  return btoa(binary).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

/**
 * The `scene` parameter of GET /v1/render.png and /v1/fill.png: the JSON body compressed with
 * deflate in the zlib format (CompressionStream('deflate')) and base64url-encoded without padding.
 */
export async function encodeScene(body) {
  const input = new Blob([JSON.stringify(body)]).stream();
  const compressed = input.pipeThrough(new CompressionStream('deflate'));
  const bytes = new Uint8Array(await new Response(compressed).arrayBuffer());
  return base64url(bytes);
}

/** An absolute GET URL for the image a POST body draws: kind is 'render' or 'fill'. */
export async function imageLink(kind, body) {
  return apiUrl(`v1/${kind}.png?scene=${await encodeScene(body)}`);
}

/** One line for a failed request, with the JSON pointers of the problem when it names any. */
export function describeError(err) {
  if (!(err instanceof ApiError)) return String(err.message || err);
  const p = err.problem;
  const fields = (p.errors || []).map((e) => `${e.pointer}: ${e.message}`)
    .filter((f) => !(p.detail || '').includes(f)).join('; ');
  return `${err.status} ${p.title || ''}${p.detail ? ` — ${p.detail}` : ''}${fields ? ` (${fields})` : ''}`;
}
