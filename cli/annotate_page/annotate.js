// The page of `hemiface annotate`: review and correct the 68 landmarks of each image.
// Plain JavaScript, no build step, served from the hemiface binary. Coordinates: landmarks
// are 0-based image pixels (the centre of the top-left pixel is (0, 0)), as the server sends
// them; the .pts it saves is 1-based (300-W).
(function () {
  'use strict';

  const COLOURS = { left: 'rgb(0, 120, 255)', right: 'rgb(255, 140, 0)', midline: 'rgb(0, 200, 0)', none: 'rgb(160, 160, 160)' };
  const SIDE_NAMES = { left: "subject's left", right: "subject's right", midline: 'midline', none: '' };
  const MAX_SCALE = 40;

  const token = new URLSearchParams(window.location.search).get('token') || '';
  const $ = (id) => document.getElementById(id);
  const canvas = $('canvas');
  const context = canvas.getContext('2d');

  const state = {
    side: [],      // 'left' | 'right' | 'midline' | 'none' per point
    partner: [],   // mirror partner per point (itself on the midline, -1 unpaired)
    midline: [],
    pairs: [],
    images: [],    // {name, review, image, points, saved, undo, redo, view}
    index: -1,
    mirror: false,
    drag: null,    // {kind: 'point' | 'pan', pointerId, startX, startY, ...}
    pointers: new Map(),
    pinch: null,
    hover: -1,
    saving: false,
    ready: false,
  };

  function apiUrl(path, params) {
    const query = new URLSearchParams(params || {});
    query.set('token', token);
    return path + '?' + query.toString();
  }

  async function fetchJson(path, params, init) {
    const response = await fetch(apiUrl(path, params), init);
    let body = null;
    try {
      body = await response.json();
    } catch (e) {
      body = null;
    }
    if (!response.ok) throw new Error((body && body.error) || (response.status + ' ' + response.statusText));
    return body;
  }

  function setStatus(text, isError) {
    const status = $('status');
    status.textContent = text;
    status.classList.toggle('error', !!isError);
  }

  function current() {
    return state.index >= 0 ? state.images[state.index] : null;
  }

  function isUnsaved(entry) {
    if (!entry.points || !entry.saved) return false;
    for (let i = 0; i < entry.points.length; ++i)
      if (entry.points[i][0] !== entry.saved[i][0] || entry.points[i][1] !== entry.saved[i][1]) return true;
    return false;
  }

  function pointsText(n) {
    return n + (n === 1 ? ' point' : ' points');
  }

  function copyPoints(points) {
    return points.map((p) => [p[0], p[1]]);
  }

  // ----- view: canvas (CSS px) = image * scale + offset -----

  function canvasSize() {
    const rect = canvas.getBoundingClientRect();
    return { width: rect.width, height: rect.height };
  }

  function fitView(entry) {
    const size = canvasSize();
    const w = entry.image.naturalWidth;
    const h = entry.image.naturalHeight;
    const scale = Math.min(size.width / w, size.height / h) * 0.96;
    entry.view = {
      scale: scale,
      x: (size.width - w * scale) / 2 + 0.5 * scale,
      y: (size.height - h * scale) / 2 + 0.5 * scale,
    };
  }

  function toCanvas(view, p) {
    return [p[0] * view.scale + view.x, p[1] * view.scale + view.y];
  }

  function toImage(view, c) {
    return [(c[0] - view.x) / view.scale, (c[1] - view.y) / view.scale];
  }

  function eventCanvasPoint(event) {
    const rect = canvas.getBoundingClientRect();
    return [event.clientX - rect.left, event.clientY - rect.top];
  }

  function zoomAt(entry, c, factor) {
    const view = entry.view;
    const fixed = toImage(view, c);
    const minScale = Math.min(canvasSize().width / entry.image.naturalWidth, canvasSize().height / entry.image.naturalHeight) * 0.25;
    view.scale = Math.min(MAX_SCALE, Math.max(minScale, view.scale * factor));
    view.x = c[0] - fixed[0] * view.scale;
    view.y = c[1] - fixed[1] * view.scale;
  }

  // ----- the face's symmetry axis and the mirror guide -----

  // The line through the midline points and the midpoints of the mirror pairs (their
  // principal direction): a point's partner is reflected across it.
  function symmetryAxis(points) {
    const samples = state.midline.map((m) => points[m]);
    for (const pair of state.pairs)
      samples.push([(points[pair.left][0] + points[pair.right][0]) / 2, (points[pair.left][1] + points[pair.right][1]) / 2]);
    let cx = 0, cy = 0;
    for (const s of samples) { cx += s[0]; cy += s[1]; }
    cx /= samples.length; cy /= samples.length;
    let sxx = 0, sxy = 0, syy = 0;
    for (const s of samples) {
      const dx = s[0] - cx, dy = s[1] - cy;
      sxx += dx * dx; sxy += dx * dy; syy += dy * dy;
    }
    const angle = 0.5 * Math.atan2(2 * sxy, sxx - syy);
    return { centre: [cx, cy], direction: [Math.cos(angle), Math.sin(angle)] };
  }

  function reflect(axis, p) {
    const vx = p[0] - axis.centre[0], vy = p[1] - axis.centre[1];
    const along = vx * axis.direction[0] + vy * axis.direction[1];
    return [axis.centre[0] + 2 * along * axis.direction[0] - vx, axis.centre[1] + 2 * along * axis.direction[1] - vy];
  }

  // ----- drawing -----

  function resizeCanvas() {
    const ratio = window.devicePixelRatio || 1;
    const size = canvasSize();
    const width = Math.max(1, Math.round(size.width * ratio));
    const height = Math.max(1, Math.round(size.height * ratio));
    if (canvas.width !== width || canvas.height !== height) {
      canvas.width = width;
      canvas.height = height;
    }
  }

  function draw() {
    resizeCanvas();
    const ratio = window.devicePixelRatio || 1;
    context.setTransform(1, 0, 0, 1, 0, 0);
    context.clearRect(0, 0, canvas.width, canvas.height);
    const entry = current();
    if (!entry || !entry.points) return;
    context.setTransform(ratio, 0, 0, ratio, 0, 0);
    const view = entry.view;
    context.imageSmoothingEnabled = view.scale < 4;
    const corner = toCanvas(view, [-0.5, -0.5]);
    context.drawImage(entry.image, corner[0], corner[1], entry.image.naturalWidth * view.scale, entry.image.naturalHeight * view.scale);

    const points = entry.points;
    if (state.mirror) {
      const axis = symmetryAxis(points);
      let lo = Infinity, hi = -Infinity;
      for (const p of points) {
        const t = (p[0] - axis.centre[0]) * axis.direction[0] + (p[1] - axis.centre[1]) * axis.direction[1];
        lo = Math.min(lo, t); hi = Math.max(hi, t);
      }
      const margin = 0.15 * (hi - lo);
      const a = toCanvas(view, [axis.centre[0] + (lo - margin) * axis.direction[0], axis.centre[1] + (lo - margin) * axis.direction[1]]);
      const b = toCanvas(view, [axis.centre[0] + (hi + margin) * axis.direction[0], axis.centre[1] + (hi + margin) * axis.direction[1]]);
      context.save();
      context.setLineDash([6, 4]);
      context.lineWidth = 1.5;
      context.strokeStyle = 'rgba(255, 255, 255, 0.85)';
      context.beginPath();
      context.moveTo(a[0], a[1]);
      context.lineTo(b[0], b[1]);
      context.stroke();
      context.restore();
      context.lineWidth = 1.5;
      for (let i = 0; i < points.length; ++i) {
        const j = state.partner[i];
        if (j < 0 || j === i) continue;
        const c = toCanvas(view, reflect(axis, points[j]));
        context.strokeStyle = COLOURS[state.side[i]];
        context.beginPath();
        context.arc(c[0], c[1], 5, 0, 2 * Math.PI);
        context.stroke();
      }
    }

    for (let i = 0; i < points.length; ++i) {
      const c = toCanvas(view, points[i]);
      const active = i === state.hover || (state.drag && state.drag.kind === 'point' && state.drag.index === i);
      context.beginPath();
      context.arc(c[0], c[1], active ? 5 : 3.5, 0, 2 * Math.PI);
      context.fillStyle = COLOURS[state.side[i]];
      context.fill();
      context.lineWidth = active ? 2 : 1;
      context.strokeStyle = active ? '#fff' : 'rgba(0, 0, 0, 0.7)';
      context.stroke();
    }
    if (state.hover >= 0) {
      const c = toCanvas(view, points[state.hover]);
      const label = String(state.hover);
      context.font = '12px system-ui, sans-serif';
      context.lineWidth = 3;
      context.strokeStyle = 'rgba(0, 0, 0, 0.8)';
      context.strokeText(label, c[0] + 8, c[1] - 8);
      context.fillStyle = '#fff';
      context.fillText(label, c[0] + 8, c[1] - 8);
    }
  }

  // ----- the list and the buttons -----

  function renderList() {
    const list = $('image-list');
    list.textContent = '';
    state.images.forEach((entry, i) => {
      const item = document.createElement('li');
      const name = document.createElement('span');
      name.textContent = entry.name;
      const mark = document.createElement('span');
      mark.className = 'mark';
      const unsaved = isUnsaved(entry);
      if (unsaved) {
        mark.textContent = '\u25cf';
        mark.title = 'unsaved changes';
      } else if (entry.review) {
        mark.textContent = '\u2713' + (entry.review.moved_points > 0 ? ' ' + entry.review.moved_points : '');
        mark.title = 'saved ' + entry.review.last_saved + '; ' + pointsText(entry.review.moved_points) + ' moved from the original';
      }
      item.append(name, mark);
      item.classList.toggle('current', i === state.index);
      item.classList.toggle('unsaved', unsaved);
      item.dataset.name = entry.name;
      item.addEventListener('click', () => show(i));
      list.append(item);
    });
    updateButtons();
  }

  function updateButtons() {
    const entry = current();
    $('prev').disabled = state.index <= 0;
    $('next').disabled = state.index < 0 || state.index >= state.images.length - 1;
    $('undo').disabled = !entry || entry.undo.length === 0;
    $('redo').disabled = !entry || entry.redo.length === 0;
    $('save').disabled = !entry || !entry.points || state.saving;
    document.title = (entry && isUnsaved(entry) ? '\u25cf ' : '') + 'hemiface annotate' + (entry ? ' \u2013 ' + entry.name : '');
  }

  function loadImage(url) {
    return new Promise((resolve, reject) => {
      const image = new Image();
      image.onload = () => resolve(image);
      image.onerror = () => reject(new Error('cannot load the image'));
      image.src = url;
    });
  }

  async function show(i) {
    if (i < 0 || i >= state.images.length) return;
    const entry = state.images[i];
    if (!entry.points) {
      setStatus('loading ' + entry.name + ' \u2026');
      try {
        const [points, image] = await Promise.all([fetchJson('/api/points', { name: entry.name }), loadImage(apiUrl('/api/image', { name: entry.name }))]);
        entry.image = image;
        entry.points = copyPoints(points.points);
        entry.saved = copyPoints(points.points);
        entry.review = points.review;
        fitView(entry);
      } catch (error) {
        setStatus(entry.name + ': ' + error.message, true);
        return;
      }
    }
    state.index = i;
    state.hover = -1;
    const position = (i + 1) + '/' + state.images.length + ' ' + entry.name;
    setStatus(entry.review ? position + ': saved ' + entry.review.saves + '\u00d7, ' + pointsText(entry.review.moved_points) + ' moved' : position);
    renderList();
    draw();
  }

  // ----- editing -----

  function applyMove(entry, move, to) {
    entry.points[move.index] = [to[0], to[1]];
  }

  function undo() {
    const entry = current();
    if (!entry || entry.undo.length === 0) return;
    const move = entry.undo.pop();
    applyMove(entry, move, move.from);
    entry.redo.push(move);
    renderList();
    draw();
  }

  function redo() {
    const entry = current();
    if (!entry || entry.redo.length === 0) return;
    const move = entry.redo.pop();
    applyMove(entry, move, move.to);
    entry.undo.push(move);
    renderList();
    draw();
  }

  function ptsText(points) {
    const lines = ['version: 1', 'n_points:  ' + points.length, '{'];
    for (const p of points) lines.push((p[0] + 1) + ' ' + (p[1] + 1));
    lines.push('}');
    return lines.join('\n') + '\n';
  }

  async function save() {
    const entry = current();
    if (!entry || !entry.points || state.saving) return;
    state.saving = true;
    updateButtons();
    const sent = copyPoints(entry.points);
    setStatus('saving ' + entry.name + ' \u2026');
    try {
      const result = await fetchJson('/api/save', { name: entry.name }, {
        method: 'POST',
        headers: { 'Content-Type': 'text/plain; charset=utf-8' },
        body: ptsText(sent),
      });
      entry.saved = sent;
      entry.review = result.review;
      setStatus('saved ' + entry.name + ': ' + pointsText(result.moved_points) + ' moved from the original, ' + result.moved_last_save + ' by this save');
    } catch (error) {
      setStatus('not saved: ' + error.message, true);
    } finally {
      state.saving = false;
      renderList();
    }
  }

  function nearestPoint(entry, c, radius) {
    let best = -1, bestDistance = radius;
    entry.points.forEach((p, i) => {
      const q = toCanvas(entry.view, p);
      const distance = Math.hypot(q[0] - c[0], q[1] - c[1]);
      if (distance <= bestDistance) { best = i; bestDistance = distance; }
    });
    return best;
  }

  function onPointerDown(event) {
    const entry = current();
    if (!entry || !entry.points || (event.pointerType === 'mouse' && event.button !== 0)) return;
    event.preventDefault();
    canvas.setPointerCapture(event.pointerId);
    const c = eventCanvasPoint(event);
    state.pointers.set(event.pointerId, c);
    if (state.pointers.size === 2 && (!state.drag || state.drag.kind === 'pan')) {
      // Two fingers: pinch to zoom (and pan with their midpoint).
      const [a, b] = [...state.pointers.values()];
      state.drag = null;
      state.pinch = { distance: Math.hypot(a[0] - b[0], a[1] - b[1]), middle: [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2] };
      return;
    }
    if (state.pointers.size > 1) return;
    const hit = nearestPoint(entry, c, event.pointerType === 'touch' ? 24 : 10);
    if (hit >= 0) {
      state.drag = { kind: 'point', pointerId: event.pointerId, index: hit, start: c, from: entry.points[hit].slice() };
      state.hover = hit;
      canvas.classList.add('dragging');
    } else {
      state.drag = { kind: 'pan', pointerId: event.pointerId, start: c, view: { x: entry.view.x, y: entry.view.y } };
    }
    draw();
  }

  function onPointerMove(event) {
    const entry = current();
    if (!entry || !entry.points) return;
    const c = eventCanvasPoint(event);
    if (state.pointers.has(event.pointerId)) state.pointers.set(event.pointerId, c);
    if (state.pinch && state.pointers.size === 2) {
      const [a, b] = [...state.pointers.values()];
      const distance = Math.hypot(a[0] - b[0], a[1] - b[1]);
      const middle = [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2];
      entry.view.x += middle[0] - state.pinch.middle[0];
      entry.view.y += middle[1] - state.pinch.middle[1];
      if (state.pinch.distance > 0) zoomAt(entry, middle, distance / state.pinch.distance);
      state.pinch = { distance: distance, middle: middle };
      draw();
      return;
    }
    const drag = state.drag;
    if (drag && drag.pointerId === event.pointerId) {
      const dx = (c[0] - drag.start[0]), dy = (c[1] - drag.start[1]);
      if (drag.kind === 'point') {
        entry.points[drag.index] = [drag.from[0] + dx / entry.view.scale, drag.from[1] + dy / entry.view.scale];
      } else {
        entry.view.x = drag.view.x + dx;
        entry.view.y = drag.view.y + dy;
      }
      draw();
      return;
    }
    if (!drag && event.pointerType !== 'touch') {
      const hover = nearestPoint(entry, c, 10);
      if (hover !== state.hover) {
        state.hover = hover;
        canvas.classList.toggle('over-point', hover >= 0);
        if (hover >= 0) setStatus('point ' + hover + (SIDE_NAMES[state.side[hover]] ? ' (' + SIDE_NAMES[state.side[hover]] + ')' : ''));
        draw();
      }
    }
  }

  function onPointerUp(event) {
    const entry = current();
    state.pointers.delete(event.pointerId);
    if (state.pointers.size < 2) state.pinch = null;
    const drag = state.drag;
    if (!entry || !drag || drag.pointerId !== event.pointerId) return;
    state.drag = null;
    canvas.classList.remove('dragging');
    if (drag.kind === 'point') {
      const to = entry.points[drag.index];
      if (to[0] !== drag.from[0] || to[1] !== drag.from[1]) {
        entry.undo.push({ index: drag.index, from: drag.from, to: to.slice() });
        entry.redo = [];
      }
      renderList();
    }
    draw();
  }

  function onWheel(event) {
    const entry = current();
    if (!entry || !entry.points) return;
    event.preventDefault();
    const pixels = event.deltaMode === 1 ? event.deltaY * 16 : event.deltaMode === 2 ? event.deltaY * 400 : event.deltaY;
    zoomAt(entry, eventCanvasPoint(event), Math.exp(-pixels * 0.002));
    draw();
  }

  function onKeyDown(event) {
    const control = event.ctrlKey || event.metaKey;
    const key = event.key.toLowerCase();
    if (control && key === 's') {
      event.preventDefault();
      save();
    } else if (control && (key === 'y' || (key === 'z' && event.shiftKey))) {
      event.preventDefault();
      redo();
    } else if (control && key === 'z') {
      event.preventDefault();
      undo();
    } else if (control || event.altKey) {
      return;
    } else if (event.key === 'ArrowRight' || event.key === 'PageDown') {
      event.preventDefault();
      show(state.index + 1);
    } else if (event.key === 'ArrowLeft' || event.key === 'PageUp') {
      event.preventDefault();
      show(state.index - 1);
    } else if (key === 'm') {
      $('mirror').checked = !$('mirror').checked;
      setMirror($('mirror').checked);
    } else if (key === 'f') {
      const entry = current();
      if (entry && entry.points) { fitView(entry); draw(); }
    }
  }

  function setMirror(on) {
    state.mirror = on;
    draw();
  }

  async function start() {
    $('prev').addEventListener('click', () => show(state.index - 1));
    $('next').addEventListener('click', () => show(state.index + 1));
    $('undo').addEventListener('click', undo);
    $('redo').addEventListener('click', redo);
    $('save').addEventListener('click', save);
    $('fit').addEventListener('click', () => { const entry = current(); if (entry && entry.points) { fitView(entry); draw(); } });
    $('mirror').addEventListener('change', (event) => setMirror(event.target.checked));
    canvas.addEventListener('pointerdown', onPointerDown);
    canvas.addEventListener('pointermove', onPointerMove);
    canvas.addEventListener('pointerup', onPointerUp);
    canvas.addEventListener('pointercancel', onPointerUp);
    canvas.addEventListener('pointerleave', () => { if (!state.drag && state.hover >= 0) { state.hover = -1; draw(); } });
    canvas.addEventListener('wheel', onWheel, { passive: false });
    window.addEventListener('keydown', onKeyDown);
    window.addEventListener('resize', draw);
    window.addEventListener('beforeunload', (event) => {
      if (state.images.some(isUnsaved)) {
        event.preventDefault();
        event.returnValue = '';
      }
    });
    try {
      const [scheme, listing] = await Promise.all([fetchJson('/api/scheme'), fetchJson('/api/images')]);
      state.side = new Array(scheme.num_points).fill('none');
      state.partner = new Array(scheme.num_points).fill(-1);
      state.pairs = scheme.pairs;
      state.midline = scheme.midline;
      for (const pair of scheme.pairs) {
        state.side[pair.left] = 'left';
        state.side[pair.right] = 'right';
        state.partner[pair.left] = pair.right;
        state.partner[pair.right] = pair.left;
      }
      for (const m of scheme.midline) {
        state.side[m] = 'midline';
        state.partner[m] = m;
      }
      state.images = listing.images.map((image) => ({ name: image.name, review: image.review, image: null, points: null, saved: null, undo: [], redo: [], view: null }));
      renderList();
      await show(0);
      state.ready = true;
    } catch (error) {
      setStatus('cannot start: ' + error.message, true);
    }
  }

  // For tests and scripts: where a landmark is on screen, through the page's own transform.
  window.hemifaceAnnotate = {
    get ready() { return state.ready; },
    get scale() { const entry = current(); return entry && entry.view ? entry.view.scale : NaN; },
    get mirror() { return state.mirror; },
    pointOnScreen(i) {
      const entry = current();
      const rect = canvas.getBoundingClientRect();
      const c = toCanvas(entry.view, entry.points[i]);
      return { x: rect.left + c[0], y: rect.top + c[1] };
    },
    current() {
      const entry = current();
      return entry ? { name: entry.name, points: copyPoints(entry.points), unsaved: isUnsaved(entry), undo: entry.undo.length, redo: entry.redo.length } : null;
    },
    unsavedNames() { return state.images.filter(isUnsaved).map((entry) => entry.name); },
    get saving() { return state.saving; },
  };

  start();
})();
