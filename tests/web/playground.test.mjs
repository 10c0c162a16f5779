// End-to-end tests of the playground page served by a real `shadelab serve`, driven by
// Playwright (playwright-core) in Debian's Chromium, headless. The test starts the server on an
// ephemeral loopback port and stops it; it waits on events (selectors, responses, page state),
// never on fixed sleeps. Screenshots of every panel go to SHADELAB_WEB_ARTIFACTS.
//
// Environment: SHADELAB_BIN (the shadelab binary, required), SHADELAB_WEB_ARTIFACTS (folder for
// screenshots; default: a temporary folder), SHADELAB_CHROMIUM (default /usr/bin/chromium).

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdirSync, mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { createInterface } from 'node:readline';
import { inflateSync } from 'node:zlib';

let chromium;
try {
  ({ chromium } = await import('playwright-core'));
} catch (err) {
  throw new Error(`playwright-core is not installed: run \`npm ci\` in tests/web (scripts/test.sh does) (${err.message})`);
}

const BIN = process.env.SHADELAB_BIN;
const CHROMIUM = process.env.SHADELAB_CHROMIUM || '/usr/bin/chromium';
const ARTIFACTS = process.env.SHADELAB_WEB_ARTIFACTS || mkdtempSync(path.join(tmpdir(), 'shadelab-web-'));
const TIMEOUT = 30_000;

let server;
let base;
let browser;

function startServer() {
  return new Promise((resolve, reject) => {
    assert.ok(BIN, 'SHADELAB_BIN must name the shadelab binary');
    const child = spawn(BIN, ['serve', '--host', '127.0.0.1', '--port', '0', '--workers', '2', '--io-threads', '1'], {
      stdio: ['ignore', 'pipe', 'inherit'],
    });
    child.once('error', reject);
    child.once('exit', (code) => reject(new Error(`shadelab exited early with ${code}`)));
    const lines = createInterface({ input: child.stdout });
    process.once('exit', () => child.kill('SIGKILL')); // never leave a server behind
    lines.on('line', (line) => {
      if (!line.includes('"listening"')) return;
      const { port } = JSON.parse(line);
      child.removeAllListeners('exit');
      resolve({ child, port });
    });
  });
}

before(async () => {
  mkdirSync(ARTIFACTS, { recursive: true });
  const started = await startServer();
  server = started.child;
  base = `http://127.0.0.1:${started.port}`;
  // launch() starts Chromium with a fresh, empty --user-data-dir of its own (a temporary folder it
  // deletes at close); it refuses one given in `args`.
  browser = await chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
});

after(async () => {
  await browser?.close();
  if (server && server.exitCode === null) {
    const exited = new Promise((resolve) => server.once('exit', resolve));
    server.kill('SIGTERM');
    await exited;
  }
});

/**
 * A fresh page (own context: no shared storage) that records console errors, page errors,
 * failed requests and error answers. `aborted` lists requests the page cancelled on purpose
 * (a newer input superseded them): these are not failures.
 */
async function open(hash = '', { locale = 'en-US', viewport = { width: 1600, height: 1000 } } = {}) {
  const context = await browser.newContext({ locale, viewport, deviceScaleFactor: 1 });
  const page = await context.newPage();
  page.setDefaultTimeout(TIMEOUT);
  const problems = { console: [], failed: [], status: [], aborted: [] };
  page.on('console', (m) => { if (m.type() === 'error') problems.console.push(m.text()); });
  page.on('pageerror', (e) => problems.console.push(String(e)));
  page.on('requestfailed', (r) => {
    const text = r.failure()?.errorText || '';
    (text.includes('ERR_ABORTED') ? problems.aborted : problems.failed).push(`${r.url()} ${text}`);
  });
  page.on('response', (r) => { if (r.status() >= 400) problems.status.push(`${r.status()} ${r.url()}`); });
  await page.goto(`${base}/${hash}`);
  await page.waitForSelector('body[data-ready="1"]');
  return { page, context, problems };
}

