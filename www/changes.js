// The record of the calls that made the workspace what it is, so that a
// fresh worker can be given the same workspace after the analysis module
// traps (see session.js): the files as the browser's handles on them (read
// again from disk), a truth's bytes as a copy, a live recording as its CSV
// and its role, every setting.

// The calls that change the workspace: each that succeeds is kept.
const CHANGES = new Set(['loadSample', 'addFile', 'attachTruth', 'removeTruth', 'removeCapture', 'setRole', 'select', 'setCalibration', 'setSetting', 'liveStart', 'liveDisconnect']);
// The calls whose answer may be the index of a live recording just added.
const RECORDINGS = new Set(['liveFeed', 'liveStopRecording', 'liveDisconnect']);
// Settings that only say what is shown, each set on its own: among the
// settings set in a row, only the last of each is kept (the cursor and the
// zoom change at every move).
const VIEW_SETTINGS = new Set(['cursor', 'view']);

/** Whether call `name` changes the workspace. */
export const changes = (name) => CHANGES.has(name);

/** Whether call `name` is kept, or may add a live recording to keep. */
export const kept = (name) => CHANGES.has(name) || RECORDINGS.has(name);

/**
 * An empty record. `send(name, args)` posts a call to the worker in use
 * now (a promise of its answer). Returns `{keep, replay}`:
 *
 * - `keep(name, args, result)` after call `name` with `args` answered
 *   `result`: `args` as they were before the call was sent (its bytes are
 *   handed over then: see `beforeSending`);
 * - `replay(replace)` makes the workspace again with every change kept, in
 *   a fresh worker; a change that traps it again is left out (`replace()`
 *   then puts another fresh worker in place) and the rest made anew.
 *   Answers what could not be made again: `["label (why)"]`.
 */
export function changeRecord(send) {
  // `{name, setting, label, args()}` for each change kept, in the order they ran.
  const record = [];

  /** Keeps change `name` with `args`. */
  const keepChange = (name, args) => {
    if (name === 'setSetting') {
      // Set in a row: the same setting's last value stands for the earlier.
      for (let i = record.length - 1; i >= 0 && record[i].name === 'setSetting'; i--) {
        const earlier = record[i].setting;
        if (earlier === args[0] && (i === record.length - 1 || VIEW_SETTINGS.has(earlier))) {
          record.splice(i, 1);
          break;
        }
      }
    }
    const bytes = name === 'attachTruth';
    record.push({
      name,
      setting: name === 'setSetting' ? args[0] : undefined,
      label: name === 'addFile' ? args[0] : name === 'attachTruth' ? `the truth ${args[1]}` : name === 'setSetting' ? `the setting ${args[0]}=${args[1]}` : name,
      // A truth's bytes go as bytes again; a file (a Blob) the worker reads.
      args: async () => (bytes ? [args[0], args[1], new Uint8Array(await args[2].arrayBuffer())] : args),
    });
  };

  /** Keeps the live recording added at `index`: its text, name and role. */
  const keepRecording = (index) => {
    const text = Promise.all([send('captureName', [index]), send('textBlob', ['captureCsv', 'text/csv', index]), send('captures', [])]);
    const entry = { name: 'addFile', label: `the live recording ${index + 1}`, args: async () => (await text).slice(0, 2) };
    record.push(entry);
    // Read back as a file, its role is guessed again: it is set as recorded.
    record.push({ name: 'setRole', label: `the live recording's role`, args: async () => [index, (await text)[2][index].role] });
    text.then(([name]) => { entry.label = name; }, () => {});
  };

  const keep = (name, args, result) => {
    // A saved workspace opened replaces the whole workspace: what made the one before is moot.
    if (name === 'addFile' && result?.kind === 'workspace') record.length = 0;
    if (CHANGES.has(name)) keepChange(name, args);
    if (RECORDINGS.has(name) && typeof result === 'number') keepRecording(result);
  };

  const replay = async (replace) => {
    const stoppedAgain = [];
    const skipped = new Set();
    let failed = [];
    for (let done = false; !done;) {
      done = true;
      failed = [];
      for (let i = 0; i < record.length; i++) {
        if (skipped.has(i)) continue;
        try {
          await send(record[i].name, await record[i].args());
        } catch (again) {
          if (again.trapped) {
            skipped.add(i);
            stoppedAgain.push(`${record[i].label} (it stopped the module again)`);
            replace();
            done = false;
            break;
          }
          failed.push(`${record[i].label} (${again.message})`);
        }
      }
    }
    for (const i of [...skipped].sort((a, b) => b - a)) record.splice(i, 1);
    return [...stoppedAgain, ...failed];
  };

  return { keep, replay };
}

/** `args` as a change keeps them: bytes, which sending hands over, copied. */
export function beforeSending(args) {
  return args.map((a) => (a instanceof Uint8Array ? new Blob([a]) : a));
}
