// The browser viewer in headless Chromium, WebGPU on its SwiftShader adapter: the showcase at
// 160×120 against the native GPU render, a broken scene's located error over the last picture,
// an edit's re-render with its latency, compare mode's split and heat map against native renders
// of the reference, the HUD's GPU times, a scene whose environment map is fetched by URL, and a
// still view's accumulation against the native `--accumulate 16`; the n and R fields showing the
// scene's values, a render sized to the panel in device pixels, a shared link that restores the
// page (and one damaged or edited by hand), Save PNG, and a recorded WebM orbit.
// Usage: node browser.mjs REPO OUT NATIVE_DIR (the PNGs run.sh renders natively).
// Writes OUT/browser.json and screenshots; exits 1 on a failed check.
import fs from 'node:fs';
import zlib from 'node:zlib';
import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { launch, serve } from './chromium.mjs';

const [repo, out, nativeDir] = process.argv.slice(2);
const native = path.join(nativeDir, 'native-gpu.png');

// PNG's Paeth predictor.
function paeth(a, b, c) {
  const p = a + b - c;
  const [pa, pb, pc] = [Math.abs(p - a), Math.abs(p - b), Math.abs(p - c)];
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

// A PNG (8 or 16 bits, grey or RGB, not interlaced, as `sdf-vao render` writes them) as
// { width, height, channels, max, data } with one number a sample.
function readPng(file) {
  const bytes = fs.readFileSync(file);
  let pos = 8;
  let header;
  const idat = [];
  while (pos < bytes.length) {
    const length = bytes.readUInt32BE(pos);
    const type = bytes.toString('ascii', pos + 4, pos + 8);
    const body = bytes.subarray(pos + 8, pos + 8 + length);
    if (type === 'IHDR') header = body;
    if (type === 'IDAT') idat.push(body);
    pos += 12 + length;
  }
  const width = header.readUInt32BE(0);
  const height = header.readUInt32BE(4);
  const depth = header[8];
  const channels = { 0: 1, 2: 3, 4: 2, 6: 4 }[header[9]];
  const bpp = channels * depth / 8;
  const stride = width * bpp;
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const rows = Buffer.alloc(stride * height);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let i = 0; i < stride; i++) {
      const a = i >= bpp ? rows[y * stride + i - bpp] : 0;
      const b = y > 0 ? rows[(y - 1) * stride + i] : 0;
      const c = i >= bpp && y > 0 ? rows[(y - 1) * stride + i - bpp] : 0;
      rows[y * stride + i] = (line[i] + [0, a, b, (a + b) >> 1, paeth(a, b, c)][filter]) & 255;
    }
  }
  const data = [];
  for (let i = 0; i < rows.length; i += depth / 8) {
    data.push(depth === 16 ? rows.readUInt16BE(i) : rows[i]);
  }
  return { width, height, channels, max: depth === 16 ? 65535 : 255, data };
}

// Pixels of `a` (RGBA, 8 bits: the canvas) and `b` (a native PNG) in columns [x0, x1) within
// 2/255 on every channel: the GPU's own tolerance against the CPU mirror (docs/regress.md).
function agreement(a, b, x0, x1) {
  let within = 0;
  let largest = 0;
  let pixels = 0;
  for (let y = 0; y < b.height; y++) {
    for (let x = x0; x < x1; x++) {
      const i = y * b.width + x;
      let d = 0;
      for (let c = 0; c < 3; c++) d = Math.max(d, Math.abs(a[4 * i + c] - b.data[3 * i + c]));
      largest = Math.max(largest, d);
      within += d <= 2;
      pixels += 1;
    }
  }
  return { pixels, within: within / pixels, largest };
}

