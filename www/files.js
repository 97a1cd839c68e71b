// The drop zone and the file picker: files in, handed on unread (the
// analysis worker reads each one as it comes from disk).

/**
 * Calls `onFiles([File])` with the files dropped on `zone` or chosen with
 * `button` (which opens `input`), after `onStart(bytes)` with their total size.
 */
export function setupFileDrop({ zone, button, input, onFiles, onStart = () => {} }) {
  const read = (fileList) => {
    const files = [...fileList];
    if (files.length === 0) return;
    onStart(files.reduce((total, file) => total + file.size, 0));
    onFiles(files);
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
