// Chart figures: one canvas per chart (drawn by the worker, see session.js),
// with a PNG button each.

import { button } from './dom.js';
import { saveCanvas } from './download.js';

/**
 * Makes sure `container` holds one figure per chart in `charts`
 * (`[{key, title, tall, time}]`), in order; returns the canvases by key.
 * Each canvas sits in a `.plot` box that overlays (cursor, readout) share.
 */
export function layoutCharts(container, charts, fileStem) {
  const wanted = charts.map((c) => c.key).join(',');
  if (container.dataset.keys !== wanted) {
    container.replaceChildren();
    for (const { key, title, tall, time } of charts) {
      const figure = document.createElement('figure');
      const caption = document.createElement('figcaption');
      const heading = document.createElement('span');
      heading.textContent = title;
      const canvas = document.createElement('canvas');
      canvas.dataset.chart = key;
      canvas.setAttribute('role', 'img');
      canvas.setAttribute('aria-label', `${title} chart`);
      if (tall) canvas.classList.add('tall');
      if (time) canvas.classList.add('time');
      const plot = document.createElement('div');
      plot.className = 'plot';
      plot.append(canvas);
      const png = button('PNG', `download the ${title} chart as PNG`, () => saveCanvas(`${container.dataset.stem}_${key}.png`, canvas));
      caption.append(heading, png);
      figure.append(caption, plot);
      container.append(figure);
    }
    container.dataset.keys = wanted;
  }
  container.dataset.stem = fileStem;
  return new Map([...container.querySelectorAll('canvas')].map((canvas) => [canvas.dataset.chart, canvas]));
}
