// three.js in headless Chromium (Debian's, WebGL through SwiftShader), for tests/support/
// threejs.py: serves this folder and the files asked for on loopback, opens the page once,
// then answers one JSON line per request on stdin, {"glb", "width", "height", "camera",
// "shaders"},
// with one JSON line on stdout, {"pixels": base64 RGBA8, bottom row first} or {"error"}.
import { createServer } from 'node:http';
import { readFile } from 'node:fs/promises';
import { createInterface } from 'node:readline';
import { dirname, join, normalize } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const here = dirname(fileURLToPath(import.meta.url));
const files = new Map();  // /file/<n>.glb -> a path the caller asked to render
const types = { '.html': 'text/html', '.mjs': 'text/javascript', '.js': 'text/javascript' };

const server = createServer(async (request, response) => {
  const url = new URL(request.url, 'http://127.0.0.1');
  const path = files.get(url.pathname) ??
    join(here, normalize(url.pathname === '/' ? '/index.html' : url.pathname));
  if (!files.has(url.pathname) && !path.startsWith(here)) {
    response.writeHead(403).end();
    return;
  }
  try {
    const body = await readFile(path);
    const type = types[path.slice(path.lastIndexOf('.'))] ?? 'application/octet-stream';
    response.writeHead(200, { 'content-type': type }).end(body);
  } catch {
    response.writeHead(404).end();
  }
});
await new Promise((done) => server.listen(0, '127.0.0.1', done));
const origin = `http://127.0.0.1:${server.address().port}`;

const browser = await chromium.launch({
  executablePath: process.env.GL_CHROMIUM ?? '/usr/bin/chromium',
  headless: true,
  // the network is closed: nothing of Chromium's own calls out; WebGL runs on SwiftShader
  args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader',
         '--enable-unsafe-swiftshader', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const page = await browser.newPage();
const messages = [];
page.on('console', (message) => messages.push(message.text()));
page.on('pageerror', (error) => messages.push(String(error)));
page.on('response', (response) => {
  if (response.status() >= 400) messages.push(`${response.status()} ${response.url()}`);
});
await page.goto(`${origin}/`);
try {
  await page.waitForFunction(() => window.judgeInfo !== undefined, null, { timeout: 60000 });
} catch (error) {
  process.stderr.write(`the page did not load: ${error}\n${messages.join('\n')}\n`);
  await browser.close();
  process.exit(1);
}
const info = await page.evaluate(() => window.judgeInfo);
process.stdout.write(JSON.stringify({ ready: true, ...info }) + '\n');

let count = 0;
for await (const line of createInterface({ input: process.stdin })) {
  let answer;
  try {
    const request = JSON.parse(line);
    const name = `/file/${count++}.glb`;
    files.set(name, request.glb);
    messages.length = 0;
    const pixels = await page.evaluate(
      ({ url, width, height, camera, shaders }) =>
        window.renderGlb(url, width, height, camera, shaders),
      { url: name, width: request.width, height: request.height, camera: request.camera,
        shaders: request.shaders });
    files.delete(name);
    answer = { pixels, messages };
  } catch (error) {
    answer = { error: String(error), messages };
  }
  process.stdout.write(JSON.stringify(answer) + '\n');
}
await browser.close();
server.close();
