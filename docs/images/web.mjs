// The README's picture of the browser page (docs/images/web.png): the showcase at the page's
// default 480×360 split against the exact reference, after 16 still frames accumulated, in
// headless Chromium on SwiftShader. Needs web/dist (web/build.sh) and web/test's puppeteer-core
// (cd web/test && npm ci). Usage: node docs/images/web.mjs (a few minutes on 2 cores).
import path from 'node:path';
import { launch, serve } from '../../web/test/chromium.mjs';

const repo = path.resolve(path.dirname(new URL(import.meta.url).pathname), '../..');
const server = await serve(repo);
const chromium = await launch();
const { base } = server;
const { browser } = chromium;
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
  await chromium.close();
  server.close();
}
