// What the Chromium tests share: a static server on 127.0.0.1 and headless Debian Chromium
// driven by playwright-core.
import { spawn } from 'node:child_process';
import { chromium } from 'playwright-core';

/** Serves `dir` on 127.0.0.1:`port` (python3 -m http.server) and waits until it answers. */
export async function serve(dir, port) {
  const server = spawn('python3', ['-m', 'http.server', String(port), '--bind', '127.0.0.1', '--directory', dir], { stdio: 'ignore' });
  for (let i = 0; i < 100; i++) {
    try {
      await fetch(`http://127.0.0.1:${port}/`);
      break;
    } catch {
      await new Promise((r) => setTimeout(r, 100));
    }
  }
  return server;
}

/** Headless Chromium ($CHROMIUM or Debian's /usr/bin/chromium). */
export function launchChromium() {
  return chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--disable-quic', '--no-first-run'],
  });
}
