// Drive a real VS Code (code-server) in headless Chromium and record what a user would see.
// Usage: node drive.js URL OUTDIR SCENARIO   (SCENARIO: features | disabled | setup)
// Writes OUTDIR/result.json ({steps: {name: {ok, ...observations}}}) and screenshots; the
// assertions live in tests/vscode/test_e2e.py. Exit code 0 unless the browser itself failed.
const fs = require('fs');
const path = require('path');
const { chromium } = require('playwright-core');

const [url, outdir, scenario] = process.argv.slice(2);
const TIMEOUT = Number(process.env.E2E_TIMEOUT_MS || 30000);
const t0 = Date.now();
const result = { scenario, steps: {}, log: [] };
const say = (msg) => {
  const line = `[${((Date.now() - t0) / 1000).toFixed(2)}s] ${msg}`;
  result.log.push(line);
  console.error(line);
};
const save = () => fs.writeFileSync(path.join(outdir, 'result.json'), JSON.stringify(result, null, 2));

let profile = '';
let failureShot;
const profileDir = () => profile;
const SKIP = (process.env.E2E_SKIP || '').split(',');
const ONLY = process.env.E2E_ONLY ? process.env.E2E_ONLY.split(',') : null;

async function step(name, fn) {
  if ((ONLY && !ONLY.includes(name)) || SKIP.includes(name)) return;
  const started = Date.now();
  try {
    const data = (await fn()) || {};
    result.steps[name] = { ok: true, seconds: (Date.now() - started) / 1000, ...data };
    say(`${name}: ok ${JSON.stringify(data).slice(0, 300)}`);
  } catch (e) {
    result.steps[name] = { ok: false, seconds: (Date.now() - started) / 1000, error: String(e.message || e).split('\n').slice(0, 3).join(' ') };
    say(`${name}: FAILED ${result.steps[name].error}`);
    if (failureShot) await failureShot(`failed-${name}`).catch(() => undefined);
  }
  save();
}

