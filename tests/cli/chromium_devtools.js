// A page in a real browser for the tests: Debian's chromium, headless, driven over the
// DevTools protocol on a pipe (--remote-debugging-pipe): no npm package, no browser download.
// Used by annotate_browser.js (cli/annotate_browser, scripts/annotate_workflow.sh) and
// report_browser.js (cli/report_browser).
//
//   const { openPage } = require('./chromium_devtools.js');
//   const browser = await openPage({ chromium, width, height });
//   await browser.page('Page.navigate', { url });          // any DevTools command, this page
//   await browser.waitFor('document.readyState === "complete"', 'the page to load');
//   ... browser.problems ...                                // what the page reported
//   await browser.close();                                  // always, also after a failure
//
// `problems` collects, as one line each, every console error or assert, uncaught page error,
// browser log entry of level error (e.g. "Failed to load resource"), failed request and HTTP
// error status, from the moment the page is opened. `dialogs` collects the JavaScript dialogs
// the page opens (they stay open until Page.handleJavaScriptDialog).
'use strict';

const { spawn } = require('child_process');
const fs = require('fs');
const os = require('os');
const path = require('path');

// The protocol over chromium's pipe: JSON messages ended by a NUL byte; chromium reads
// commands on its fd 3 and writes replies and events on its fd 4.
class DevTools {
  constructor(input, output) {
    this.input = input;
    this.nextId = 1;
    this.pending = new Map();
    this.listeners = [];
    let buffer = Buffer.alloc(0);
    output.on('data', (chunk) => {
      buffer = Buffer.concat([buffer, chunk]);
      for (let end; (end = buffer.indexOf(0)) >= 0;) {
        const message = JSON.parse(buffer.subarray(0, end).toString('utf8'));
        buffer = buffer.subarray(end + 1);
        if (message.id && this.pending.has(message.id)) {
          const { resolve, reject, method } = this.pending.get(message.id);
          this.pending.delete(message.id);
          if (message.error) reject(new Error(method + ': ' + message.error.message));
          else resolve(message.result);
        } else if (message.method) {
          for (const listener of this.listeners) listener(message);
        }
      }
    });
  }

  send(method, params, sessionId) {
    const id = this.nextId++;
    const message = { id, method, params: params || {} };
    if (sessionId) message.sessionId = sessionId;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject, method });
      this.input.write(JSON.stringify(message) + '\0');
    });
  }

  on(listener) {
    this.listeners.push(listener);
  }
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

// A driver's command line: `--url URL --out DIR [--chromium PATH]` (both required) and, for each
// key of `numbers`, `--key N` (its value there the default; a camelCase key is spelt with a dash,
// checkUnload as --check-unload), and for each name in `switches`, `--name` alone (true when given).
// Throws with `usage` on a missing value, an unknown option, or no --url or --out.
function parseDriverArgs(argv, { numbers = {}, switches = [] }, usage) {
  const dashed = (key) => '--' + key.replace(/[A-Z]/g, (c) => '-' + c.toLowerCase());
  const args = Object.assign({ chromium: process.env.HEMIFACE_CHROMIUM || '/usr/bin/chromium' }, numbers);
  for (const name of switches) args[name] = false;
  const strings = { '--url': 'url', '--out': 'out', '--chromium': 'chromium' };
  const numeric = Object.fromEntries(Object.keys(numbers).map((key) => [dashed(key), key]));
  const flags = Object.fromEntries(switches.map((key) => [dashed(key), key]));
  for (let i = 0; i < argv.length; ++i) {
    const name = argv[i];
    const value = () => {
      if (i + 1 >= argv.length) throw new Error(name + ' needs a value');
      return argv[++i];
    };
    if (name in strings) args[strings[name]] = value();
    else if (name in numeric) args[numeric[name]] = Number(value());
    else if (name in flags) args[flags[name]] = true;
    else throw new Error('unknown option ' + name);
  }
  if (!args.url || !args.out) throw new Error('usage: ' + usage);
  return args;
}