function assertClean(problems, { allowAborted = true } = {}) {
  assert.deepEqual(problems.console, [], 'console errors');
  assert.deepEqual(problems.failed, [], 'failed requests');
  assert.deepEqual(problems.status, [], 'error answers');
  if (!allowAborted) assert.deepEqual(problems.aborted, [], 'cancelled requests');
}

const shot = (page, name, selector = 'main') => page.locator(selector).screenshot({ path: path.join(ARTIFACTS, `${name}.png`) });

/**
 * Figures of an <img> as the browser decoded it, computed in the page (the pixels stay there):
 * distinct colours, the largest grey level, the pixels brighter than 200, the middle row's greys.
 */
async function imageStats(page, selector) {
  return page.$eval(selector, async (img) => {
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.naturalWidth;
    c.height = img.naturalHeight;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const { data, width, height } = g.getImageData(0, 0, c.width, c.height);
    const grey = (k) => (data[k * 4] + data[k * 4 + 1] + data[k * 4 + 2]) / 3;
    const colours = new Set();
    let maxGrey = 0;
    let bright = 0;
    for (let k = 0; k < width * height; k++) {
      colours.add((data[k * 4] << 16) | (data[k * 4 + 1] << 8) | data[k * 4 + 2]);
      maxGrey = Math.max(maxGrey, grey(k));
      if (grey(k) > 200) bright++;
    }
    const y = Math.floor(height / 2);
    const middleRow = Array.from({ length: width }, (_, x) => grey(y * width + x));
    return { width, height, colours: colours.size, maxGrey, bright, middleRow };
  });
}

async function shadingReady(page) {
  await page.waitForFunction(() => [...document.querySelectorAll('#panel-shading figure.render')]
    .every((f) => f.dataset.ready === '1' && !f.classList.contains('busy')));
}

test('the page loads with no console errors or failed requests; every panel shows', async () => {
  const { page, context, problems } = await open();
  await shadingReady(page);
  await page.waitForSelector('#cosn-plot svg path.series');
  assert.equal(await page.locator('[role=tab][aria-selected=true]').getAttribute('data-panel'), 'shading');
  // The figures carry the service's timings.
  for (const m of ['flat', 'gouraud', 'phong']) {
    assert.match(await page.locator(`[data-shading=${m}] .time`).innerText(), /\d+(\.\d)? ms/);
  }
  await shot(page, 'shading');
  assertClean(problems, { allowAborted: false });
  await context.close();
});

test('moving the n slider changes the Phong image: a larger n gives a smaller highlight', async () => {
  const { page, context, problems } = await open();
  await shadingReady(page);
  const bright = async () => (await imageStats(page, '[data-shading=phong] img')).bright;
  const before = await page.getAttribute('[data-shading=phong] img', 'src');
  const brightBefore = await bright();
  const slider = page.locator('#shading-controls input[name=n]');
  await slider.focus();
  const answered = page.waitForResponse((r) => r.url().endsWith('/v1/render') && r.request().postDataJSON().shading === 'phong'
    && r.request().postDataJSON().materials.m.shininess === 200);
  await page.keyboard.press('End'); // n = 200, as a keyboard user moves a slider
  await answered;
  await page.waitForFunction((old) => document.querySelector('[data-shading=phong] img').src !== old, before);
  await shadingReady(page);
  assert.equal(await slider.inputValue(), '200');
  assert.equal(await page.locator('#shading-controls output').first().innerText(), '200');
  const brightAfter = await bright();
  // cosⁿ narrows with n (the lecture's plot): the bright area must shrink clearly.
  assert.ok(brightAfter < brightBefore * 0.6, `bright pixels ${brightBefore} -> ${brightAfter}`);
  assertClean(problems);
  await context.close();
});

