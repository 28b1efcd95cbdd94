#!/usr/bin/env node
// Drives the page of `hemiface annotate` in a real browser (Debian's chromium, headless) over
// the DevTools protocol on a pipe (--remote-debugging-pipe): no npm package, no browser
// download (the shared part: chromium_devtools.js). Used by the test cli/annotate_browser and
// by scripts/annotate_workflow.sh.
//
// usage: node annotate_browser.js --url URL --out DIR [--chromium PATH] [--point 48]
//                                 [--dx 6] [--dy -4] [--check-unload]
//
// Opens URL, zooms with the wheel over the point, drags it of the first image by (dx, dy) image
// pixels (the screen distance from the page's own transform), checks undo and redo, turns the
// mirror guide on, saves with the Save button, steps to the next image and back, fits the image
// (F), zooms about the nose, and writes
// DIR/annotate.png (a screenshot) and DIR/result.json (the points before and after, as the page
// had them). With --check-unload it then moves a point of the second image with a touch drag,
// without saving, and checks that leaving the page asks first. Fails (exit 1) on any console error, page error,
// failed request or HTTP error status.
'use strict';

const fs = require('fs');
const path = require('path');
const { openPage, parseDriverArgs, sleep } = require(path.join(__dirname, 'chromium_devtools.js'));

