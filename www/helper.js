// The second worker, on the machine's other core: the analysis worker hands
// it the offline method (the smoother, the longest to run) as bytes, and it
// answers that method's estimate while the analysis worker runs the rest.
// Then it reads its share of the methods' angles against that estimate
// (the job names them), while the analysis worker reads the others.
// It holds no workspace: one job in, an answer and readings out.

import init, { HelperJob } from './pkg/attitude_lab.js';

const ready = init();

// Each job comes with a port of its own, on which its answer goes back.
self.onmessage = async ({ data: { job: bytes }, ports: [reply] }) => {
  let job = null;
  try {
    await ready;
    job = new HelperJob(bytes);
    const answer = job.answer();
    reply.postMessage({ answer }, [answer.buffer]);
    const readings = job.readings();
    reply.postMessage({ readings }, [readings.buffer]);
  } catch (error) {
    reply.postMessage({ error: error instanceof Error ? error.message : String(error) });
  } finally {
    job?.free();
  }
};
