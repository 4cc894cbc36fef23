import { launchChromium, serve } from './browser.mjs';
import path from 'node:path';
const ROOT = path.resolve('..');
const PORT = 8700 + Math.floor(Math.random() * 90);
const server = await serve(ROOT, PORT);
const browser = await launchChromium();
try {
  for (const [w, h, name] of [[1280, 800, 'desk'], [390, 844, 'phone']]) {
    const page = await browser.newPage({ viewport: { width: w, height: h } });
    await page.goto(`http://127.0.0.1:${PORT}/web/${process.argv[2] || ''}`);
    await page.waitForFunction(() => window.pushworkLab && window.pushworkLab.ready, null, { timeout: 30000 });
    const el = await page.$('#train-cost');
    await el.scrollIntoViewIfNeeded();
    await page.screenshot({ path: `/work/notes/${name}-train.png`, clip: await page.evaluate(() => { const r = document.getElementById('train-cost').closest('fieldset').getBoundingClientRect(); return { x: 0, y: r.top + window.scrollY - 10, width: window.innerWidth, height: r.height + 20 }; }), fullPage: true });
    await page.close();
  }
} finally { await browser.close(); server.kill(); }
