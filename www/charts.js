// Chart figures: one canvas per chart (drawn by the worker, see session.js),
// with a PNG button each.

import { button } from './dom.js';
import { saveCanvas } from './download.js';

/**
 * Makes sure `container` holds one figure per chart in `charts`
 * (`[{key, title, tall, time}]`), in order; returns the canvases by key.
 * Each canvas sits in a `.plot` box that overlays (cursor, readout) share.
 * A chart already there keeps its figure, so its canvas keeps what it
 * shows: hiding one method's chart redraws none of the others.
 */
export function layoutCharts(container, charts, fileStem) {
  const wanted = charts.map((c) => c.key).join(',');
  if (container.dataset.keys !== wanted) {
    const kept = new Map([...container.children].map((figure) => [figure.dataset.chart, figure]));
    const same = (figure, { title, tall, time }) =>
      figure.dataset.title === title && figure.dataset.tall === String(Boolean(tall)) && figure.dataset.time === String(Boolean(time));
    container.replaceChildren(
      ...charts.map((chart) => {
        const figure = kept.get(chart.key);
        return figure && same(figure, chart) ? figure : makeFigure(container, chart);
      }),
    );
    container.dataset.keys = wanted;
  }
  container.dataset.stem = fileStem;
  return new Map([...container.querySelectorAll('canvas')].map((canvas) => [canvas.dataset.chart, canvas]));
}

/** A chart's figure: its caption (title, PNG button) over its canvas. */
function makeFigure(container, { key, title, tall, time }) {
  const figure = document.createElement('figure');
  Object.assign(figure.dataset, { chart: key, title, tall: String(Boolean(tall)), time: String(Boolean(time)) });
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
  return figure;
}
