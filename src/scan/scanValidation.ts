/** Checks that a parsed scan can be fitted: the template's vertex count (the fit compares
 * vertex i of the scan with vertex i of the model, so the scan must be registered first) and
 * finite coordinates. */
import { ScanError } from './scanError';

export function validateScanPositions(positions: Float32Array, expectedVertexCount: number): void {
  const count = positions.length / 3;
  if (count !== expectedVertexCount) {
    throw new ScanError('vertex-count',
      `the scan has ${count.toLocaleString('en-US')} vertices, the template has ${expectedVertexCount.toLocaleString('en-US')}: ` +
      'register the scan to the template first (same vertices, same order)');
  }
  for (let i = 0; i < positions.length; i++) {
    const value = positions[i];
    if (Number.isFinite(value)) continue;
    const what = Number.isNaN(value) ? 'NaN (not a number)' : `infinite (${value > 0 ? '+' : '-'}Infinity)`;
    throw new ScanError('non-finite', `vertex ${(Math.floor(i / 3) + 1).toLocaleString('en-US')} has a non-finite coordinate: ` +
      `${'xyz'[i % 3]} is ${what}`);
  }
}
