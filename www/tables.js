// Tables from the core (`{id, title, columns, rows, note}`) as HTML.

// Numbers are right-aligned for comparison; words and vectors read from the left.
const NUMBER = /^[-+]?\d+(\.\d+)?$/;

// What each container shows, so that the same tables are not built again.
const shown = new WeakMap();

/** Replaces the contents of `container` with `tables` (unless it shows them already). */
export function renderTables(container, tables) {
  const text = JSON.stringify(tables);
  if (shown.get(container) === text) return;
  shown.set(container, text);
  container.replaceChildren();
  for (const table of tables) {
    const scroll = document.createElement('div');
    scroll.className = 'scroll';
    const element = document.createElement('table');
    element.dataset.table = table.id;
    element.createCaption().textContent = table.title;
    const head = element.createTHead().insertRow();
    for (const column of table.columns) {
      const th = document.createElement('th');
      th.scope = 'col';
      th.textContent = column;
      head.append(th);
    }
    const body = element.createTBody();
    for (const row of table.rows) {
      const tr = body.insertRow();
      row.forEach((value, i) => {
        const td = i === 0 ? document.createElement('th') : document.createElement('td');
        if (i === 0) td.scope = 'row';
        td.textContent = value;
        if (i > 0 && !NUMBER.test(value)) td.className = 'text';
        tr.append(td);
      });
    }
    scroll.append(element);
    if (table.note) {
      const note = document.createElement('p');
      note.className = table.id === 'alignment' ? 'note verdict' : 'note';
      note.textContent = table.note;
      scroll.append(note);
    }
    container.append(scroll);
  }
}
