// Linked time navigation over every time chart: one range and one cursor.
// Drag selects a range to zoom to; the wheel zooms about the pointer;
// shift-drag pans; on touch, one finger pans, two pinch, a tap places the
// cursor and a double tap resets; with the keyboard (a chart focused) the
// arrows pan, + and - zoom, [ and ] move the cursor, Escape resets, as does
// a double click. The worker redraws the charts for the range at full
// detail; the cursor and the readout are drawn over them here, so they
// follow the pointer without a redraw.

/** The range is never narrower than this share of the capture. */
const NARROWEST = 1e-5;

/** Canvas CSS pixels per device pixel of its bitmap. */
const cssPerPixel = (canvas) => (canvas.clientWidth > 0 && canvas.width > 0 ? canvas.clientWidth / canvas.width : 1);

/** The frame (a panel's plotting area, see drawInto) under CSS point `x, y` of `canvas`, else the nearest in y. */
function frameAt(canvas, x, y) {
  const frames = canvas.frames ?? [];
  const scale = cssPerPixel(canvas);
  const inside = frames.find((f) => y >= f.top * scale && y <= f.bottom * scale);
  return inside ?? frames.reduce((best, f) => {
    const distance = Math.min(Math.abs(y - f.top * scale), Math.abs(y - f.bottom * scale));
    return !best || distance < best.distance ? { frame: f, distance } : best;
  }, null)?.frame;
}

/** Time at CSS x of `canvas` in `frame`. */
function timeAt(canvas, frame, x) {
  const scale = cssPerPixel(canvas);
  const fraction = (x / scale - frame.left) / Math.max(1, frame.right - frame.left);
  return frame.start + fraction * (frame.end - frame.start);
}

/** CSS x of time `t` in `frame` of `canvas`. */
function xAt(canvas, frame, t) {
  const scale = cssPerPixel(canvas);
  return (frame.left + ((t - frame.start) / (frame.end - frame.start)) * (frame.right - frame.left)) * scale;
}

const formatValue = (value) => {
  if (!Number.isFinite(value)) return '–';
  const size = Math.abs(value);
  return size !== 0 && (size < 1e-3 || size >= 1e5) ? value.toExponential(3) : value.toFixed(size < 1 ? 4 : size < 100 ? 3 : 1);
};

/**
 * Wires the navigation. `session` is the worker's Session; `onRange()` runs
 * after the range changed (redraw the time charts); `onCursor(t)` after the
 * cursor moved. Returns the handle the page and the player use:
 * `{attach(canvases), setSpan(span), setCursor(t), cursor(), range(),
 * setRange(range), place()}`.
 */
