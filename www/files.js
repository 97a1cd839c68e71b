// The drop zone and the file picker: files in, bytes out.

/**
 * Calls `onFiles([{name, bytes}])` with the contents of files dropped on
 * `zone` or chosen with `button` (which opens `input`).
 */
export function setupFileDrop({ zone, button, input, onFiles }) {
  const read = async (fileList) => {
    const files = [...fileList];
    const loaded = await Promise.all(files.map(async (file) => ({
      name: file.name,
      bytes: new Uint8Array(await file.arrayBuffer()),
    })));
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
