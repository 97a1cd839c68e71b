// The second worker, on the machine's other core: the analysis worker hands
// it the offline method (the smoother, the longest to run) as bytes, and it
// answers that method's estimate while the analysis worker runs the rest.
// It holds no workspace: one job in, one answer out.

import init, { runJob } from './pkg/attitude_lab.js';

const ready = init();

// Each job comes with a port of its own, on which its answer goes back.
self.onmessage = async ({ data: { job }, ports: [reply] }) => {
  try {
    await ready;
    const answer = runJob(job);
    reply.postMessage({ answer }, [answer.buffer]);
  } catch (error) {
    reply.postMessage({ error: error instanceof Error ? error.message : String(error) });
  }
};
