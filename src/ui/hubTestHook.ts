/** window.__tailorme (ui/testHook.ts) read off the hub: waits fail with the error shown
 * rather than hang, and decodes are timed from the store edit to the signal that ends them. */
import type { AppHub } from './hub';
import { resultsTestHook } from './study/resultsTestHook';
import { installTestHook, type ScanTestHook } from './testHook';

export function installHubTestHook(hub: AppHub, scan: ScanTestHook): void {
  const { shown, signals } = hub;
  const waitFor = (ready: () => boolean, wait: (resolve: () => void) => void): Promise<void> => {
    if (hub.failure) return Promise.reject(new Error(hub.failure));
    if (ready()) return Promise.resolve();
    return new Promise((resolve, reject) => {
      wait(resolve);
      hub.onFailure(reject);
    });
  };
  installTestHook({
    whenIdle: () => waitFor(() => shown.idle, (resolve) => shown.onIdle(resolve)),
    whenBonesReady: () => waitFor(() => shown.bonesAreCurrent, (resolve) => shown.onBones(resolve)),
    state: () => hub.store.state,
    readouts: () => shown.readouts,
    skinVertices: () => Array.from(shown.body?.skin ?? []),
    wrapVertices: () => Array.from(shown.body?.wrap ?? []),
    skeletonWrapVertices: () => {
      const wrap = shown.body?.wrap;
      const vertices = hub.loadedModel?.skeletonWrapVertices;
      if (!wrap || !vertices) return [];
      return Array.from(vertices).flatMap((v) => [wrap[3 * v], wrap[3 * v + 1], wrap[3 * v + 2]]);
    },
    boneVertices: () => Array.from(shown.bones ?? []),
    boneRegionE: () => Array.from(shown.boneRegionE ?? []),
    lastCollisionStep: () => {
      const settled = shown.settled;
      if (!settled) return null;
      return { skinVerticesMoved: settled.skinVerticesMoved, skinMaxMoveMm: settled.skinMaxMoveMm, wrapOutside: settled.wrapOutside,
        ms: settled.collisionMs, backend: settled.backend };
    },
    tape: () => {
      const name = shown.activeTape;
      const tape = name && shown.body?.tapes[name];
      return name && tape ? { name, points: tape.hull.length / 2 } : null;
    },
    lastDecodeTimings: () => shown.drawnTimings,
    pauseRendering: (paused) => hub.view.setPaused(paused),
    meanCode: () => hub.loadedModel?.info.mean_code.slice() ?? [],
    timeDecode: (code, until = 'drawn') => new Promise((resolve, reject) => {
      const current = hub.store.state.code;
      if (code.length === current.length && code.every((value, i) => value === current[i])) {
        // The store ignores an edit to the state it holds: no decode would come.
        reject(new Error('timeDecode: that code is the current state already'));
        return;
      }
      const started = performance.now();
      (until === 'drawn' ? signals.layersDrawn : signals.bodyShown).once(() => resolve(performance.now() - started));
      hub.store.setCode(code);
    }),
    weight: async (percent, rebase = false) => {
      if (rebase) hub.weight.rebase();
      const started = performance.now();
      const before = hub.store.state.code;
      let drawnAt: number | null = null;
      const drawn = new Promise<void>((resolve) => signals.layersDrawn.once(() => {
        drawnAt = performance.now();
        resolve();
      }));
      const outcome = await hub.weight.set(percent);
      const changed = outcome.code.length !== before.length || outcome.code.some((value, i) => value !== before[i]);
      if (!changed) return { outcome, drawnMs: 0 };
      await drawn;
      return { outcome, drawnMs: drawnAt! - started };
    },
    info: () => ({ sex: hub.store.state.sex, bytesFetched: hub.loadedModel?.bytesFetched ?? 0,
      threads: hub.loadedModel?.threads ?? 0, threadsNote: hub.loadedModel?.threadsNote ?? '', firstBodyMs: shown.firstBodyMs,
      decodes: shown.decodes, framesRendered: hub.view.framesRendered }),
    scan,
    results: resultsTestHook(hub),
  });
}