async function main() {
  const args = parseDriverArgs(process.argv.slice(2), { numbers: { point: 48, dx: 6, dy: -4 }, switches: ['checkUnload'] },
                               'annotate_browser.js --url URL --out DIR [--chromium PATH] [--point N] [--dx X] [--dy Y] [--check-unload]');
  fs.mkdirSync(args.out, { recursive: true });
  const log = (text) => process.stdout.write(text + '\n');
  const fail = (text) => { throw new Error(text); };
  const browser = await openPage({ chromium: args.chromium, width: 960, height: 660 });
  const { page, evaluate, waitFor, problems, dialogs } = browser;

  try {
    const mouse = (type, x, y, extra) => page('Input.dispatchMouseEvent', Object.assign({ type, x, y, button: 'left', pointerType: 'mouse' }, extra || {}));
    const key = async (keyName, code, keyCode, modifiers) => {
      const common = { key: keyName, code, windowsVirtualKeyCode: keyCode, modifiers: modifiers || 0 };
      await page('Input.dispatchKeyEvent', Object.assign({ type: 'rawKeyDown' }, common));
      await page('Input.dispatchKeyEvent', Object.assign({ type: 'keyUp' }, common));
    };
    const CTRL = 2;
    const click = async (selector) => {
      const box = await evaluate(`(() => { const r = document.querySelector(${JSON.stringify(selector)}).getBoundingClientRect(); return {x: r.left + r.width / 2, y: r.top + r.height / 2}; })()`);
      await mouse('mouseMoved', box.x, box.y, { button: 'none' });
      await mouse('mousePressed', box.x, box.y, { clickCount: 1 });
      await mouse('mouseReleased', box.x, box.y, { clickCount: 1 });
    };
    const drag = async (from, to, steps) => {
      await mouse('mouseMoved', from.x, from.y, { button: 'none' });
      await mouse('mousePressed', from.x, from.y, { clickCount: 1, buttons: 1 });
      for (let s = 1; s <= steps; ++s)
        await mouse('mouseMoved', from.x + (to.x - from.x) * s / steps, from.y + (to.y - from.y) * s / steps, { buttons: 1 });
      await mouse('mouseReleased', to.x, to.y, { clickCount: 1 });
    };

    await page('Page.navigate', { url: args.url });
    await waitFor('window.hemifaceAnnotate !== undefined && window.hemifaceAnnotate.ready', 'the page to load its first image');
    const first = await evaluate('hemifaceAnnotate.current()');
    log('page ready: ' + first.name + ', ' + first.points.length + ' points');
    if (first.unsaved) fail('a freshly loaded image is marked unsaved');

    // Zoom in with the wheel over the point: it stays under the cursor.
    const i = args.point;
    // (Chromium gives wheel events whole-pixel coordinates, pointer events fractional ones.)
    const before = await evaluate(`hemifaceAnnotate.pointOnScreen(${i})`);
    const scaleBefore = await evaluate('hemifaceAnnotate.scale');
    const cursor = { x: Math.round(before.x), y: Math.round(before.y) };
    await page('Input.dispatchMouseEvent', { type: 'mouseWheel', x: cursor.x, y: cursor.y, deltaX: 0, deltaY: -400 });
    await waitFor(`hemifaceAnnotate.scale > ${scaleBefore} * 1.5`, 'the wheel to zoom in');
    const start = await evaluate(`hemifaceAnnotate.pointOnScreen(${i})`);
    const scale = await evaluate('hemifaceAnnotate.scale');
    const zoom = scale / scaleBefore;
    const expected = { x: cursor.x + zoom * (before.x - cursor.x), y: cursor.y + zoom * (before.y - cursor.y) };
    if (Math.hypot(start.x - expected.x, start.y - expected.y) > 0.01)
      fail('zooming did not keep the image point under the cursor: ' + JSON.stringify({ before, cursor, zoom, start, expected }));
    log(`zoomed ${scaleBefore.toFixed(3)} -> ${scale.toFixed(3)} screen px per image px`);

    // Drag the point by (dx, dy) image pixels.
    const target = { x: start.x + args.dx * scale, y: start.y + args.dy * scale };
    await drag(start, target, 8);
    const dragged = await evaluate('hemifaceAnnotate.current()');
    const moved = [dragged.points[i][0] - first.points[i][0], dragged.points[i][1] - first.points[i][1]];
    log(`point ${i} moved by (${moved[0].toFixed(3)}, ${moved[1].toFixed(3)}) image px in the page`);
    if (Math.abs(moved[0] - args.dx) > 0.5 || Math.abs(moved[1] - args.dy) > 0.5) fail('the drag moved the point by ' + moved);
    for (let j = 0; j < first.points.length; ++j)
      if (j !== i && (dragged.points[j][0] !== first.points[j][0] || dragged.points[j][1] !== first.points[j][1])) fail('point ' + j + ' moved too');
    if (!dragged.unsaved) fail('the dragged image is not marked unsaved');
    if (!(await evaluate(`document.querySelector('#image-list li.unsaved') !== null && document.querySelector('#image-list li.unsaved').dataset.name === ${JSON.stringify(first.name)}`)))
      fail('the list does not mark ' + first.name + ' unsaved');

    // Undo and redo from the keyboard.
    await key('z', 'KeyZ', 90, CTRL);
    const undone = await evaluate('hemifaceAnnotate.current()');
    if (undone.points[i][0] !== first.points[i][0] || undone.points[i][1] !== first.points[i][1] || undone.unsaved) fail('Ctrl+Z did not undo the drag');
    await key('y', 'KeyY', 89, CTRL);
    const redone = await evaluate('hemifaceAnnotate.current()');
    if (redone.points[i][0] !== dragged.points[i][0] || redone.points[i][1] !== dragged.points[i][1]) fail('Ctrl+Y did not redo the drag');
    log('undo and redo ok');

    // The mirror guide, then save with the button.
    await key('m', 'KeyM', 77);
    if (!(await evaluate('hemifaceAnnotate.mirror'))) fail('M did not turn the mirror guide on');
    await click('#save');
    await waitFor('!hemifaceAnnotate.saving && !hemifaceAnnotate.current().unsaved', 'the save to finish');
    const status = await evaluate("document.getElementById('status').textContent");
    if (!status.startsWith('saved ')) fail('after saving the status says: ' + status);
    log('status: ' + status);

    // Next image with the key, back with the button.
    await key('ArrowRight', 'ArrowRight', 39);
    await waitFor(`hemifaceAnnotate.current().name !== ${JSON.stringify(first.name)}`, 'the next image');
    const second = await evaluate('hemifaceAnnotate.current()');
    await click('#prev');
    await waitFor(`hemifaceAnnotate.current().name === ${JSON.stringify(first.name)}`, 'the previous image');
    log('stepped to ' + second.name + ' and back');

    // Fit the image again (F) for the screenshot: back to the first view's scale.
    await key('f', 'KeyF', 70);
    if (Math.abs((await evaluate('hemifaceAnnotate.scale')) - scaleBefore) > 1e-9) fail('F did not fit the image again');
    // The screenshot: the face zoomed about its nose, the mirror guide on.
    const nose = await evaluate('hemifaceAnnotate.pointOnScreen(29)');
    await page('Input.dispatchMouseEvent', { type: 'mouseWheel', x: Math.round(nose.x), y: Math.round(nose.y), deltaX: 0, deltaY: -350 });
    await mouse('mouseMoved', 5, 5, { button: 'none' });
    await sleep(100);
    const shot = await page('Page.captureScreenshot', { format: 'png' });
    fs.writeFileSync(path.join(args.out, 'annotate.png'), Buffer.from(shot.data, 'base64'));
    log('screenshot: ' + path.join(args.out, 'annotate.png'));

    let unload = null;
    if (args.checkUnload) {
      // An unsaved change on the second image: leaving the page asks first.
      await key('ArrowRight', 'ArrowRight', 39);
      await waitFor(`hemifaceAnnotate.current().name === ${JSON.stringify(second.name)}`, 'the second image');
      // With a finger this time: touch events become pointer events of type touch.
      const before30 = (await evaluate('hemifaceAnnotate.current()')).points[30];
      const p = await evaluate('hemifaceAnnotate.pointOnScreen(30)');
      const touchScale = await evaluate('hemifaceAnnotate.scale');
      await page('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: [{ x: p.x, y: p.y }] });
      for (let s = 1; s <= 4; ++s)
        await page('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: [{ x: p.x + 4 * s * touchScale, y: p.y + 2 * s * touchScale }] });
      await page('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
      const after30 = (await evaluate('hemifaceAnnotate.current()')).points[30];
      if (Math.abs(after30[0] - before30[0] - 16) > 0.5 || Math.abs(after30[1] - before30[1] - 8) > 0.5)
        fail('a touch drag of (16, 8) px moved point 30 by ' + [after30[0] - before30[0], after30[1] - before30[1]]);
      log('touch drag ok');
      if (!(await evaluate('hemifaceAnnotate.current().unsaved'))) fail('the change on the second image is not marked unsaved');
      await evaluate('setTimeout(() => location.reload(), 0), true');
      const deadline = Date.now() + 5000;
      while (dialogs.length === 0 && Date.now() < deadline) await sleep(25);
      if (dialogs.length === 0 || dialogs[0].type !== 'beforeunload') fail('leaving with unsaved changes did not ask (dialogs: ' + JSON.stringify(dialogs) + ')');
      await page('Page.handleJavaScriptDialog', { accept: false });
      await sleep(200);
      if (!(await evaluate('hemifaceAnnotate.unsavedNames().length === 1'))) fail('the page was left although the user stayed');
      unload = 'asked before leaving with unsaved changes; stayed';
      log(unload);
    }

    fs.writeFileSync(path.join(args.out, 'result.json'), JSON.stringify({
      image: first.name, point: i, requested: [args.dx, args.dy], moved_in_page: moved, scale,
      points_before: first.points, points_after: redone.points, second_image: second.name, unload,
    }, null, 1));
    if (problems.length > 0) fail('the page reported problems:\n  ' + problems.join('\n  '));
  } catch (error) {
    process.stdout.write('FAILED: ' + error.message + '\n');
    if (problems.length > 0) process.stdout.write('problems seen:\n  ' + problems.join('\n  ') + '\n');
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
