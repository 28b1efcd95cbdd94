#!/usr/bin/env node
// Opens a hemiface report.html in a real browser (Debian's chromium, headless, driven over the
// DevTools protocol on a pipe by chromium_devtools.js: no npm package) and checks that it shows
// as written: every <img> decoded (naturalWidth > 0), no failed request, no console error, no
// page error. Used by the test cli/report_browser.
//
// usage: node report_browser.js --url URL --out DIR [--chromium PATH] [--width 1200] [--height 900]
//
// Writes DIR/report.png (the whole page, not only the first screen) and DIR/result.json (the
// page's title, each image with its size, the problems). Prints one line per image that did
// not decode and per problem, and exits 1 if there is any; 0 and "report ok: ..." otherwise.
'use strict';

const fs = require('fs');
const path = require('path');
const { openPage, parseDriverArgs } = require(path.join(__dirname, 'chromium_devtools.js'));

async function main() {
  const args = parseDriverArgs(process.argv.slice(2), { numbers: { width: 1200, height: 900 } },
                               'report_browser.js --url URL --out DIR [--chromium PATH] [--width W] [--height H]');
  fs.mkdirSync(args.out, { recursive: true });
  const browser = await openPage({ chromium: args.chromium, width: args.width, height: args.height });
  const { page, evaluate, waitFor, problems } = browser;
  try {
    await page('Page.navigate', { url: args.url });
    // Loaded, and every image either decoded or given up on (a missing file ends as complete
    // with naturalWidth 0).
    await waitFor("document.readyState === 'complete' && Array.from(document.images).every((img) => img.complete)",
                  'the page and its images to load');
    const images = await evaluate(`Array.from(document.images).map((img) => ({
      src: img.getAttribute('src'), width: img.naturalWidth, height: img.naturalHeight }))`);
    const title = await evaluate('document.title');
    const broken = images.filter((image) => image.width === 0);
    for (const image of broken) problems.push('broken image: ' + image.src + ' (naturalWidth 0)');

    // The whole page in one picture.
    const metrics = await page('Page.getLayoutMetrics');
    const size = metrics.cssContentSize || metrics.contentSize;
    const shot = await page('Page.captureScreenshot', {
      format: 'png', captureBeyondViewport: true,
      clip: { x: 0, y: 0, width: Math.ceil(size.width), height: Math.ceil(size.height), scale: 1 },
    });
    const screenshot = path.join(args.out, 'report.png');
    fs.writeFileSync(screenshot, Buffer.from(shot.data, 'base64'));

    fs.writeFileSync(path.join(args.out, 'result.json'), JSON.stringify({ url: args.url, title, images, problems }, null, 1));
    process.stdout.write(`${title}: ${images.length} images, ${broken.length} broken; screenshot ${screenshot} ` +
                         `(${Math.ceil(size.width)} x ${Math.ceil(size.height)} px)\n`);
    if (problems.length > 0) throw new Error('the page reported problems:\n  ' + problems.join('\n  '));
    process.stdout.write('report ok: every image decoded, no failed request, no console or page error\n');
  } catch (error) {
    process.stdout.write('FAILED: ' + error.message + '\n');
    if (process.env.HEMIFACE_BROWSER_LOG) process.stdout.write('chromium stderr:\n' + browser.log() + '\n');
    process.exitCode = 1;
  } finally {
    await browser.close();
  }
}

main().catch((error) => {
  process.stdout.write('FAILED: ' + error.message + '\n');
  process.exitCode = 1;
});
