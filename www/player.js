// The replay of a capture, beside the charts drawn at the cursor (the 3D
// board): play and pause at 1× or 4×, which moves the cursor on every time
// chart; and the one or two methods those charts show.

const SPEEDS = [1, 4];

/**
 * Adds the controls to `caption`. `navigation` is the time navigation (its
 * cursor and range); `methods` the core's method list (`[{key, label}]`);
 * `chosen` the keys shown now; `onChoose(keys)` runs when they change.
 */
export function setupPlayer({ caption, navigation, methods, chosen, onChoose }) {
  const box = document.createElement('span');
  box.className = 'player';
  const play = document.createElement('button');
  play.type = 'button';
  play.textContent = 'Play';
  play.dataset.role = 'play';
  const speed = document.createElement('select');
  speed.setAttribute('aria-label', 'replay speed');
  for (const value of SPEEDS) speed.add(new Option(`${value}×`, String(value)));
  const pick = (label, allowNone) => {
    const select = document.createElement('select');
    select.setAttribute('aria-label', label);
    if (allowNone) select.add(new Option('(none)', ''));
    for (const { key, label: text } of methods) select.add(new Option(text, key));
    return select;
  };
  const first = pick('method shown first', false);
  const second = pick('method shown second', true);
  box.append(play, speed, first, second);
  caption.querySelector('span')?.after(box);

  const show = (keys) => {
    first.value = keys[0] ?? '';
    second.value = keys[1] ?? '';
  };
  show(chosen);
  const choose = () => onChoose([first.value, second.value].filter((key, i, all) => key && all.indexOf(key) === i));
  first.addEventListener('change', choose);
  second.addEventListener('change', choose);

  let playing = false;
  let last = 0;
  const stop = () => {
    playing = false;
    play.textContent = 'Play';
    play.setAttribute('aria-pressed', 'false');
  };
  const step = (now) => {
    if (!playing) return;
    const shown = navigation.range();
    // The capture went, or the controls were rebuilt: the replay ends.
    if (!shown || !play.isConnected) {
      stop();
      return;
    }
    const [, end] = shown;
    const t = (navigation.cursor() ?? end) + ((now - last) / 1000) * Number(speed.value);
    last = now;
    if (t >= end) {
      navigation.setCursor(end);
      stop();
      return;
    }
    navigation.setCursor(t);
    requestAnimationFrame(step);
  };
  play.addEventListener('click', () => {
    if (playing) {
      stop();
      return;
    }
    const shown = navigation.range();
    if (!shown) return;
    const [start, end] = shown;
    const at = navigation.cursor();
    // From the start of what is shown, unless the cursor is inside it.
    if (at === null || at < start || at >= end) navigation.setCursor(start);
    playing = true;
    play.textContent = 'Pause';
    play.setAttribute('aria-pressed', 'true');
    last = performance.now();
    requestAnimationFrame(step);
  });
  return { show, stop, playing: () => playing };
}
