/** The layers of src/, checked by `npx depcruise src --config .dependency-cruiser.cjs` (run by
 * `npm test`). Imports point down only, and no module reaches itself through others.
 *
 *   ui, view            the page: panels, the store, the three.js view (ui may use view)
 *   model, fit, scan    the workers and their clients: the model's runtime and bundle, the scan
 *                       fit and session, scan files; they may use one another (no cycles)
 *   study               body-image studies: protocols, trial logs, psychometric analysis
 *   wasm                the WebAssembly builds of the kernels and the one switch between them
 *                       and their TypeScript oracles (kernelBackend.ts), so it sits above them
 *   geometry            the body's geometry: normals, measurements, the RBF bone warp
 *   postprocess         the post-processing steps of Section 5 and the input checks every
 *                       kernel shares (collisionInput.ts), which the RBF warp uses too
 *   io                  file formats: the bundle's base64 arrays, the mesh exporters
 *   sw                  the service worker, its own bundle: imports no other layer (the page's
 *                       ui/kiosk shares its cache names and messages)
 *
 * Type-only imports count: a cycle of types is a cycle of modules all the same. */
const folder = (names) => `^src/(${names.join('|')})/`;

const below = {
  ui: [],
  view: ['ui'],
  model: ['ui', 'view'],
  fit: ['ui', 'view'],
  scan: ['ui', 'view'],
  study: ['ui', 'view'],
  wasm: ['ui', 'view', 'model', 'fit', 'scan', 'study'],
  geometry: ['ui', 'view', 'model', 'fit', 'scan', 'study', 'wasm'],
  postprocess: ['ui', 'view', 'model', 'fit', 'scan', 'study', 'wasm', 'geometry'],
  io: ['ui', 'view', 'model', 'fit', 'scan', 'study', 'wasm', 'geometry', 'postprocess'],
  // The service worker is a bundle of its own (scripts/vite-service-worker.ts): it stands alone.
  sw: ['ui', 'view', 'model', 'fit', 'scan', 'study', 'wasm', 'geometry', 'postprocess', 'io'],
};

module.exports = {
  forbidden: [
    {
      name: 'no-circular',
      severity: 'error',
      comment: 'A module must not reach itself through its imports.',
      from: { path: '^src/' },
      to: { circular: true },
    },
    ...Object.entries(below).filter(([, above]) => above.length > 0).map(([layer, above]) => ({
      name: `${layer}-imports-nothing-above`,
      severity: 'error',
      comment: `${layer} is below ${above.join(', ')}: it must not import them.`,
      from: { path: folder([layer]) },
      to: { path: folder(above) },
    })),
    {
      name: 'no-unresolvable',
      severity: 'error',
      comment: 'Every import resolves to a file or a package.',
      from: { path: '^src/' },
      // Vite's asset imports (`?url`) resolve in the build, not here.
      to: { couldNotResolve: true, pathNot: '[?]url$' },
    },
  ],
  options: {
    doNotFollow: { path: 'node_modules' },
    tsPreCompilationDeps: true,
    tsConfig: { fileName: 'tsconfig.json' },
    enhancedResolveOptions: { exportsFields: ['exports'], conditionNames: ['import', 'require', 'node', 'default', 'types'] },
    exclude: { path: '^src/wasm/build/' },
  },
};
