// The list of loaded captures: analyse, role, download, remove; and the
// errors of files that did not load.

import { button } from './dom.js';

const ROLES = ['rest', 'interference', 'motion'];

function cell(row, ...children) {
  const td = document.createElement('td');
  td.append(...children);
  row.append(td);
  return td;
}

/** A button that opens a file picker and hands the chosen file to `onFile(file)`. */
function fileButton(text, label, onFile) {
  const input = document.createElement('input');
  input.type = 'file';
  input.accept = '.csv,.txt,text/csv,text/plain';
  input.hidden = true;
  input.addEventListener('change', () => {
    if (input.files.length > 0) onFile(input.files[0]);
    input.value = '';
  });
  const open = button(text, label, () => input.click());
  open.append(input);
  return open;
}

/**
 * Renders `captures` (from `session.captures()`) into `tbody`. `actions`
 * has `select(index)`, `setRole(index, role)`, `download(index)`, `remove(index)`,
 * `attachTruth(index, file)` and `removeTruth(index)`.
 * `analysisError`, when set, is shown under the analysed capture.
 */
export function renderCaptures(tbody, captures, actions, analysisError) {
  tbody.replaceChildren();
  for (const capture of captures) {
    const row = document.createElement('tr');
    row.dataset.index = capture.index;
    if (capture.analysed) row.classList.add('analysed');

    const radio = document.createElement('input');
    radio.type = 'radio';
    radio.name = 'analysed';
    radio.checked = capture.analysed;
    radio.setAttribute('aria-label', `analyse ${capture.name}`);
    radio.addEventListener('change', () => actions.select(capture.index));
    cell(row, radio);

    const name = document.createElement('div');
    name.className = 'name';
    name.textContent = capture.name + (capture.calibration ? ' (calibration)' : '');
    const meta = document.createElement('div');
    meta.className = 'meta';
    const gaps = capture.gaps > 0 ? `, ${capture.gaps} gaps` : '';
    meta.textContent = `${capture.sample ? 'sample · ' : ''}${capture.rows} rows · ${capture.rateHz.toFixed(1)} Hz · ${capture.durationS.toFixed(1)} s · ${capture.timeColumn}${gaps}`;
    const truth = document.createElement('div');
    truth.className = 'truth';
    if (capture.truth) {
      truth.append(`truth: ${capture.truth} `, button('✕', `remove the truth of ${capture.name}`, () => actions.removeTruth(capture.index)));
    } else {
      truth.append(fileButton('truth…', `attach a truth file to ${capture.name}`, (file) => actions.attachTruth(capture.index, file)));
    }
    const info = cell(row, name, meta, truth);
    if (capture.warnings.length > 0) {
      const warnings = document.createElement('ul');
      warnings.className = 'warnings';
      for (const text of capture.warnings) {
        const item = document.createElement('li');
        item.textContent = text;
        warnings.append(item);
      }
      info.append(warnings);
    }
    if (capture.analysed && analysisError) {
      const error = document.createElement('div');
      error.className = 'error';
      error.textContent = analysisError;
      info.append(error);
    }

    const role = document.createElement('select');
    role.setAttribute('aria-label', `role of ${capture.name}`);
    for (const value of ROLES) role.add(new Option(value, value, false, value === capture.role));
    role.addEventListener('change', () => actions.setRole(capture.index, role.value));
    cell(row, role);

    const download = button('CSV', `download ${capture.name}`, () => actions.download(capture.index));
    const remove = button('✕', `remove ${capture.name}`, () => actions.remove(capture.index));
    cell(row, download, remove).className = 'actions';

    tbody.append(row);
  }
}

/** Adds an error for a file that did not load, with a button to dismiss it. */
export function showFileError(list, message) {
  const item = document.createElement('li');
  const text = document.createElement('span');
  text.textContent = message;
  item.append(text, button('✕', 'dismiss this error', () => item.remove()));
  list.append(item);
}