async function main() {
  fs.mkdirSync(outdir, { recursive: true });
  profile = fs.mkdtempSync(path.join(require('os').tmpdir(), 'mgfe-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    viewport: { width: 1400, height: 900 },
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  const page = context.pages()[0] || (await context.newPage());
  if (process.env.E2E_DEBUG) page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') say('console: ' + m.text().slice(0, 300)); });
  page.setDefaultTimeout(TIMEOUT);
  const shot = (name) => page.screenshot({ path: path.join(outdir, `${name}.png`) });
  failureShot = shot;
  const key = (k) => page.keyboard.press(k);

  async function quickOpen(name) {
    await key('Control+P');
    const input = page.locator('.quick-input-widget input');
    await input.waitFor({ state: 'visible' });
    await input.fill(name);
    // Enter opens the focused row: wait until the filter has put our file there.
    await page.locator('.quick-input-list .monaco-list-row.focused', { hasText: name }).waitFor();
    await key('Enter');
    await page.locator(`.tabs-container .tab.active[aria-label*="${name}"]`).waitFor();
    await page.locator('.monaco-editor.focused').waitFor();
  }
  async function command(title) {
    await key('Control+Shift+P');
    const input = page.locator('.quick-input-widget input');
    await input.waitFor({ state: 'visible' });
    await input.fill('>' + title);
    await page.locator('.quick-input-list .monaco-list-row.focused', { hasText: title }).waitFor();
    await key('Enter');
  }
  async function goTo(line, column) {
    await key('Control+G');
    const input = page.locator('.quick-input-widget input');
    await input.waitFor({ state: 'visible' });
    await input.fill(`:${line}:${column}`);
    if (process.env.E2E_DEBUG) await shot('goto');
    await key('Enter');
    await page.locator('.quick-input-widget').waitFor({ state: 'hidden' });
  }
  const cursor = async () => (await page.locator('#status\\.editor\\.selection').innerText()).trim();

  say(`opening ${url}`);
  await page.goto(url, { timeout: 60000 });
  await page.locator('.monaco-workbench').waitFor({ timeout: 60000 });
  await page.locator('.explorer-folders-view .monaco-list-row').first().waitFor({ timeout: 60000 });
  say('workbench ready');

  if (scenario === 'setup') {
    // A new user: no interpreter configured, no Python extension. One click sets up the
    // private environment; then diagnostics must appear.
    await step('setup', async () => {
      await quickOpen('undefined_vertex.mgf');
      const toast = page.locator('.notifications-toasts .notification-toast', { hasText: 'Set up a private one' });
      await toast.waitFor();
      await shot('setup-offer');
      const clicked = Date.now();
      await toast.locator('.monaco-button', { hasText: 'Set Up' }).click();
      await page.locator('.monaco-editor .squiggly-error').first().waitFor({ timeout: 300000 });
      await shot('setup-diagnostics');
      return { secondsToDiagnostics: (Date.now() - clicked) / 1000 };
    });
    return context.close();
  }

  await step('diagnostics', async () => {
    await quickOpen('undefined_vertex.mgf');
    await page.locator('.monaco-editor .squiggly-error').first().waitFor();
    await key('Control+Shift+M');
    const rows = page.locator('.markers-panel .monaco-list-row');
    await rows.filter({ hasText: 'MG201' }).first().waitFor();
    const problems = await rows.allInnerTexts();
    const squiggles = await page.locator('.monaco-editor .squiggly-error').count();
    await shot('diagnostics');
    return { squiggles, problems: problems.map((p) => p.replace(/\s+/g, ' ').trim()) };
  });
  if (scenario === 'disabled') return context.close();

  await step('hover', async () => {
    await quickOpen('cornell.mgf');
    await goTo(100, 3); // `sph ball .6`: scrolls the keyword into view
    const word = page.locator('.view-lines .view-line span span', { hasText: /^sph$/ }).first();
    const hover = page.locator('.monaco-hover:not(.hidden) .monaco-hover-content', { hasText: 'Sphere' }).first();
    // The mouse rests on the keyword; a user moves it again if the first hover was empty.
    const deadline = Date.now() + TIMEOUT;
    await word.waitFor();
    for (;;) {
      // The line's spans are replaced when its tokens are recoloured: look the word up anew.
      const box = await word.boundingBox({ timeout: 2000 }).catch(() => null);
      if (!box) {
        if (Date.now() > deadline) throw new Error('the keyword is not on screen');
        await page.waitForTimeout(200);
        continue;
      }
      await page.mouse.move(box.x - 40, box.y - 40);
      await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2, { steps: 4 });
      try {
        await hover.waitFor({ timeout: 2000 });
        break;
      } catch (e) {
        if (Date.now() > deadline) throw e;
      }
    }
    const text = (await hover.innerText()).trim();
    await shot('hover');
    await page.mouse.move(5, 400);
    return { text };
  });

  await step('completion', async () => {
    await quickOpen('completion.mgf');
    await key('Control+End');
    await key('Control+Space');
    const rows = page.locator('.editor-widget.suggest-widget .monaco-list-row');
    await rows.first().waitFor();
    await page.waitForTimeout(300);
    const labels = await page.locator('.editor-widget.suggest-widget .monaco-list-row .label-name').allInnerTexts();
    await shot('completion');
    await key('Escape');
    return { labels };
  });

  await step('definition', async () => {
    await quickOpen('cornell.mgf');
    await goTo(40, 6); // `m white` inside `o floor`: white is defined in lib/materials.mgf
    await key('F12');
    await page.locator('.tabs-container .tab.active[aria-label*="materials.mgf"]').waitFor();
    await page.waitForTimeout(300);
    const tab = await page.locator('.tabs-container .tab.active').getAttribute('aria-label');
    const at = await cursor();
    await shot('definition');
    return { tab, cursor: at };
  });

  await step('rename', async () => {
    await quickOpen('cornell.mgf');
    await goTo(40, 6);
    await key('F2');
    const input = page.locator('.rename-box input');
    await input.waitFor();
    await input.fill('chalkwhite');
    await key('Enter');
    await input.waitFor({ state: 'hidden' });
    await page.waitForTimeout(500);
    await command('File: Save All');
    await page.waitForTimeout(1500);
    await shot('rename');
    return {};
  });

  await step('formatOnSave', async () => {
    await quickOpen('unformatted.mgf');
    await key('Control+End');
    await page.keyboard.type('# edited in VS Code');
    await key('Control+S');
    await page.locator('.tabs-container .tab.active.dirty').waitFor({ state: 'detached' });
    await page.waitForTimeout(500);
    await shot('format-on-save');
    return {};
  });

  await step('preview', async () => {
    await quickOpen('car.mgfe');
    await command('MGFE: Open Preview to the Side');
    const deadline = Date.now() + TIMEOUT * 2;
    let found;
    while (!found && Date.now() < deadline) {
      for (const frame of page.frames()) {
        const img = await frame.$('#image:not(.hidden)').catch(() => null);
        if (img) {
          const src = await img.getAttribute('src');
          const size = await img.evaluate((el) => [el.naturalWidth, el.naturalHeight]);
          const cameras = await frame.$$eval('#camera option', (os) => os.map((o) => o.value));
          const timeShown = await frame.$eval('#timeBox', (el) => !el.classList.contains('hidden'));
          if (src && size[0] > 0) found = { src, size, cameras, timeShown, frame };
        }
      }
      if (!found) await page.waitForTimeout(250);
    }
    if (!found) throw new Error('no preview image appeared');
    fs.writeFileSync(path.join(outdir, 'preview-image.png'), Buffer.from(found.src.split(',')[1], 'base64'));
    await page.waitForTimeout(300);
    await shot('preview');
    // The camera picker: choose the other camera and wait for its image.
    let second = null;
    if (found.cameras.length > 1) {
      const frame = found.frame;
      await frame.selectOption('#camera', found.cameras[1]);
      const until = Date.now() + TIMEOUT;
      while (Date.now() < until) {
        const src = await frame.$eval('#image', (el) => el.getAttribute('src'));
        if (src !== found.src) {
          second = src;
          break;
        }
        await page.waitForTimeout(200);
      }
      if (!second) throw new Error('choosing another camera rendered no new image');
      fs.writeFileSync(path.join(outdir, 'preview-camera2.png'), Buffer.from(second.split(',')[1], 'base64'));
      await shot('preview-camera2');
    }
    const chosen = second ? await found.frame.$eval('#camera', (el) => el.value) : null;
    return { size: found.size, cameras: found.cameras, timeShown: found.timeShown, chosen };
  });

  await context.close();
}

main()
  .finally(() => fs.rmSync(profileDir(), { recursive: true, force: true }))
  .then(() => {
    save();
    say('done');
  })
  .catch((e) => {
    result.error = String(e.stack || e);
    save();
    console.error(e);
    process.exit(1);
  });
