// The settings form: shows the session's settings, sends each change back.
// The method checkboxes and method settings are built from the core's
// method table (`session.methods()`), so the page names no method itself.

/** A checkbox per method, and a group of number fields per method with settings. */
function renderMethods(form, methods, shown) {
  const checkboxes = form.querySelector('#methods-shown');
  const wanted = methods.map((m) => m.key).join(',');
  if (checkboxes.dataset.keys !== wanted) {
    checkboxes.querySelectorAll('label').forEach((label) => label.remove());
    for (const method of methods) {
      const label = document.createElement('label');
      const box = document.createElement('input');
      box.type = 'checkbox';
      box.name = `show-${method.key}`;
      label.title = method.description;
      const swatch = document.createElement('span');
      swatch.className = 'swatch';
      swatch.style.background = method.color;
      label.append(box, swatch, ` ${method.label}`);
      checkboxes.append(label);
    }
    checkboxes.dataset.keys = wanted;
  }
  for (const method of methods) form.elements[`show-${method.key}`].checked = shown.includes(method.key);

  const settings = form.querySelector('#method-settings');
  if (settings.dataset.keys !== wanted) {
    settings.querySelectorAll('details').forEach((group) => group.remove());
    for (const method of methods.filter((m) => m.settings.length > 0)) {
      const group = document.createElement('details');
      const summary = document.createElement('summary');
      summary.textContent = method.label;
      group.append(summary);
      for (const setting of method.settings) {
        const label = document.createElement('label');
        label.title = `${method.key}.${setting.name}: default ${setting.default}, from ${setting.min} to ${setting.max}`;
        const input = document.createElement('input');
        input.name = `${method.key}.${setting.name}`;
        input.inputMode = 'decimal';
        input.size = 8;
        const text = document.createElement('span');
        text.textContent = setting.doc;
        label.append(text, input);
        group.append(label);
      }
      settings.append(group);
    }
    settings.dataset.keys = wanted;
  }
  for (const method of methods) {
    for (const setting of method.settings) {
      const input = form.elements[`${method.key}.${setting.name}`];
      if (input && document.activeElement !== input) input.value = String(setting.value);
    }
  }
}

/**
 * Fills `form` from `settings` (from `session.settings()`), the method
 * table (`session.methods()`) and the capture list (for the calibration choice).
 */
export function renderSettings(form, settings, methods, captures, calibrationChoice) {
  const set = (name, value) => {
    const control = form.elements[name];
    if (control && document.activeElement !== control) control.value = value;
  };
  set('preset', settings.preset);
  set('accelerometer-map', settings.accelerometerMap);
  set('magnetometer-map', settings.magnetometerMap);
  set('gyroscope-map', settings.gyroscopeMap);
  set('accelerometer-scale', settings.accelerometerScale);
  set('magnetometer-scale', settings.magnetometerScale);
  set('gyroscope-scale', settings.gyroscopeScale);
  set('euler', settings.euler);
  renderMethods(form, methods, settings.shown);
  // Methods and the Euler sequence are the corrected preset's.
  form.elements.euler.disabled = settings.preset === 'report';
  form.querySelector('#methods-shown').disabled = settings.preset === 'report';
  form.querySelector('#method-settings').disabled = settings.preset === 'report';

  const calibration = form.elements.calibration;
  // Auto names the capture it chose (the core's choice: the latest rest
  // capture from the analysed one's source, the sample or the user's files).
  const chosen = calibrationChoice === 'auto' ? captures.find((c) => c.calibration) : undefined;
  const auto = calibrationChoice !== 'auto' ? 'auto: the latest rest capture' : chosen ? `auto: ${chosen.name}` : 'auto: none, the analysed capture itself';
  calibration.replaceChildren(
    new Option(auto, 'auto'),
    new Option('none: the analysed capture itself', 'itself'),
    ...captures.map((c) => new Option(c.name, String(c.index))),
  );
  calibration.value = calibrationChoice;
}

/** Fills the live method selector with the online methods. */
export function renderLiveMethods(select, methods, current) {
  const online = methods.filter((m) => m.online);
  if (select.options.length !== online.length) {
    select.replaceChildren(...online.map((m) => new Option(m.label, m.key)));
  }
  select.value = current;
}

/**
 * Calls `onChange(name, value)` when a control changes; text fields on
 * change (Enter or leaving the field), so half-typed values are not sent.
 */
export function watchSettings(form, onChange) {
  form.addEventListener('submit', (event) => event.preventDefault());
  form.addEventListener('change', (event) => {
    const control = event.target;
    const value = control.type === 'checkbox' ? String(control.checked) : control.value;
    onChange(control.name, value);
  });
}
