// The results in sections (sensors, methods, comparison, …), each with its
// charts and its tables, and a bar of links that reaches each in one click.
// Which sections there are, and what goes where, comes from the core.

/**
 * Makes sure `container` holds one section per entry of `sections`
 * (`[{key, title}]`) and `nav` a link to each; shows only those in `used`
 * (a Set of keys). Returns `{charts, tables}` by key: each section's chart
 * and table containers.
 */
export function layoutSections(container, nav, sections, used) {
  const wanted = sections.map((s) => s.key).join(',');
  if (container.dataset.keys !== wanted) {
    container.replaceChildren();
    nav.replaceChildren();
    for (const { key, title } of sections) {
      const section = document.createElement('section');
      section.id = `section-${key}`;
      section.dataset.section = key;
      const heading = document.createElement('h2');
      heading.id = `section-${key}-title`;
      heading.textContent = title;
      section.setAttribute('aria-labelledby', heading.id);
      const charts = document.createElement('div');
      charts.className = 'charts';
      const tables = document.createElement('div');
      tables.className = 'tables';
      section.append(heading, charts, tables);
      container.append(section);
      const link = document.createElement('a');
      link.href = `#${section.id}`;
      link.textContent = title;
      link.dataset.section = key;
      // Scroll without touching the address: it holds the settings.
      link.addEventListener('click', (event) => {
        event.preventDefault();
        section.scrollIntoView({ block: 'start' });
      });
      nav.append(link);
    }
    container.dataset.keys = wanted;
  }
  const charts = new Map();
  const tables = new Map();
  for (const section of container.querySelectorAll('section[data-section]')) {
    const key = section.dataset.section;
    section.hidden = !used.has(key);
    nav.querySelector(`a[data-section="${key}"]`).hidden = !used.has(key);
    charts.set(key, section.querySelector('.charts'));
    tables.set(key, section.querySelector('.tables'));
  }
  return { charts, tables };
}