test('renders follow the controls without flooding: 30 slider moves make one request per image', async () => {
  const { page, context, problems } = await open();
  await shadingReady(page);
  const sent = [];
  page.on('request', (r) => { if (r.url().endsWith('/v1/render')) sent.push(r.postDataJSON()); });
  // 30 input events in one task, as a fast drag produces them: the debounce keeps the last.
  await page.$eval('#shading-controls input[name=n]', (input) => {
    for (let n = 101; n <= 130; n++) {
      input.value = String(n);
      input.dispatchEvent(new Event('input', { bubbles: true }));
    }
  });
  await page.waitForFunction(() => [...document.querySelectorAll('#panel-shading figure.render img')]
    .every((img) => img.alt.endsWith('n = 130')));
  await shadingReady(page);
  assert.deepEqual(sent.map((b) => [b.shading, b.materials.m.shininess]).sort(),
    [['flat', 130], ['gouraud', 130], ['phong', 130]]);
  assertClean(problems);
  await context.close();
});

test('flat, Gouraud and Phong differ where the lecture says', async () => {
  // A coarse sphere (8 segments) lit so that the highlight falls inside a face.
  const { page, context, problems } = await open('#panel=shading&shading.seg=8&shading.n=40&shading.lx=2&shading.ly=2.5&shading.lz=8');
  await shadingReady(page);
  const [flat, gouraud, phong] = await Promise.all(['flat', 'gouraud', 'phong']
    .map((m) => imageStats(page, `[data-shading=${m}] img`)));
  const colours = (d) => d.colours;
  const maxLuma = (d) => d.maxGrey;
  // Flat: one intensity per face, so the faces are distinct: an 8-segment sphere shows at most
  // its 32 faces (+ the background).
  assert.ok(colours(flat) <= 33, `flat shows ${colours(flat)} colours`);
  // Gouraud interpolates across the faces: intensities vary inside them, many more colours.
  assert.ok(colours(gouraud) > 8 * colours(flat), `gouraud shows ${colours(gouraud)} colours, flat ${colours(flat)}`);
  // Phong evaluates the model per pixel: the highlight inside a face, which Gouraud's vertex
  // intensities miss, is there and brighter.
  assert.ok(maxLuma(phong) > maxLuma(gouraud) + 20, `max phong ${maxLuma(phong)}, gouraud ${maxLuma(gouraud)}`);
  assertClean(problems);
  await context.close();
});

test('Mach bands: the profile under the strips is a staircase read from the image', async () => {
  const { page, context, problems } = await open('#panel=mach&mach.steps=6');
  await page.waitForSelector('#panel-mach[data-ready="1"]');
  const d = await imageStats(page, '#panel-mach .mach img');
  // The middle row of the service's image has exactly 6 levels, rising left to right.
  const levels = [];
  for (const v of d.middleRow) if (!levels.length || levels[levels.length - 1] !== v) levels.push(v);
  assert.equal(levels.length, 6, `levels ${levels}`);
  assert.deepEqual([...levels].sort((a, b) => a - b), levels);
  // The plot draws that profile with axes and a legend.
  await page.waitForSelector('#mach-plot svg .legend text');
  assert.equal(await page.locator('#mach-plot svg path.series').count(), 2);
  await shot(page, 'mach');
  assertClean(problems);
  await context.close();
});

test('a rotation problem shows its steps typeset, and a wrong answer gets the checker\'s feedback', async () => {
  const { page, context, problems } = await open('#panel=rotation&rotation.set=v1&rotation.problem=1.2');
  await page.waitForSelector('#panel-rotation[data-ready="1"]');
  // T(-c), R_x(60), T(c): three steps, each typeset by KaTeX (MathML and HTML).
  await page.waitForSelector('#panel-rotation .steps li .katex');
  assert.equal(await page.locator('#panel-rotation .steps li .katex').count(), 3);
  assert.equal(await page.locator('#panel-rotation .steps li .katex-mathml').count(), 3);
  assert.ok(await page.locator('#panel-rotation .composite .katex').count() >= 2);
  // The composite of 1.2 has √3 entries (exact forms): KaTeX's MathML keeps the TeX it typeset.
  const composite = await page.locator('#panel-rotation .composite annotation').first().textContent();
  assert.match(composite, /\\sqrt\{3\}/);
  await page.click('#rot-answer [data-action=identity]');
  const checked = page.waitForResponse((r) => r.url().endsWith('/v1/check'));
  await page.click('#rot-answer button[type=submit]');
  const answer = await (await checked).json();
  assert.equal(answer.correct, false);
  await page.waitForSelector('#rot-answer .feedback.bad .verdict');
  assert.ok(await page.locator('#rot-answer input[aria-invalid=true]').count() > 0);
  await shot(page, 'rotation');
  assertClean(problems);
  await context.close();
});

