// The browser viewer in headless Chromium, WebGPU on its SwiftShader adapter: the showcase at
// 160×120 against the native GPU render, a broken scene's located error over the last picture,
// and an edit's re-render with its latency. Usage: node browser.mjs REPO OUT NATIVE_PNG.
// Writes OUT/browser.json and screenshots; exits 1 on a failed check.
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import puppeteer from 'puppeteer-core';

const [repo, out, native] = process.argv.slice(2);
fs.mkdirSync(out, { recursive: true });
const types = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm',
  '.css': 'text/css', '.json': 'application/json', '.png': 'image/png', '.toml': 'text/plain' };
const server = http.createServer((req, res) => {
  const url = new URL(req.url, 'http://127.0.0.1');
  const file = path.join(repo, decodeURIComponent(url.pathname));
  if (!file.startsWith(repo) || !fs.existsSync(file) || !fs.statSync(file).isFile()) {
    res.writeHead(404).end();
    return;
  }
  res.writeHead(200, { 'content-type': types[path.extname(file)] || 'application/octet-stream' });
  fs.createReadStream(file).pipe(res);
});
await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
const base = `http://127.0.0.1:${server.address().port}`;
// The flags that give headless Chromium a WebGPU canvas here (shared/notes/wgpu-here.md).
const browser = await puppeteer.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  userDataDir: fs.mkdtempSync(path.join(os.tmpdir(), 'sdf-vao-chromium-')),
  args: ['--no-sandbox', '--disable-gpu-sandbox', '--enable-unsafe-webgpu',
    '--enable-features=Vulkan', '--use-vulkan=swiftshader', '--use-angle=swiftshader',
    '--use-webgpu-adapter=swiftshader', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--disable-quic'],
});
const results = { checks: [] };
const check = (name, ok, detail) => {
  results.checks.push({ name, ok, detail });
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${name}: ${JSON.stringify(detail)}`);
};
try {
  const page = await browser.newPage();
  page.on('console', (m) => console.log(`page: ${m.text()}`));
  await page.setViewport({ width: 1280, height: 720 });
  const started = Date.now();
  await page.goto(`${base}/web/dist/index.html?scene=scenes/showcase.toml&size=160x120`);
  const frames = () => page.$eval('#canvas', (c) => Number(c.dataset.frames));
  await page.waitForFunction(
    () => Number(document.querySelector('#canvas').dataset.frames) >= 1
      || document.querySelector('#errors').textContent !== '',
    { timeout: 180000 });
  results.first_frame_ms = Date.now() - started;
  results.adapter = await page.$eval('#adapter', (e) => e.textContent);
  check('first frame', (await frames()) >= 1, await page.$eval('#errors', (e) => e.textContent));
  await page.screenshot({ path: path.join(out, 'page.png') });
  fs.writeFileSync(path.join(out, 'canvas.png'), Buffer.from(
    (await page.$eval('#canvas', (c) => c.toDataURL('image/png'))).split(',')[1], 'base64'));

  // Against the native GPU render: |Δ| ≤ 2/255 on ≥ 99.5% of the pixels (the GPU's own
  // tolerance against the CPU mirror, docs/regress.md).
  fs.copyFileSync(native, path.join(out, 'native.png'));
  const nativeUrl = `/${path.relative(repo, path.join(out, 'native.png'))}`;
  const diff = await page.evaluate(async (url) => {
    const img = new Image();
    img.src = url;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width;
    c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const a = g.getImageData(0, 0, c.width, c.height).data;
    const canvas = document.querySelector('#canvas');
    const b = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
    if (a.length !== b.length) return { sizes: [a.length, b.length] };
    let within = 0;
    let largest = 0;
    for (let i = 0; i < a.length; i += 4) {
      const d = Math.max(Math.abs(a[i] - b[i]), Math.abs(a[i + 1] - b[i + 1]),
        Math.abs(a[i + 2] - b[i + 2]));
      largest = Math.max(largest, d);
      if (d <= 2) within += 1;
    }
    return { pixels: a.length / 4, within: within / (a.length / 4), largest };
  }, nativeUrl);
  results.diff = diff;
  check('matches the native GPU render', diff.within >= 0.995, diff);

  // A broken scene: its located error, and the last picture kept.
  const before = await page.$eval('#canvas', (c) => c.toDataURL());
  const good = await page.$eval('#editor', (e) => e.value);
  const setText = (text) => page.$eval('#editor', (e, t) => {
    e.value = t;
    window.editedAt = performance.now();
    e.dispatchEvent(new Event('input'));
  }, text);
  await setText(good.replace('[camera]', '[camera]\nfov_y = "wide"'));
  await page.waitForFunction(() => document.querySelector('#errors').textContent !== '',
    { timeout: 60000 });
  const error = await page.$eval('#errors', (e) => e.textContent);
  const kept = (await page.$eval('#canvas', (c) => c.toDataURL())) === before;
  await page.screenshot({ path: path.join(out, 'error.png') });
  check('a broken scene shows its located error', /showcase\.toml:\d+:\d+: /.test(error), error);
  check('and keeps the last picture', kept, kept);

  // An edit re-renders: the time from the edit to the new frame (250 ms of it the debounce).
  const count = await frames();
  await setText(good.replace(/^sky = .*$/m, 'sky = [0.9, 0.5, 0.3]'));
  await page.waitForFunction((n) => Number(document.querySelector('#canvas').dataset.frames) > n,
    { timeout: 60000 }, count);
  results.edit_to_frame_ms = await page.evaluate(() => performance.now() - window.editedAt);
  const changed = (await page.$eval('#canvas', (c) => c.toDataURL())) !== before;
  check('an edit re-renders', changed, { edit_to_frame_ms: results.edit_to_frame_ms });
  await page.screenshot({ path: path.join(out, 'edited.png') });
} catch (e) {
  check('the page ran', false, String(e));
} finally {
  await browser.close();
  server.close();
}
results.passed = results.checks.every((c) => c.ok);
fs.writeFileSync(path.join(out, 'browser.json'), JSON.stringify(results, null, 2));
process.exit(results.passed ? 0 : 1);
