// Page wiring: load the wasm module, analyse the built-in simulated sample.
import init, { Session } from './pkg/attitude_lab.js';

const status = document.getElementById('status');

async function main() {
  await init();
  const session = new Session();
  const first = session.loadSample(1);
  // The sample is rest, phone, clap, motion: analyse the motion on the rest.
  document.getElementById('summary').textContent = session.summary(first + 3, first);
  status.textContent = `Analysed ${session.captureCount} simulated captures.`;
}

main().catch((error) => {
  status.textContent = `The analysis module failed to load: ${error.message ?? error}`;
  status.classList.add('error');
});