test('the shared URL restores the state', async () => {
  const first = await open();
  await shadingReady(first.page);
  await first.page.selectOption('#shading-controls select[name=obj]', 'torus');
  await first.page.locator('#shading-controls input[name=n]').fill('77');
  await first.page.click('[data-lang=ru]');
  await first.page.click('#tab-rotation');
  await first.page.waitForSelector('#panel-rotation[data-ready="1"]');
  await first.page.click('#panel-rotation .chip:nth-child(3)');
  await first.page.waitForFunction(() => location.hash.includes('rotation.problem=1.3'));
  const link = first.page.url();
  await first.context.close();

  const second = await open(new URL(link).hash, { locale: 'en-US' });
  const { page } = second;
  await page.waitForSelector('#panel-rotation[data-ready="1"]');
  assert.equal(await page.getAttribute('html', 'lang'), 'ru');
  assert.equal(await page.locator('[role=tab][aria-selected=true]').getAttribute('data-panel'), 'rotation');
  assert.ok(await page.locator('#panel-rotation .chip:nth-child(3) input').isChecked());
  assert.match(await page.locator('#panel-rotation .problem-text').innerText(), /^1\.3\./);
  await page.click('#tab-shading');
  await shadingReady(page);
  assert.equal(await page.locator('#shading-controls select[name=obj]').inputValue(), 'torus');
  assert.equal(await page.locator('#shading-controls input[name=n]').inputValue(), '77');
  assertClean(second.problems);
  await second.context.close();
});

test('the language switch changes the texts; the default follows the browser', async () => {
  const ru = await open('', { locale: 'ru-RU' });
  assert.equal(await ru.page.getAttribute('html', 'lang'), 'ru');
  assert.equal(await ru.page.locator('#tab-shading').innerText(), 'Закраска');
  await ru.page.click('[data-lang=en]');
  assert.equal(await ru.page.getAttribute('html', 'lang'), 'en');
  assert.equal(await ru.page.locator('#tab-shading').innerText(), 'Shading');
  assert.equal(await ru.page.locator('#panel-shading h2').innerText(), 'One scene: flat, Gouraud and Phong shading');
  assert.equal(await ru.page.getAttribute('[data-lang=en]', 'aria-pressed'), 'true');
  await ru.page.click('[data-lang=ru]');
  assert.equal(await ru.page.locator('[data-shading=flat] figcaption strong').innerText(), 'Однотонная');
  // The plot's legend follows too.
  await ru.page.waitForSelector('#cosn-plot svg .legend text');
  assert.match(await ru.page.locator('#cosn-plot svg').textContent(), /текущее/);
  assertClean(ru.problems);
  await ru.context.close();
});

test('the tabs work from the keyboard', async () => {
  const { page, context, problems } = await open();
  await page.focus('#tab-shading');
  await page.keyboard.press('ArrowRight');
  assert.equal(await page.evaluate(() => document.activeElement.id), 'tab-mach');
  assert.equal(await page.isVisible('#panel-mach'), true);
  assert.equal(await page.isVisible('#panel-shading'), false);
  await page.keyboard.press('End');
  assert.equal(await page.evaluate(() => document.activeElement.id), 'tab-rotation');
  await page.waitForSelector('#panel-rotation[data-ready="1"]');
  assertClean(problems);
  await context.close();
});

