// The settings form: shows the session's settings, sends each change back.

/**
 * Fills `form` from `settings` (from `session.settings()`) and the capture
 * list (for the calibration choice).
 */
export function renderSettings(form, settings, captures, calibrationChoice) {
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
  for (const method of ['triad', 'trapz', 'quat', 'strapdown', 'complementary']) {
    form.elements[`show-${method}`].checked = settings.shown.includes(method);
  }
  // Strapdown and Euler sequence are the corrected preset's.
  form.elements.euler.disabled = settings.preset === 'report';
  form.querySelector('#methods-shown').disabled = settings.preset === 'report';

  const calibration = form.elements.calibration;
  calibration.replaceChildren(
    new Option('auto: the latest rest capture', 'auto'),
    new Option('none: the analysed capture itself', 'itself'),
    ...captures.map((c) => new Option(c.name, String(c.index))),
  );
  calibration.value = calibrationChoice;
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
