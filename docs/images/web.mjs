// The README's picture of the browser page (docs/images/web.png): the showcase at the page's
// default 480×360 split against the exact reference, after 16 still frames accumulated, in
// headless Chromium on SwiftShader. Needs web/dist (web/build.sh) and web/test's puppeteer-core
// (cd web/test && npm ci). Usage: node docs/images/web.mjs (a few minutes on 2 cores).
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';

const repo = path.resolve(path.dirname(new URL(import.meta.url).pathname), '../..');
const require = createRequire(path.join(repo, 'web/test/package.json'));
const puppeteer = require('puppeteer-core');

const types = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm',
  '.css': 'text/css', '.json': 'application/json', '.toml': 'text/plain' };
const server = http.createServer((req, res) => {
  const file = path.join(repo, decodeURIComponent(new URL(req.url, 'http://127.0.0.1').pathname));
  if (!file.startsWith(repo) || !fs.existsSync(file) || !fs.statSync(file).isFile()) {
    res.writeHead(404).end();
    return;
  }
  res.writeHead(200, { 'content-type': types[path.extname(file)] || 'application/octet-stream' });
  fs.createReadStream(file).pipe(res);
});
await new Promise((done) => server.listen(0, '127.0.0.1', done));
const base = `http://127.0.0.1:${server.address().port}`;
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'sdf-vao-chromium-'));
const browser = await puppeteer.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  userDataDir: profile,
  args: ['--no-sandbox', '--disable-gpu-sandbox', '--enable-unsafe-webgpu',
    '--enable-features=Vulkan', '--use-vulkan=swiftshader', '--use-angle=swiftshader',
    '--use-webgpu-adapter=swiftshader', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--disable-quic'],
});
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 640 });
  await page.goto(`${base}/web/dist/index.html?scene=scenes/showcase.toml&split=reference&accumulate=16`);
  await page.waitForFunction(() => Number(document.querySelector('#canvas').dataset.accumulated) >= 16
    || document.querySelector('#errors').textContent !== '', { timeout: 900000, polling: 1000 });
  const errors = await page.$eval('#errors', (e) => e.textContent);
  if (errors) throw new Error(errors);
  await page.screenshot({ path: path.join(repo, 'docs/images/web.png') });
  console.log('wrote docs/images/web.png');
} finally {
  await browser.close();
  server.close();
  fs.rmSync(profile, { recursive: true, force: true });
}