// FLIP's magma ramp as `magma::magma()` writes it in 8 bits, read from src/magma.rs.
function magma() {
  const text = fs.readFileSync(path.join(repo, 'src/magma.rs'), 'utf8');
  const table = text.slice(text.indexOf('pub const MAGMA'));
  return [...table.matchAll(/\[([-\d.e]+), ([-\d.e]+), ([-\d.e]+)\]/g)].slice(0, 256)
    .map((m) => [1, 2, 3].map((k) => Math.floor(Math.min(1, Math.max(0, Number(m[k]))) * 255 + 0.5)));
}
fs.mkdirSync(out, { recursive: true });
const server = await serve(repo);
const base = server.base;
const chromium = await launch();
const browser = chromium.browser;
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
  // One frame a view (accumulate=1): each check reads the picture of the frame it waited for.
  await page.goto(`${base}/web/dist/index.html?scene=scenes/showcase.toml&size=160x120&accumulate=1&readback=1`);
  const frames = () => page.$eval('#canvas', (c) => Number(c.dataset.frames));
  const pixelsOf = async () => page.$eval('#canvas',
    (c) => Array.from(c.getContext('2d').getImageData(0, 0, c.width, c.height).data));
  // Waits for the frame after `n`, or a new error.
  const nextFrame = (n) => page.waitForFunction((k) => Number(document.querySelector('#canvas')
    .dataset.frames) > k || document.querySelector('#errors').textContent !== '',
  { timeout: 180000 }, n);

  await page.waitForFunction(
    () => Number(document.querySelector('#canvas').dataset.frames) >= 1
      || document.querySelector('#errors').textContent !== '',
    { timeout: 180000 });
  results.first_frame_ms = Date.now() - started;
  results.adapter = await page.$eval('#adapter', (e) => e.textContent);
  check('first frame', (await frames()) >= 1, await page.$eval('#errors', (e) => e.textContent));
  // The fields show the scene's own n and R (read here from the file) where they are not set.
  const showcase = fs.readFileSync(path.join(repo, 'scenes', 'showcase.toml'), 'utf8');
  const own = (key) => showcase.match(new RegExp(`^${key} = ([0-9.]+)$`, 'm'))[1];
  const fields = await page.evaluate(() => [document.querySelector('#samples').value,
    document.querySelector('#radius').value]);
  check('n and R show the scene\'s values', Number(fields[0]) === Number(own('samples'))
    && Number(fields[1]) === Number(own('radius')), { fields, file: [own('samples'), own('radius')] });
  await page.screenshot({ path: path.join(out, 'page.png') });
  fs.writeFileSync(path.join(out, 'canvas.png'), Buffer.from(
    (await page.$eval('#canvas', (c) => c.toDataURL('image/png'))).split(',')[1], 'base64'));

  // Against the native GPU render: |Δ| ≤ 2/255 on ≥ 99.5% of the pixels (the GPU's own
  // tolerance against the CPU mirror, docs/regress.md).
  fs.copyFileSync(native, path.join(out, 'native.png'));
  const diff = agreement(await pixelsOf(), readPng(native), 0, 160);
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

  // The HUD: GPU ms per pass from timestamp queries where the adapter has them, else said so.
  const hud = await page.$eval('#hud', (e) => e.textContent);
  results.hud = hud;
  results.timestamps = /GPU ms \(timestamps\): \w+ \d/.test(hud);
  check('the HUD gives GPU ms per pass, or says why not', results.timestamps
    || /no timestamp queries/.test(hud), hud);

  // Compare mode: the left half the scene's method, the right half the reference (exact with
  // 16 chords a side, f32, on the GPU), a white column between.
  let count2 = await frames();
  await setText(good);
  await nextFrame(count2);
  count2 = await frames();
  await page.select('#compare', 'reference');
  await nextFrame(count2);
  const split = await pixelsOf();
  await page.screenshot({ path: path.join(out, 'split.png') });
  const half = 80;
  const left = agreement(split, readPng(native), 0, half);
  const right = agreement(split, readPng(path.join(nativeDir, 'native-exact.png')), half + 1, 160);
  let white = 0;
  for (let y = 0; y < 120; y++) white += [0, 1, 2].every((c) => split[4 * (y * 160 + half) + c] === 255);
  results.split = { left, right, white_rows: white };
  check('split: the left half is the scene\'s render', left.within >= 0.995, left);
  check('split: the right half is the native exact reference', right.within >= 0.995, right);
  check('split: a white column at the middle', white === 120, white);

  // The heat map: |AO - reference| on magma, 0 to 0.1, against the two native AO renders
  // (16-bit PNGs). Each pixel's magma index from the canvas and from the native AO may differ
  // by one, the index being a rounding of a continuous value the two GPUs compute in f32; on
  // 99.5% of pixels (the GPU tolerance's share).
  count2 = await frames();
  await page.select('#compare', 'off');
  await nextFrame(count2);
  count2 = await frames();
  await page.click('#heat');
  await nextFrame(count2);
  const heat = await pixelsOf();
  await page.screenshot({ path: path.join(out, 'heat.png') });
  const ramp = magma();
  const ao = readPng(path.join(nativeDir, 'native-ao.png'));
  const exact = readPng(path.join(nativeDir, 'native-exact-ao.png'));
  let close = 0;
  let largestStep = 0;
  let offRamp = 0;
  for (let i = 0; i < 160 * 120; i++) {
    const e = Math.abs(ao.data[i] - exact.data[i]) / ao.max;
    const want = Math.min(255, Math.floor(Math.min(1, e / 0.1) * 255 + 0.5));
    const px = [0, 1, 2].map((c) => heat[4 * i + c]);
    let got = 0;
    let best = Infinity;
    ramp.forEach((m, k) => {
      const d = Math.max(...m.map((v, c) => Math.abs(v - px[c])));
      if (d < best) { best = d; got = k; }
    });
    offRamp += best > 0;
    largestStep = Math.max(largestStep, Math.abs(got - want));
    close += Math.abs(got - want) <= 1;
  }
  results.heat = { within_one_step: close / (160 * 120), largest_step: largestStep, off_ramp: offRamp };
  check('heat: magma of |AO - reference| as the native renders give it',
    close / (160 * 120) >= 0.995 && offRamp === 0, results.heat);

  // A scene that names a file: the environment map, fetched relative to the scene's URL.
  count2 = await frames();
  await page.click('#heat');
  await nextFrame(count2);
  count2 = await frames();
  await page.select('#example', 'scenes/showcase_env.toml');
  await nextFrame(count2);
  const envError = await page.$eval('#errors', (e) => e.textContent);
  const env = agreement(await pixelsOf(), readPng(path.join(nativeDir, 'native-env.png')), 0, 160);
  await page.screenshot({ path: path.join(out, 'environment.png') });
  results.environment = env;
  check('a fetched environment map: matches the native render', envError === ''
    && env.within >= 0.995, { error: envError, ...env });
  const envText = await page.$eval('#editor', (e) => e.value);
  await setText(envText.replace('"assets/sky.png"', '"assets/missing.png"'));
  await page.waitForFunction(() => document.querySelector('#errors').textContent !== '',
    { timeout: 60000 });
  const missing = await page.$eval('#errors', (e) => e.textContent);
  check('a file that cannot be fetched is a located error',
    /showcase_env\.toml:\d+:\d+: cannot read `assets\/missing\.png`: HTTP 404/.test(missing), missing);

  // A still view accumulates: frame k takes the next frame index and blends in, up to the
  // page's 16 here. Its 16th picture is the native `render --accumulate 16` (the GPU's
  // tolerance), and it is nearer the exact reference than the first picture is.
  const still = await browser.newPage();
  still.on('console', (m) => console.log(`page: ${m.text()}`));
  await still.goto(`${base}/web/dist/index.html?scene=scenes/showcase.toml&size=160x120&accumulate=16&readback=1`);
  await still.waitForFunction(() => Number(document.querySelector('#canvas').dataset.accumulated) >= 16
    || document.querySelector('#errors').textContent !== '', { timeout: 300000 });
  const accumulated = await still.$eval('#canvas', (c) => Number(c.dataset.accumulated));
  const sixteen = await still.$eval('#canvas',
    (c) => Array.from(c.getContext('2d').getImageData(0, 0, c.width, c.height).data));
  await still.screenshot({ path: path.join(out, 'accumulated.png') });
  const acc = agreement(sixteen, readPng(path.join(nativeDir, 'native-acc16.png')), 0, 160);
  const exactPicture = readPng(path.join(nativeDir, 'native-exact.png'));
  const meanError = (rgba) => {
    let sum = 0;
    for (let i = 0; i < 160 * 120; i++) {
      for (let c = 0; c < 3; c++) sum += Math.abs(rgba[4 * i + c] - exactPicture.data[3 * i + c]);
    }
    return sum / (160 * 120 * 3);
  };
  const firstPicture = readPng(native);
  const firstRgba = [];
  for (let i = 0; i < 160 * 120; i++) firstRgba.push(...firstPicture.data.slice(3 * i, 3 * i + 3), 255);
  results.accumulation = { frames: accumulated, ...acc,
    mean_error_1: meanError(firstRgba), mean_error_16: meanError(sixteen) };
  check('a still view accumulates 16 frames as the native --accumulate 16', accumulated === 16
    && acc.within >= 0.995, results.accumulation);
  check('and is nearer the exact reference than one frame',
    results.accumulation.mean_error_16 < results.accumulation.mean_error_1, results.accumulation);

  // Without ?size= the render is the panel's size in device pixels: one canvas pixel to each.
  const sharp = await browser.newPage();
  await sharp.setViewport({ width: 900, height: 600, deviceScaleFactor: 2 });
  await sharp.goto(`${base}/web/dist/index.html?scene=scenes/showcase.toml&accumulate=1`);
  const sizes = await sharp.$eval('#canvas', (c) => ({
    width: c.width, height: c.height, css: c.clientWidth,
    panel: document.querySelector('#view').clientWidth, dpr: devicePixelRatio }));
  await sharp.close();
  check('the render takes the panel\'s device pixels', sizes.dpr === 2
    && sizes.width === Math.min(1600, Math.round(sizes.panel * 2)) && sizes.height === Math.round(sizes.width * 3 / 4)
    && Math.abs(sizes.css * 2 - sizes.width) <= 2, sizes);

  // The page's own path: frames presented on a WebGPU canvas context, no read-back. They draw
  // without error; what the compositor shows (a screenshot of the canvas, scaled to its CSS
  // size) has the native render's mean colour within 3 levels; and Save PNG, which reads one
  // frame back for its file, is the native render (the GPU's tolerance, as above).
  const p = await browser.newPage();
  await p.setViewport({ width: 1280, height: 720 });
  await p.goto(`${base}/web/dist/index.html?scene=scenes/showcase.toml&size=160x120&accumulate=1`);
  await p.waitForFunction(() => Number(document.querySelector('#canvas').dataset.frames) >= 1
    || document.querySelector('#errors').textContent !== '', { timeout: 180000 });
  const presentedErrors = await p.$eval('#errors', (e) => e.textContent);
  await (await p.$('#canvas')).screenshot({ path: path.join(out, 'presented.png') });
  const shot = readPng(path.join(out, 'presented.png'));
  const nativePicture = readPng(native);
  const mean = (png) => [0, 1, 2].map((c) => {
    let sum = 0;
    for (let i = c; i < png.data.length; i += png.channels) sum += png.data[i];
    return sum / (png.data.length / png.channels);
  });
  const presented = { errors: presentedErrors, shot: mean(shot), native: mean(nativePicture) };
  presented.saved = agreement(await p.evaluate(async () => {
    const bitmap = await createImageBitmap(await window.sdfVao.savePng());
    const c = new OffscreenCanvas(bitmap.width, bitmap.height);
    const g = c.getContext('2d');
    g.drawImage(bitmap, 0, 0);
    return Array.from(g.getImageData(0, 0, bitmap.width, bitmap.height).data);
  }), nativePicture, 0, 160);
  presented.hud_first = await p.$eval('#hud', (e) => e.textContent.split('\n')[1]);
  // An edit on the presenting page: its edit-to-frame time and its frame's wall time.
  presented.edit_to_frame_ms = await p.evaluate(async () => {
    const editor = document.querySelector('#editor');
    const n = Number(document.querySelector('#canvas').dataset.frames);
    const t0 = performance.now();
    editor.value = editor.value.replace(/^sky = .*$/m, 'sky = [0.9, 0.5, 0.3]');
    editor.dispatchEvent(new Event('input'));
    while (Number(document.querySelector('#canvas').dataset.frames) <= n) {
      await new Promise((r) => setTimeout(r, 10));
    }
    return performance.now() - t0;
  });
  presented.hud = await p.$eval('#hud', (e) => e.textContent.split('\n')[1]);
  await p.bringToFront();
  presented.recorded_bytes = await p.evaluate(async () => (await window.sdfVao.record(1)).size);
  await p.close();
  check('frames are presented on a WebGPU canvas', presentedErrors === ''
    && presented.shot.every((m, c) => Math.abs(m - presented.native[c]) <= 3)
    && presented.saved.within >= 0.995 && presented.recorded_bytes > 0, presented);

  // Share: the link restores the scene's text byte for byte, the camera and the controls, and
  // so the same picture.
  const a = await browser.newPage();
  const atFrame = (p, n) => p.waitForFunction((k) => Number(document.querySelector('#canvas')
    .dataset.frames) > k || document.querySelector('#errors').textContent !== '',
  { timeout: 180000 }, n);
  const pageUrl = `${base}/web/dist/index.html?scene=scenes/showcase.toml&size=160x120&accumulate=1&readback=1`;
  await a.goto(pageUrl);
  await atFrame(a, 0);
  const edited = `${await a.$eval('#editor', (e) => e.value)}\n# shared: ünïcode, "quotes" and a tab\t\n`;
  const shown = await a.evaluate(async (text) => {
    const count = () => Number(document.querySelector('#canvas').dataset.frames);
    const wait = async (n) => { while (count() <= n) await new Promise((r) => setTimeout(r, 50)); };
    let n = count();
    const editor = document.querySelector('#editor');
    editor.value = text;
    editor.dispatchEvent(new Event('input'));
    await wait(n);
    n = count();
    const samples = document.querySelector('#samples');
    samples.value = '5';
    samples.dispatchEvent(new Event('input'));
    samples.dispatchEvent(new Event('change'));
    await wait(n);
    n = count();
    document.querySelector('#canvas').dispatchEvent(new MouseEvent('dblclick'));
    await wait(n);
    return window.sdfVao.share();
  }, edited);
  const picture = async (p) => p.$eval('#canvas', (c) => c.toDataURL());
  const sharedPicture = await picture(a);
  const b = await browser.newPage();
  await b.goto(shown);
  await atFrame(b, 0);
  const restored = await b.evaluate(() => ({ text: document.querySelector('#editor').value,
    samples: document.querySelector('#samples').value,
    errors: document.querySelector('#errors').textContent }));
  check('a shared link restores the page', restored.text === edited && restored.samples === '5'
    && restored.errors === '' && (await picture(b)) === sharedPicture,
  { link_bytes: shown.length, samples: restored.samples, errors: restored.errors,
    same_text: restored.text === edited });
  await b.close();

  // A link cut short: its error, over the default scene; one whose scene was edited by hand
  // (made here with node's zlib, not the page's encoder): the scene's located error, its text kept.
  const c = await browser.newPage();
  await c.goto(shown.slice(0, shown.length - 40));
  await atFrame(c, -1);
  await c.waitForFunction(() => document.querySelector('#errors').textContent !== '', { timeout: 60000 });
  const cut = await c.evaluate(() => ({ errors: document.querySelector('#errors').textContent,
    text: document.querySelector('#editor').value }));
  check('a damaged link says so and shows the default scene',
    /shared link is damaged/.test(cut.errors) && cut.text.length > 0, cut.errors);
  const broken = 'camera = 3\n[camera]\n';
  const fragment = zlib.deflateRawSync(Buffer.from(JSON.stringify({ v: 1, name: 'hand.toml',
    url: `${base}/web/dist/scenes/hand.toml`, text: broken }))).toString('base64url');
  // A new document: a link that differs only in its fragment does not reload the page.
  await c.goto('about:blank');
  await c.goto(`${pageUrl}#share=${fragment}`);
  await c.waitForFunction(() => /hand\.toml:/.test(document.querySelector('#errors').textContent),
    { timeout: 60000 });
  const hand = await c.evaluate(() => ({ errors: document.querySelector('#errors').textContent,
    text: document.querySelector('#editor').value }));
  check('a hand-edited link shows the located error and keeps the text',
    /hand\.toml:\d+:\d+: /.test(hand.errors) && hand.text === broken, hand.errors);
  await c.close();

  // Save PNG: the frame at its size. Record: a WebM of the orbit, as long as asked.
  const saved = await a.evaluate(async () => {
    const blob = await window.sdfVao.savePng();
    const bitmap = await createImageBitmap(blob);
    return { type: blob.type, width: bitmap.width, height: bitmap.height, bytes: blob.size };
  });
  check('save PNG gives the frame at its size', saved.type === 'image/png'
    && saved.width === 160 && saved.height === 120 && saved.bytes > 0, saved);
  // The recorded tab in front: a background tab's canvas stream takes no frames.
  await a.bringToFront();
  const taken = await a.evaluate(async () => {
    const before = Number(document.querySelector('#canvas').dataset.frames);
    const blob = await window.sdfVao.record(2);
    return { bytes: Array.from(new Uint8Array(await blob.arrayBuffer())),
      drawn: Number(document.querySelector('#canvas').dataset.frames) - before };
  });
  const webm = Buffer.from(taken.bytes);
  fs.writeFileSync(path.join(out, 'record.webm'), webm);
  const recorded = { bytes: webm.length, ebml: webm.subarray(0, 4).toString('hex'), drawn: taken.drawn };
  const probe = spawnSync('ffprobe', ['-v', 'error', '-show_entries', 'packet=pts_time',
    '-of', 'csv=p=0', path.join(out, 'record.webm')], { encoding: 'utf8' });
  if (probe.status === 0) {
    const times = probe.stdout.split('\n').map(parseFloat).filter(Number.isFinite);
    recorded.frames = times.length;
    recorded.last_frame_s = Math.max(...times);
  }
  // MediaRecorder stamps each frame with its wall time from the first. SwiftShader draws this
  // page's frame in 0.2 to 0.7 s while the recorder encodes, and the recorder drops some: in
  // six runs 2 s of orbit held 2 or 3 frames, the last 1.0 to 1.75 s after the first. Held: at
  // least two frames, the last after the first and within the 2 s and one more frame's draw.
  check('record gives a WebM of the orbit as long as asked', recorded.ebml === '1a45dfa3'
    && (recorded.frames === undefined || (recorded.frames >= 2
      && recorded.last_frame_s > 0 && recorded.last_frame_s <= 3.5)), recorded);
  await a.close();
} catch (e) {
  check('the page ran', false, String(e));
} finally {
  await chromium.close();
  server.close();
}
results.passed = results.checks.every((c) => c.ok);
fs.writeFileSync(path.join(out, 'browser.json'), JSON.stringify(results, null, 2));
process.exit(results.passed ? 0 : 1);
