// Web Serial: the port is chosen on the user's click, read until the board
// goes away or the user disconnects; the reader's lock is released in
// `finally` so the port can always be closed and opened again.

/** Whether this browser offers Web Serial. */
export const serialAvailable = () => 'serial' in navigator;

/** Why live capture is unavailable here, for the page to say. */
export function unavailableReason() {
  if (!window.isSecureContext) {
    return 'Live capture needs the page served over https or from 127.0.0.1 / localhost.';
  }
  return 'This browser has no Web Serial (navigator.serial): live capture works in Chrome and Edge on the desktop. You can still drop captures recorded elsewhere.';
}

/**
 * Asks for a port (call from a click), opens it at `baudRate`, and calls
 * `onData(bytes)` for every chunk until the stream ends; then `onEnd(error)`,
 * with `null` when the user closed it. Returns `{ close }`.
 */
export async function openPort({ baudRate, onData, onEnd }) {
  const port = await navigator.serial.requestPort();
  await port.open({ baudRate });
  let reader = null;
  let closing = false;

  const reading = (async () => {
    let failure = null;
    let stream = port.readable;
    while (stream && !closing) {
      reader = stream.getReader();
      let ended = false;
      try {
        for (;;) {
          const { value, done } = await reader.read();
          if (done) {
            ended = true;
            break;
          }
          if (value?.length) onData(value);
        }
      } catch (error) {
        failure = error;
      } finally {
        reader.releaseLock();
        reader = null;
      }
      if (ended || closing) break;
      // After a non-fatal error (framing, overrun) the port offers a fresh
      // stream; after a lost device it offers none.
      stream = port.readable !== stream ? port.readable : null;
      if (stream) failure = null;
    }
    try {
      await port.close();
    } catch {
      // Already closed or gone.
    }
    onEnd(closing ? null : failure);
  })();

  return {
    async close() {
      closing = true;
      try {
        await reader?.cancel();
      } catch {
        // The stream already failed.
      }
      await reading;
    },
  };
}
