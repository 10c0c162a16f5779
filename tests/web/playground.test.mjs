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
