/** A cancel posted while a chain of graph runs is under way is seen before the chain ends when
 * the runs go through YieldingFitModel (a message-channel turn before each), and only after it
 * without: awaited runs that resolve as microtasks hold every message off. */
import { describe, expect, it } from 'vitest';
import type { FitModel } from '../../src/fit/fitModel';
import { YieldingFitModel } from '../../src/fit/yieldingFitModel';
import { LatentUnits } from '../../src/fit/latentUnits';

/** A model whose runs resolve at once (as microtasks), counting them. */
function instantModel(): FitModel & { runs: number } {
  const model = {
    runs: 0, vertexCount: 1, codeSize: 1, units: LatentUnits.fromLatents([{ mean: 0, sigma: 1 }]),
    start: async () => ({ code: new Float32Array(1), encoderLoss: Number.NaN }),
    lossAndGradient: async () => {
      model.runs++;
      return { loss: 1, gradient: new Float32Array(1) };
    },
    decode: async () => new Float32Array(6),
  };
  return model;
}

/** Runs `count` gradients, stopping when the cancel message posted at the start has come in;
 * answers how many runs happened before it did. */
async function runsBeforeCancel(model: FitModel, count: number): Promise<number> {
  let cancelled = false;
  const channel = new MessageChannel();
  channel.port1.onmessage = () => {
    cancelled = true;
  };
  channel.port2.postMessage('cancel');
  let runs = 0;
  for (; runs < count && !cancelled; runs++) await model.lossAndGradient(new Float32Array(1), new Float32Array(3), new Float32Array(1));
  channel.port1.close();
  return runs;
}

describe('YieldingFitModel', () => {
  it('lets a cancel in between runs, where the plain model holds it off to the end', async () => {
    expect(await runsBeforeCancel(instantModel(), 200)).toBe(200);
    const inner = instantModel();
    const runs = await runsBeforeCancel(new YieldingFitModel(inner), 200);
    expect(runs).toBeLessThan(5);
    expect(inner.runs).toBe(runs);
  });

  it('passes every run and its answer through', async () => {
    const inner = instantModel();
    const model = new YieldingFitModel(inner);
    expect(model.vertexCount).toBe(1);
    expect(model.codeSize).toBe(1);
    expect((await model.decode(new Float32Array(1))).length).toBe(6);
    expect((await model.start(new Float32Array(3))).code.length).toBe(1);
    expect((await model.lossAndGradient(new Float32Array(1), new Float32Array(3), new Float32Array(1))).loss).toBe(1);
  });
});
