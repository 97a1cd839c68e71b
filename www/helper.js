// The second worker, on the machine's other core: the analysis worker hands
// it the offline method (the smoother, the longest to run) as bytes, and it
// answers that method's estimate while the analysis worker runs the rest.
// Then it reads its share of the methods' angles against that estimate
// (the job names them, and the analysis worker sends their estimates,
// which it has run), while the analysis worker reads the others.
// It holds no workspace: one job in, an answer and readings out.

import init, { HelperJob, reserveMemory } from './pkg/attitude_lab.js';

const ready = init();

// A job answered whose share's estimates have not come yet: the one job
// held, until they come or the next job does.
let held = null;

// Each job comes with a port of its own, on which its answer goes back
// and its share's estimates come (null: none, its methods run here).
// Or, before a job, room to make for it (see reserveMemory), in bytes.
self.onmessage = async ({ data: { job: bytes, prepare }, ports: [reply] }) => {
  if (prepare !== undefined) {
    await ready;
    reserveMemory(prepare);
    return;
  }
  held?.free();
  held = null;
  let job = null;
  const failed = (error) => reply.postMessage({ error: error instanceof Error ? error.message : String(error) });
  try {
    await ready;
    job = new HelperJob(bytes);
    const answer = job.answer();
    reply.postMessage({ answer }, [answer.buffer]);
    if (!job.readsShare) {
      const readings = job.readings(undefined);
      reply.postMessage({ readings }, [readings.buffer]);
      return;
    }
    const mine = job;
    held = job;
    job = null;
    // Messages wait on the port until this handler is set.
    reply.onmessage = ({ data: { estimates } }) => {
      if (held !== mine) return;
      held = null;
      try {
        const readings = mine.readings(estimates ?? undefined);
        reply.postMessage({ readings }, [readings.buffer]);
      } catch (error) {
        failed(error);
      } finally {
        mine.free();
      }
    };
  } catch (error) {
    failed(error);
  } finally {
    job?.free();
  }
};