/** Pixel centres inside the polygon by the even-odd rule with the API's half-open conventions. */
function bruteForceParity(contours, width, height) {
  let n = 0;
  for (let j = 0; j < height; j++) {
    const y = j + 0.5;
    for (let i = 0; i < width; i++) {
      const x = i + 0.5;
      let inside = false;
      for (const c of contours) {
        for (let k = 0; k < c.length; k++) {
          let [x0, y0] = c[k];
          let [x1, y1] = c[(k + 1) % c.length];
          if (y0 > y1) [x0, y0, x1, y1] = [x1, y1, x0, y0];
          if (y0 <= y && y < y1 && x0 + ((y - y0) * (x1 - x0)) / (y1 - y0) <= x) inside = !inside;
        }
      }
      if (inside) n++;
    }
  }
  return n;
}

/** The colour the canvas shows at the centre of raster pixel (i, j) of a W×H raster view. */
async function canvasCell(page, selector, i, j, W, H) {
  return page.$eval(selector, (c, [ci, cj, cw, ch]) => {
    const g = c.getContext('2d');
    const x = Math.floor(((ci + 0.5) / cw) * c.width);
    const y = Math.floor(((cj + 0.5) / ch) * c.height);
    return Array.from(g.getImageData(x, y, 1, 1).data.slice(0, 3));
  }, [i, j, W, H]);
}

test('parity fill: a clicked polygon fills and its steps advance row by row', async () => {
  const { page, context, problems } = await open('#panel=parity');
  await page.waitForSelector('#panel-parity[data-ready="1"]');
  await page.click('#parity-controls [data-action=clear]');
  const canvas = page.locator('#parity-canvas');
  const box = await canvas.boundingBox();
  const quad = [[5, 5], [35, 8], [30, 26], [8, 22]];
  for (const [x, y] of quad) {
    await canvas.click({ position: { x: (x / 40) * box.width, y: (y / 30) * box.height } });
  }
  const stepsAnswer = page.waitForResponse((r) => r.url().endsWith('/v1/fill') && r.request().postDataJSON().visualize === 'steps'
    && r.request().postDataJSON().shapes[0]?.contours[0]?.length === 4);
  await page.click('#parity-controls [data-action=close]');
  const record = await (await stepsAnswer).json();
  assert.deepEqual(JSON.parse((await stepsAnswer).request().postData()).shapes[0].contours, [quad]);
  await page.waitForFunction(() => Number(document.querySelector('#panel-parity').dataset.steps) > 0);
  // The service's rows are the rows the polygon spans: a convex quad crosses every row twice,
  // and the spans add up to the even-odd count of pixel centres, computed here by brute force.
  const rows = record.fills[0].rows;
  assert.equal(rows.length, 26 - 5);
  assert.ok(rows.every((r) => r.crossings.length === 2));
  const spanPixels = rows.reduce((n, r) => n + r.spans.reduce((m, s) => m + s.x1 - s.x0, 0), 0);
  assert.equal(spanPixels, bruteForceParity([quad], 40, 30));
  // What the page shows: the first row, its two crossings; then the next row.
  const heading = page.locator('#panel-parity .step-info h3');
  assert.match(await heading.innerText(), /y = 5\b/);
  assert.match(await page.locator('#panel-parity .step-info dl').innerText(), /1: x = .*2: x = /s);
  await page.click('#parity-controls [data-action=next]');
  assert.match(await heading.innerText(), /y = 6\b/);
  await page.click('#parity-controls [data-action=last]');
  assert.match(await heading.innerText(), /y = 25\b/);
  // The service's image is on the canvas: an inside pixel off the current row is the fill colour.
  const [r, g, b] = await canvasCell(page, '#parity-canvas', 20, 15, 40, 30);
  assert.ok(b > 200 && r < 120, `inside pixel ${r},${g},${b}`);
  assert.match(page.url(), /parity\.c=5%2C5/);
  await shot(page, 'parity');
  assertClean(problems);
  await context.close();
});

