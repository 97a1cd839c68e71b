// Small DOM helpers shared by the page's modules.

/** A `<button type="button">` with visible `text`, an accessible `label` and a click handler. */
export function button(text, label, onClick) {
  const element = document.createElement('button');
  element.type = 'button';
  element.textContent = text;
  element.setAttribute('aria-label', label);
  element.title = label;
  element.addEventListener('click', onClick);
  return element;
}