// Starts chromium with a fresh temporary profile and opens one page of width x height CSS px.
async function openPage({ chromium = process.env.HEMIFACE_CHROMIUM || '/usr/bin/chromium', width = 960, height = 660 } = {}) {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'hemiface-chromium-'));
  const browser = spawn(chromium, [
    '--headless=new', '--no-sandbox', '--disable-gpu', '--remote-debugging-pipe', '--user-data-dir=' + profile,
    '--no-first-run', '--no-default-browser-check', '--disable-extensions', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--disable-default-apps', '--mute-audio',
    '--window-size=' + width + ',' + height, 'about:blank',
  ], { stdio: ['ignore', 'ignore', 'pipe', 'pipe', 'pipe'] });
  let log = '';
  browser.on('error', (error) => { log += 'cannot start ' + chromium + ': ' + error.message + '\n'; });
  browser.stderr.on('data', (chunk) => { log += chunk; });
  const exited = new Promise((resolve) => browser.on('exit', resolve));
  let closed = false;
  const close = async () => {
    if (closed) return;
    closed = true;
    await devtools.send('Browser.close').catch(() => {});
    const timer = setTimeout(() => browser.kill('SIGKILL'), 5000);
    if (browser.exitCode === null && browser.signalCode === null) await exited;
    clearTimeout(timer);
    fs.rmSync(profile, { recursive: true, force: true });
  };

  const devtools = new DevTools(browser.stdio[3], browser.stdio[4]);
  const problems = [];
  const dialogs = [];
  try {
    const { targetId } = await devtools.send('Target.createTarget', { url: 'about:blank' });
    const { sessionId } = await devtools.send('Target.attachToTarget', { targetId, flatten: true });
    const page = (method, params) => devtools.send(method, params, sessionId);
    const requests = new Map();
    devtools.on((message) => {
      if (message.sessionId !== sessionId) return;
      const p = message.params;
      if (message.method === 'Runtime.consoleAPICalled' && (p.type === 'error' || p.type === 'assert'))
        problems.push('console ' + p.type + ': ' + p.args.map((a) => a.value !== undefined ? a.value : a.description).join(' '));
      else if (message.method === 'Runtime.exceptionThrown')
        problems.push('page error: ' + (p.exceptionDetails.exception ? p.exceptionDetails.exception.description : p.exceptionDetails.text));
      else if (message.method === 'Log.entryAdded' && p.entry.level === 'error')
        problems.push('browser log error: ' + p.entry.text + (p.entry.url ? ' (' + p.entry.url + ')' : ''));
      else if (message.method === 'Network.loadingFailed')
        problems.push('failed request: ' + p.errorText + (p.canceled ? ' (canceled)' : '') + (requests.has(p.requestId) ? ' ' + requests.get(p.requestId) : ''));
      else if (message.method === 'Network.requestWillBeSent')
        requests.set(p.requestId, p.request.url.replace(/token=[0-9a-f]+/, 'token=...'));
      else if (message.method === 'Network.responseReceived' && p.response.status >= 400)
        problems.push('HTTP ' + p.response.status + ' for ' + p.response.url.replace(/token=[0-9a-f]+/, 'token=...'));
      else if (message.method === 'Page.javascriptDialogOpening')
        dialogs.push(p);
    });
    await page('Runtime.enable');
    await page('Log.enable');
    await page('Network.enable');
    await page('Page.enable');
    await page('Emulation.setDeviceMetricsOverride', { width, height, deviceScaleFactor: 1, mobile: false });

    const evaluate = async (expression) => {
      const result = await page('Runtime.evaluate', { expression, returnByValue: true, awaitPromise: true });
      if (result.exceptionDetails) throw new Error('evaluating ' + expression + ': ' + result.exceptionDetails.text);
      return result.result.value;
    };
    const waitFor = async (expression, what, timeoutMs = 15000) => {
      const deadline = Date.now() + timeoutMs;
      while (Date.now() < deadline) {
        if (await evaluate(expression)) return;
        await sleep(25);
      }
      throw new Error('timed out waiting for ' + what + ' (' + expression + ')');
    };
    return { page, evaluate, waitFor, problems, dialogs, close, log: () => log };
  } catch (error) {
    await close();
    throw new Error(error.message + (log ? '\nchromium stderr:\n' + log : ''));
  }
}

module.exports = { openPage, parseDriverArgs, sleep };
