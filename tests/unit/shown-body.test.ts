import { describe, expect, it } from 'vitest';
import type { DecodedBody, DecodedLayers, WarpedBones } from '../../src/model/protocol';
import type { PersonBody } from '../../src/fit/scanSessionProtocol';
import type { BodyView } from '../../src/view/bodyView';
import { BodyStore } from '../../src/ui/bodyStore';
import { ShownBody } from '../../src/ui/shownBody';
import { createSignals } from '../../src/ui/signals';

/** A view that records what it was asked to draw. */
function fakeView(calls: string[]): BodyView {
  return {
    setSkinAndWrap: () => calls.push('skin+wrap'),
    setWrapNormals: () => calls.push('wrap normals'),
    setBones: () => calls.push('bones'),
    setTape: (tape: unknown) => calls.push(tape ? 'tape' : 'no tape'),
    afterNextRender: () => {},
  } as unknown as BodyView;
}

const skin = new Float32Array(9);
const layers = { requestId: 1, skin, skinNormals: skin, wrap: skin, wrapNormals: null, inferenceMs: 5, totalMs: 7, wrapInWorker: true } as unknown as DecodedLayers;
const body = { ...layers, wrapNormals: skin, heightM: 2, volumeM3: 0.08, measurements: { waist_circumference: 0.8 },
  tapes: { waist_circumference: { height: 1, hull: new Float32Array(8) } } } as unknown as DecodedBody;
const bones = { requestId: 1, vertices: skin, normals: skin, inRegionE: new Uint8Array(3), settled: null, collisionFailure: null } as unknown as WarpedBones;

function setUp(modelIdle = true) {
  const calls: string[] = [];
  const heard: string[] = [];
  const signals = createSignals();
  signals.layersDrawn.add(() => heard.push('layers drawn'));
  signals.bodyShown.add(() => heard.push('body shown'));
  signals.readoutsShown.add((r) => heard.push(`readouts ${r.massKg.toFixed(1)} kg`));
  signals.collisionStep.add((s) => heard.push(`collision step ${s.modelView ? 'model' : 'scan'}`));
  const store = new BodyStore({ sex: 'female', code: [0], densityKgPerM3: 1000 });
  let cleared = 0;
  const shown = new ShownBody({ view: fakeView(calls), store, signals, modelIdle: () => modelIdle, modelLoading: () => false,
    clearPassingFailure: () => cleared++ });
  return { shown, calls, heard, signals, cleared: () => cleared };
}

describe('the body shown', () => {
  it('draws a decode\'s layers at once, then only the wrap normals of its readings, and is idle once its bones came', async () => {
    const { shown, calls, heard, cleared } = setUp();
    shown.stale();
    shown.showLayers(layers);
    expect(heard).toEqual(['layers drawn']);
    expect(shown.drawnTimings).toEqual({ inferenceMs: 5, workerMs: 7, wrapInWorker: true });
    shown.showDecoded(body, true);
    expect(calls).toEqual(['skin+wrap', 'wrap normals', 'no tape']);
    expect(heard).toEqual(['layers drawn', 'readouts 80.0 kg', 'body shown']);
    expect(cleared()).toBe(1);
    expect(shown.idle).toBe(false); // its bones are not warped yet
    let idle = false;
    shown.onIdle(() => (idle = true));
    shown.showBones(bones);
    expect(idle).toBe(true);
    expect(shown.idle).toBe(true);
    expect(shown.bones).toBe(bones.vertices);
    expect(heard.at(-1)).toBe('collision step model');
  });

  it('is not idle while the model client has a decode in flight', () => {
    const { shown } = setUp(false);
    shown.stale();
    shown.showLayers(layers);
    shown.showDecoded(body, true);
    shown.showBones(bones);
    expect(shown.bonesAreCurrent).toBe(true);
    expect(shown.idle).toBe(false);
  });

  it('says a scan\'s person was drawn (it came without layers) and takes its bones as current', () => {
    const { shown, calls, heard, signals } = setUp();
    let drawnOnce = 0;
    signals.layersDrawn.once(() => drawnOnce++);
    shown.stale();
    const person = { ...body, skin: new Float32Array(9), bones: skin, boneNormals: skin } as unknown as PersonBody;
    shown.showPerson(person, true);
    expect(calls).toEqual(['skin+wrap', 'no tape', 'bones']);
    expect(heard).toEqual(['readouts 80.0 kg', 'layers drawn', 'body shown', 'collision step scan']);
    expect(drawnOnce).toBe(1);
    expect(shown.boneRegionE).toBeNull();
    expect(shown.idle).toBe(true);
  });

  it('draws the tape of the circumference in focus, and re-measures a density edit without a decode', () => {
    const { shown, calls, heard } = setUp();
    shown.showLayers(layers);
    shown.showDecoded(body, true);
    shown.setActiveTape('waist_circumference');
    expect(calls.at(-1)).toBe('tape');
    shown.setActiveTape(null);
    expect(calls.at(-1)).toBe('no tape');
    shown.stale();
    shown.remeasured();
    expect(heard.filter((h) => h.startsWith('readouts'))).toHaveLength(2);
    expect(shown.bonesAreCurrent).toBe(true);
  });
});