export function setupNavigation({ session, onRange, onCursor }) {
  let span = null; // [start, end] of the analysed capture, s
  let range = null; // [start, end] shown, or null for the whole span
  let cursor = null; // s, or null
  let charts = []; // [{key, canvas, overlay}]
  let hovered = null; // the chart whose readout shows
  let reading = false;
  let readAgain = false;

  const shown = () => range ?? span;

  const clamp = (wanted) => {
    if (!span || !wanted) return null;
    const full = span[1] - span[0];
    let [start, end] = wanted[0] <= wanted[1] ? wanted : [wanted[1], wanted[0]];
    const width = Math.min(full, Math.max(end - start, full * NARROWEST));
    if (end - start < width) {
      const middle = (start + end) / 2;
      [start, end] = [middle - width / 2, middle + width / 2];
    }
    if (start < span[0]) [start, end] = [span[0], span[0] + width];
    if (end > span[1]) [start, end] = [span[1] - width, span[1]];
    // The whole capture again: no range at all.
    return width >= full * (1 - 1e-9) ? null : [start, end];
  };

  const setRange = async (wanted) => {
    const next = clamp(wanted);
    if (next === range || (next && range && next[0] === range[0] && next[1] === range[1])) return;
    range = next;
    await session.setSetting('view', range ? `${range[0]}..${range[1]}` : 'all');
    onRange();
  };

  const zoom = (factor, about) => {
    const [start, end] = shown();
    const at = about ?? (start + end) / 2;
    setRange([at - (at - start) * factor, at + (end - at) * factor]);
  };

  const pan = (seconds) => {
    const [start, end] = shown();
    setRange([start + seconds, end + seconds]);
  };

  /** Draws the cursor line on every chart, and the readout of the hovered one. */
  const place = () => {
    for (const { canvas, overlay } of charts) {
      const lines = overlay.querySelectorAll('.cursor-line');
      const frames = canvas.frames ?? [];
      frames.forEach((frame, i) => {
        let line = lines[i];
        if (!line) {
          line = document.createElement('div');
          line.className = 'cursor-line';
          overlay.append(line);
        }
        const visible = cursor !== null && cursor >= frame.start && cursor <= frame.end;
        line.hidden = !visible;
        if (visible) {
          const scale = cssPerPixel(canvas);
          line.style.left = `${xAt(canvas, frame, cursor)}px`;
          line.style.top = `${frame.top * scale}px`;
          line.style.height = `${(frame.bottom - frame.top) * scale}px`;
        }
      });
      for (const extra of [...lines].slice(frames.length)) extra.remove();
    }
    readout();
  };

  const readout = async () => {
    if (reading) {
      readAgain = true;
      return;
    }
    const chart = hovered;
    for (const { overlay } of charts) {
      if (overlay !== chart?.overlay) overlay.querySelector('.readout').hidden = true;
    }
    if (!chart || cursor === null) {
      if (chart) chart.overlay.querySelector('.readout').hidden = true;
      return;
    }
    reading = true;
    try {
      const readings = await session.readout(chart.key, cursor);
      const box = chart.overlay.querySelector('.readout');
      const rows = readings.map((r) => `<tr><th scope="row">${r.quantity ? `${r.quantity} ` : ''}${r.series}</th><td>${formatValue(r.value)}</td><td>${r.unit}</td></tr>`);
      const at = readings.length ? readings[0].time : cursor;
      box.innerHTML = `<p>t = ${at.toFixed(3)} s</p><table>${rows.join('')}</table>`;
      box.hidden = false;
      // Beside the cursor, on the side with room.
      const x = chart.canvas.frames?.[0] ? xAt(chart.canvas, chart.canvas.frames[0], cursor) : 0;
      const left = x + box.offsetWidth + 16 < chart.canvas.clientWidth ? x + 12 : Math.max(0, x - box.offsetWidth - 12);
      box.style.left = `${left}px`;
    } catch {
      // A readout asked while the analysis changes: the next move asks again.
    } finally {
      reading = false;
      if (readAgain) {
        readAgain = false;
        readout();
      }
    }
  };

  const setCursor = (t) => {
    cursor = t === null || !span ? null : Math.min(span[1], Math.max(span[0], t));
    place();
    onCursor(cursor);
  };

  const wire = (chart) => {
    const { canvas, overlay } = chart;
    const selection = overlay.querySelector('.selection');
    const local = (event) => {
      const box = canvas.getBoundingClientRect();
      return { x: event.clientX - box.left, y: event.clientY - box.top };
    };
    const pointers = new Map(); // pointerId → {x, y}
    let gesture = null;
    let lastTap = 0;

    const showSelection = (frame, a, b) => {
      const scale = cssPerPixel(canvas);
      selection.hidden = false;
      selection.style.left = `${Math.min(a, b)}px`;
      selection.style.width = `${Math.abs(b - a)}px`;
      selection.style.top = `${frame.top * scale}px`;
      selection.style.height = `${(frame.bottom - frame.top) * scale}px`;
    };

    canvas.addEventListener('pointerdown', (event) => {
      if (event.button !== 0 || !span) return;
      const point = local(event);
      const frame = frameAt(canvas, point.x, point.y);
      if (!frame) return;
      try {
        canvas.setPointerCapture(event.pointerId);
      } catch {
        // A pointer the browser no longer tracks: follow it without capture.
      }
      pointers.set(event.pointerId, point);
      if (event.pointerType === 'touch') {
        if (pointers.size === 2) {
          const [a, b] = [...pointers.values()];
          gesture = { kind: 'pinch', frame, times: [timeAt(canvas, frame, a.x), timeAt(canvas, frame, b.x)] };
        } else {
          gesture = { kind: 'touch', frame, x: point.x, range: shown(), moved: false };
        }
        return;
      }
      gesture = event.shiftKey
        ? { kind: 'pan', frame, x: point.x, range: shown() }
        : { kind: 'select', frame, x: point.x };
    });

    canvas.addEventListener('pointermove', (event) => {
      const point = local(event);
      if (pointers.has(event.pointerId)) pointers.set(event.pointerId, point);
      const frame = gesture?.frame ?? frameAt(canvas, point.x, point.y);
      if (!frame) return;
      if (!gesture || gesture.kind === 'select') {
        hovered = chart;
        setCursor(timeAt(canvas, frame, point.x));
      }
      if (!gesture) return;
      if (gesture.kind === 'select') {
        showSelection(frame, gesture.x, point.x);
      } else if (gesture.kind === 'pan' || gesture.kind === 'touch') {
        if (Math.abs(point.x - gesture.x) > 4) gesture.moved = true;
        const shift = -(point.x - gesture.x) * ((gesture.range[1] - gesture.range[0]) / ((frame.right - frame.left) * cssPerPixel(canvas)));
        if (gesture.moved || gesture.kind === 'pan') setRange([gesture.range[0] + shift, gesture.range[1] + shift]);
      } else if (gesture.kind === 'pinch' && pointers.size === 2) {
        // Keep the times first touched under the two fingers.
        const [a, b] = [...pointers.values()];
        if (Math.abs(b.x - a.x) < 8) return;
        const secondsPerPixel = (gesture.times[1] - gesture.times[0]) / (b.x - a.x);
        const left = frame.left * cssPerPixel(canvas);
        const start = gesture.times[0] - (a.x - left) * secondsPerPixel;
        setRange([start, start + (frame.right - frame.left) * cssPerPixel(canvas) * secondsPerPixel]);
      }
    });

    const end = (event) => {
      const point = local(event);
      pointers.delete(event.pointerId);
      const done = gesture;
      if (!done) return;
      if (done.kind === 'pinch') {
        // One finger still down goes on as a pan from here.
        const [rest] = [...pointers.values()];
        gesture = rest ? { kind: 'touch', frame: done.frame, x: rest.x, range: shown(), moved: true } : null;
        return;
      }
      gesture = null;
      selection.hidden = true;
      if (done.kind === 'select' && Math.abs(point.x - done.x) > 4) {
        setRange([timeAt(canvas, done.frame, done.x), timeAt(canvas, done.frame, point.x)]);
      } else if (done.kind === 'touch' && !done.moved) {
        const now = performance.now();
        if (now - lastTap < 350) setRange(null);
        lastTap = now;
        hovered = chart;
        setCursor(timeAt(canvas, done.frame, point.x));
      }
    };
    canvas.addEventListener('pointerup', end);
    canvas.addEventListener('pointercancel', (event) => {
      pointers.delete(event.pointerId);
      gesture = null;
      selection.hidden = true;
    });
    canvas.addEventListener('pointerleave', (event) => {
      if (event.pointerType === 'mouse' && !gesture && hovered === chart) {
        hovered = null;
        overlay.querySelector('.readout').hidden = true;
      }
    });
    canvas.addEventListener('dblclick', () => setRange(null));
    canvas.addEventListener('wheel', (event) => {
      if (!span) return;
      const point = local(event);
      const frame = frameAt(canvas, point.x, point.y);
      if (!frame) return;
      event.preventDefault();
      zoom(Math.exp(Math.max(-2, Math.min(2, event.deltaY * 0.0015))), timeAt(canvas, frame, point.x));
    }, { passive: false });
    canvas.addEventListener('focus', () => {
      hovered = chart;
      place();
    });
    canvas.addEventListener('keydown', (event) => {
      if (!span) return;
      const [start, endTime] = shown();
      const width = endTime - start;
      const keys = {
        ArrowLeft: () => pan(-0.1 * width),
        ArrowRight: () => pan(0.1 * width),
        '+': () => zoom(0.5, cursor ?? undefined),
        '=': () => zoom(0.5, cursor ?? undefined),
        ArrowUp: () => zoom(0.5, cursor ?? undefined),
        '-': () => zoom(2, cursor ?? undefined),
        ArrowDown: () => zoom(2, cursor ?? undefined),
        '[': () => setCursor((cursor ?? start) - 0.01 * width),
        ']': () => setCursor((cursor ?? start) + 0.01 * width),
        Escape: () => setRange(null),
      };
      const action = keys[event.key];
      if (!action) return;
      event.preventDefault();
      hovered = chart;
      action();
    });
  };

  return {
    /** Takes over the time charts `[{key, canvas}]` (each canvas in a figure). */
    attach(list) {
      charts = list.map(({ key, canvas }) => {
        if (!canvas.navigation) {
          const overlay = document.createElement('div');
          overlay.className = 'chart-overlay';
          overlay.innerHTML = '<div class="selection" hidden></div><div class="readout" role="status" aria-live="off" hidden></div>';
          canvas.after(overlay);
          canvas.navigation = { key, canvas, overlay };
          canvas.tabIndex = 0;
          canvas.setAttribute('aria-keyshortcuts', 'ArrowLeft ArrowRight + - [ ] Escape');
          canvas.title = 'Drag to zoom to a range, wheel to zoom, shift-drag or the arrow keys to pan, double-click or Escape to reset';
          wire(canvas.navigation);
        }
        return canvas.navigation;
      });
      place();
    },
    /** The analysed capture's span `[start, end]` (s), and the range and cursor the core holds. */
    setSpan(next, heldRange, heldCursor) {
      span = next;
      range = span && heldRange ? heldRange : null;
      cursor = span && heldCursor !== null && heldCursor !== undefined ? heldCursor : null;
    },
    setCursor,
    cursor: () => cursor,
    range: () => shown(),
    setRange,
    place,
  };
}
