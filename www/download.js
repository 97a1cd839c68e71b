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

/** The canvas as a PNG data URL, encoded off the main thread. */
export function canvasDataUrl(canvas) {
  return new Promise((resolve, reject) => {
    canvas.toBlob((blob) => {
      if (!blob) {
        reject(new Error('the chart could not be encoded'));
        return;
      }
      const reader = new FileReader();
      reader.onload = () => resolve(reader.result);
      reader.onerror = () => reject(reader.error);
      reader.readAsDataURL(blob);
    }, 'image/png');
  });
}

/** Offers the canvas as a PNG named `name`. */
export function saveCanvas(name, canvas) {
  canvas.toBlob((blob) => {
    if (blob) saveBlob(name, blob);
  }, 'image/png');
}
