// The drop zone and the file picker: files in, bytes out.

/** The files of a picker or a drop as `[{name, bytes}]`. */
export function readFiles(fileList) {
  return Promise.all([...fileList].map(async (file) => ({ name: file.name, bytes: new Uint8Array(await file.arrayBuffer()) })));
}

/**
 * Calls `onFiles([{name, bytes}])` with the contents of files dropped on
 * `zone` or chosen with `button` (which opens `input`), and before reading
 * them `onStart(bytes)` with their total size.
 */
export function setupFileDrop({ zone, button, input, onFiles, onStart = () => {} }) {
  const read = async (fileList) => {
    const files = [...fileList];
    if (files.length > 0) onStart(files.reduce((total, file) => total + file.size, 0));
    const loaded = await readFiles(files);
    if (loaded.length > 0) onFiles(loaded);
  };

  button.addEventListener('click', () => input.click());
  input.addEventListener('change', () => {
    read(input.files);
    // Choosing the same file again must fire `change` again.
    input.value = '';
  });

  zone.addEventListener('dragover', (event) => {
    event.preventDefault();
    event.dataTransfer.dropEffect = 'copy';
    zone.classList.add('over');
  });
  zone.addEventListener('dragleave', () => zone.classList.remove('over'));
  zone.addEventListener('drop', (event) => {
    event.preventDefault();
    zone.classList.remove('over');
    read(event.dataTransfer.files);
  });
  // A file dropped beside the zone must not replace the page.
  window.addEventListener('dragover', (event) => event.preventDefault());
  window.addEventListener('drop', (event) => event.preventDefault());
}
