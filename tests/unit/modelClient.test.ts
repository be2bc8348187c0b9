import { describe, expect, it } from 'vitest';
import { BodyModelClient } from '../../src/model/bodyModelClient';
import type { DecodedLayers, PersonAsk, PersonBody, WarpedBones, WorkerRequest, WorkerResponse } from '../../src/model/protocol';
import { useFakeWorker, type FakeWorker } from './fakeWorker';

/** The worker's two answers to a decode: the layers to draw, then their readings. */
const layers = (requestId: number): WorkerResponse => ({ type: 'decoded', layers: { requestId, wrapNormals: null } as unknown as DecodedLayers });
const measured = (requestId: number): WorkerResponse => ({ type: 'measured', body: {
  requestId, wrapNormals: new Float32Array(3), readings: { measurements: {}, heightM: 1.7, volumeM3: 0.07, tapes: {} } } });
type ModelWorker = FakeWorker<WorkerRequest, WorkerResponse>;
const answer = (worker: ModelWorker, requestId: number): void => {
  worker.reply(layers(requestId));
  worker.reply(measured(requestId));
};
const events = { ready: () => {}, bones: () => {}, error: () => {}, layers: () => {}, wrapShown: () => false };

describe('model client coalescing', () => {
  const lastWorker = useFakeWorker<WorkerRequest, WorkerResponse>();

  it('keeps one decode in flight, sends only the latest waiting code, then asks for the bones', () => {
    const shown: [number, boolean][] = [];
    const client = new BodyModelClient({ ...events, wantsBones: () => true, resolvesCollisions: () => true,
      decoded: (body, latest) => shown.push([body.requestId, latest]),
    }, '/models/');
    const worker = lastWorker();
    client.decode([1]);
    client.decode([2]);
    client.decode([3]);
    const decodes = () => worker.sent.filter((m) => m.type === 'decode') as Extract<WorkerRequest, { type: 'decode' }>[];
    expect(decodes().map((m) => Array.from(m.code))).toEqual([[1]]);
    worker.reply(layers(1));
    expect(decodes().map((m) => Array.from(m.code))).toEqual([[1], [3]]); // sent on the first answer
    worker.reply(measured(1));
    expect(shown).toEqual([[1, false]]); // decode 2 is in flight
    answer(worker, 1); // stale: ignored
    answer(worker, 2);
    expect(shown).toEqual([[1, false], [2, true]]);
    expect(worker.sent[worker.sent.length - 1]).toEqual({ type: 'bones', requestId: 2, resolveCollisions: true });
    expect(client.idle).toBe(true);
  });

  it('drops bones of another body: an older decode, or the model loaded before a switch', () => {
    const bones: number[] = [];
    const client = new BodyModelClient({ ...events, decoded: () => {}, wantsBones: () => true, resolvesCollisions: () => true,
      bones: (b) => bones.push(b.requestId) }, '/models/');
    const worker = lastWorker();
    const bonesOf = (requestId: number): WorkerResponse => ({ type: 'bones', bones: { requestId } as unknown as WarpedBones });
    client.decode([1]);
    answer(worker, 1);
    worker.reply(bonesOf(1));
    expect(bones).toEqual([1]);
    client.load('male'); // the female body's late bones must not reach the male body
    worker.reply(bonesOf(1));
    client.decode([2]);
    answer(worker, 2);
    worker.reply(bonesOf(1));
    worker.reply(bonesOf(2));
    expect(bones).toEqual([1, 2]);
  });

  it('does not ask for the bones while the shown body does not want them (a fitted scan)', () => {
    let wanted = false;
    const client = new BodyModelClient({ ...events, decoded: () => {}, wantsBones: () => wanted, resolvesCollisions: () => false,
    }, '/models/');
    const worker = lastWorker();
    client.decode([1]);
    answer(worker, 1);
    expect(worker.sent.map((m) => m.type)).toEqual(['decode']);
    wanted = true;
    client.decode([2]);
    answer(worker, 2);
    expect(worker.sent.map((m) => m.type)).toEqual(['decode', 'decode', 'bones']);
  });

  it('draws the layers first, then gives the whole body with the late wrap normals; tells the worker whether the wrap is shown', () => {
    const seen: string[] = [];
    let wrapShown = false;
    const client = new BodyModelClient({ ...events, wantsBones: () => false, resolvesCollisions: () => false,
      wrapShown: () => wrapShown,
      layers: (drawn) => seen.push(`layers ${drawn.requestId}`),
      decoded: (body) => seen.push(`body ${body.requestId} ${body.wrapNormals.length} ${body.heightM}`),
    }, '/models/');
    const worker = lastWorker();
    client.decode([1]);
    worker.reply(measured(1)); // readings before their layers: ignored
    expect(seen).toEqual([]);
    answer(worker, 1);
    expect(seen).toEqual(['layers 1', 'body 1 3 1.7']);
    wrapShown = true;
    client.decode([2]);
    expect(worker.sent.map((m) => m.type === 'decode' && m.wrapShown)).toEqual([false, true]);
  });
});

describe('model client with the scan session in its worker', () => {
  const lastWorker = useFakeWorker<WorkerRequest, WorkerResponse>();
  const personOf = (requestId: number): WorkerResponse => ({ type: 'person', requestId, failure: null,
    person: { requestId } as unknown as PersonBody });

  it('opens the session on a port of its own, once', () => {
    const client = new BodyModelClient({ ...events, decoded: () => {}, wantsBones: () => false, resolvesCollisions: () => false }, '/models/');
    const session = client.scanSession();
    expect(client.scanSession()).toBe(session);
    const opened = lastWorker().sent.filter((m) => m.type === 'scanSession');
    expect(opened).toHaveLength(1);
    expect(opened[0].type === 'scanSession' && opened[0].port).toBeInstanceOf(MessagePort);
    client.dispose();
  });

  it('while decodes are edited, a decode asks for the person and its answer goes to the editor, coalesced like layers', () => {
    const decoded: number[] = [];
    const client = new BodyModelClient({ ...events, decoded: (body) => decoded.push(body.requestId), wantsBones: () => false,
      resolvesCollisions: () => false }, '/models/');
    const worker = lastWorker();
    const session = client.scanSession();
    const shown: [number, boolean][] = [];
    const ask: PersonAsk = { steps: { symmetrize: true, smooth: true, stitchHead: true, pushOut: true }, fixedLayer: 'skin', show: 'edited' };
    const asked: number[][] = [];
    session.editDecodes({ ask: (code) => (asked.push(Array.from(code)), ask), shown: (person, latest) => shown.push([person.requestId, latest]) });
    const decodes = () => worker.sent.filter((m) => m.type === 'decode') as Extract<WorkerRequest, { type: 'decode' }>[];
    client.decode([1]);
    client.decode([2]);
    client.decode([3]);
    expect(decodes().map((m) => m.person)).toEqual([ask]);
    worker.reply(personOf(1));
    expect(shown).toEqual([[1, false]]); // decode 3 was sent at once
    expect(decodes().map((m) => Array.from(m.code))).toEqual([[1], [3]]);
    worker.reply(personOf(1)); // stale: ignored
    worker.reply(personOf(2));
    expect(shown).toEqual([[1, false], [2, true]]);
    expect(asked).toEqual([[1], [3]]);
    expect(decoded).toEqual([]); // no decoded body reaches the page while the person is shown
    expect(client.idle).toBe(true);
    session.editDecodes(null);
    client.decode([4]);
    expect(decodes()[2].person).toBeNull();
    client.dispose();
  });
});
