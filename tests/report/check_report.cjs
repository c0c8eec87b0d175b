// Opens a polygmap report.html in headless Chromium (playwright-core driving Debian's
// /usr/bin/chromium) and prints one JSON object with what the page did:
//   node check_report.cjs REPORT.html TRUTH.json SCREENSHOT.png NODE_MODULES_DIR
// TRUTH.json is the run.json (or suite.json) the page was made from; every element with
// data-key="<dotted path>" is compared with TRUTH[path] to the decimals the page shows.
// Output: {errors, requests, ready, checked, mismatches, missingKeys, plots, canvas: {w, h, mean,
// std, colours}, canvasAfterSlider: {...}, sliderChanged, perception: [{series, legend}], physicsPlots}
'use strict';
const path = require('node:path');
const fs = require('node:fs');

const [htmlPath, truthPath, shotPath, nodeModules] = process.argv.slice(2);
const { chromium } = require(path.join(nodeModules, 'playwright-core'));
const truth = JSON.parse(fs.readFileSync(truthPath, 'utf8'));

const get = (o, p) => p.split('.').reduce((x, k) => (x === null || x === undefined ? undefined : x[k]), o);

function compare(key, text) {
  const v = get(truth, key);
  if (v === undefined) return `${key}: not in ${path.basename(truthPath)} (page shows '${text}')`;
  if (typeof v === 'number') {
    const m = /^-?\d+(\.(\d+))?$/.exec(text.trim());
    if (!m) return `${key}: page shows '${text}', file has ${v}`;
    const decimals = m[2] ? m[2].length : 0;
    const tol = 0.5 * Math.pow(10, -decimals) + 1e-9;
    return Math.abs(Number(text) - v) <= tol ? null : `${key}: page shows ${text}, file has ${v}`;
  }
  return String(v) === text ? null : `${key}: page shows '${text}', file has '${v}'`;
}

// Mean, standard deviation (of luminance) and number of distinct colours of a PNG, decoded by
// the browser itself (no PNG library needed).
async function imageStats(page, png) {
  return page.evaluate(async (b64) => {
    const img = new Image();
    img.src = 'data:image/png;base64,' + b64;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let s = 0, s2 = 0;
    const colours = new Set();
    const n = d.length / 4;
    for (let i = 0; i < d.length; i += 4) {
      const l = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
      s += l; s2 += l * l;
      if (colours.size < 5000) colours.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    }
    const mean = s / n;
    return { w: c.width, h: c.height, mean, std: Math.sqrt(Math.max(0, s2 / n - mean * mean)), colours: colours.size };
  }, png.toString('base64'));
}

(async () => {
  const out = { errors: [], requests: [], ready: null, checked: 0, mismatches: [], keys: [], plots: 0 };
  const userDataDir = fs.mkdtempSync(path.join(require('node:os').tmpdir(), 'polygmap-chromium-'));
  let context;
  try {
    // A persistent context so that the profile is our fresh, empty --user-data-dir.
    context = await chromium.launchPersistentContext(userDataDir, {
      executablePath: process.env.POLYGMAP_CHROMIUM || '/usr/bin/chromium',
      headless: true,
      timeout: 30000,
      viewport: { width: 1280, height: 900 },
      args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
        '--disable-component-update', '--disable-sync', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
    });
    const page = context.pages()[0] || (await context.newPage());
    page.on('pageerror', (e) => out.errors.push(`pageerror: ${e.message}`));
    page.on('console', (m) => { if (m.type() === 'error') out.errors.push(`console.error: ${m.text()}`); });
    // Offline: the page may load nothing but itself.
    await page.route('**/*', (route) => {
      const u = route.request().url();
      if (u.startsWith('file:') || u.startsWith('data:') || u.startsWith('blob:')) return route.continue();
      out.requests.push(u);
      return route.abort();
    });
    await page.goto('file://' + path.resolve(htmlPath), { waitUntil: 'load', timeout: 30000 });
    await page.waitForFunction(() => document.body.dataset.ready, null, { timeout: 30000 });
    out.ready = await page.evaluate(() => document.body.dataset.ready);
    const cells = await page.$$eval('[data-key]', (els) => els.map((e) => [e.getAttribute('data-key'), e.textContent]));
    for (const [key, text] of cells) {
      out.checked++;
      out.keys.push(key);
      const m = compare(key, text);
      if (m) out.mismatches.push(m);
    }
    out.plots = await page.$$eval('.uplot', (els) => els.length);
    out.physicsPlots = await page.$$eval('#physics-plots .uplot', (els) => els.length);
    // The per-frame perception plot: its series (one per stage) and the points of each drawn.
    out.perception = await page.$$eval('#perception-plots .plot', (els) => els.map((e) => ({
      series: Number(e.dataset.series), legend: [...e.querySelectorAll('.u-legend .u-label')]
        .map((x) => x.textContent.trim()).filter((x) => x),
    })));
    out.title = await page.title();
    const canvas = await page.$('#view3d-canvas');
    if (canvas) {
      await page.waitForTimeout(300);
      out.canvas = await imageStats(page, await canvas.screenshot());
      // Replay: the slider at the start must change the picture (robot back at the start).
      const before = await canvas.screenshot();
      await page.$eval('#time-slider', (s) => { s.value = s.min; s.dispatchEvent(new Event('input')); });
      await page.waitForTimeout(200);
      const after = await canvas.screenshot();
      out.canvasAfterSlider = await imageStats(page, after);
      out.sliderChanged = !before.equals(after);
      await page.$eval('#time-slider', (s) => { s.value = s.max; s.dispatchEvent(new Event('input')); });
      await page.waitForTimeout(200);
    }
    await page.screenshot({ path: shotPath, fullPage: true });
  } catch (e) {
    out.errors.push(`driver: ${e && e.message ? e.message.split('\n')[0] : e}`);
  } finally {
    if (context) await context.close().catch(() => {});
    fs.rmSync(userDataDir, { recursive: true, force: true });
  }
  process.stdout.write(JSON.stringify(out) + '\n');
})();
