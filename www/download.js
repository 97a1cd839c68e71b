// Saving text and canvases as files the user downloads.

/** Offers `blob` as a download named `name`. */
export function saveBlob(name, blob) {
  const url = URL.createObjectURL(blob);
  const link = document.createElement('a');
  link.href = url;
  link.download = name;
  document.body.append(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

/** Offers `text` as a CSV or text download named `name`. */
export function saveText(name, text, type = 'text/csv') {
  saveBlob(name, new Blob([text], { type: `${type};charset=utf-8` }));
}

/** Offers the canvas as a PNG named `name`. */
export function saveCanvas(name, canvas) {
  canvas.toBlob((blob) => {
    if (blob) saveBlob(name, blob);
  }, 'image/png');
}