test('seed fill: the animation runs for 4- and 8-connectivity and differs at the diagonal gap', async () => {
  const { page, context, problems } = await open('#panel=seed&seed.conn=4&seed.method=stack');
  const panel = page.locator('#panel-seed');
  const run = async () => {
    await page.waitForSelector('#panel-seed[data-ready="1"]');
    const total = Number(await panel.getAttribute('data-total'));
    assert.ok(total > 0);
    await page.click('#seed-controls [data-action=play]');
    await page.waitForFunction((n) => document.querySelector('#panel-seed').dataset.step === String(n), total, { timeout: 60_000 });
    return { total, filled: Number(await panel.getAttribute('data-filled')) };
  };
  // The preset: a 32×24 frame, a wall at x = 15 (rows 0..11) and x = 16 (rows 12..23); the open
  // pixels (15, 12) and (16, 11) touch only at a corner.
  const four = await run();
  assert.equal(four.filled, 14 * 22 + 11); // the left room alone
  const other = await canvasCell(page, '#seed-canvas', 25, 5, 32, 24);
  assert.deepEqual(other, [255, 255, 255], 'the right room stays unfilled with 4 neighbours');
  assert.match(await page.locator('#panel-seed .step-info .stack').innerText(), /\(0\)|empty/);
  await shot(page, 'seed-4');

  const answered = page.waitForResponse((r) => r.url().endsWith('/v1/fill') && r.request().postDataJSON().connectivity === 8);
  await page.check('#seed-controls input[name=conn][value="8"]');
  await answered;
  await page.waitForFunction(() => document.querySelector('#panel-seed').dataset.step === '0');
  const eight = await run();
  assert.equal(eight.filled, 30 * 22 - 22); // through the gap: every open pixel
  const leaked = await canvasCell(page, '#seed-canvas', 25, 5, 32, 24);
  assert.notDeepEqual(leaked, [255, 255, 255], 'the 8-connected fill leaks into the right room');
  assert.ok(eight.total > four.total);
  // Half way, the stack holds pixels: the lecture's pixel stack.
  await page.locator('#seed-controls input[name=step]').fill(String(Math.floor(eight.total / 2)));
  assert.doesNotMatch(await page.locator('#panel-seed .step-info .stack').innerText(), /\(0\)/);
  await shot(page, 'seed');
  assertClean(problems);
  await context.close();
});

test('"copy image link" gives a GET URL answering the same bytes as the POST', async () => {
  const { page, context, problems } = await open();
  await context.grantPermissions(['clipboard-read', 'clipboard-write'], { origin: base });
  await shadingReady(page);
  const posted = [];
  page.on('request', (r) => { if (r.url().endsWith('/v1/render')) posted.push(r.postDataJSON()); });
  await page.locator('#shading-controls input[name=n]').fill('64');
  await shadingReady(page);
  await page.click('[data-shading=phong] [data-action=copy]');
  await page.waitForFunction(() => document.body.dataset.lastImageLink);
  const link = await page.evaluate(() => document.body.dataset.lastImageLink);
  assert.equal(await page.evaluate(() => navigator.clipboard.readText()), link);
  const url = new URL(link);
  assert.equal(url.pathname, '/v1/render.png');
  // The scene is the POST body, deflated (zlib) and base64url-encoded, as the browser made it.
  const scene = JSON.parse(inflateSync(Buffer.from(url.searchParams.get('scene'), 'base64url')).toString());
  const phongBody = posted.filter((b) => b.shading === 'phong').at(-1);
  assert.deepEqual(scene, phongBody);
  const viaGet = await page.request.get(link);
  assert.equal(viaGet.status(), 200);
  assert.equal(viaGet.headers()['content-type'], 'image/png');
  assert.match(viaGet.headers()['cache-control'], /immutable/);
  const viaPost = await page.request.post(`${base}/v1/render`, { data: scene, headers: { Accept: 'image/png' } });
  assert.ok(Buffer.compare(await viaGet.body(), await viaPost.body()) === 0, 'GET and POST bytes differ');
  assert.equal(viaGet.headers().etag, viaPost.headers().etag);
  assertClean(problems);
  await context.close();
});
