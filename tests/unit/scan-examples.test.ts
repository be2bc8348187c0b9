import { describe, expect, it } from 'vitest';
import { parseExampleList } from '../../src/scan/examples';
import { heatmapColors, legendMaxMm, rampColor } from '../../src/ui/heatmap';

describe('example list', () => {
  it('reads an array or an object with examples, skipping entries without a file', () => {
    expect(parseExampleList({ examples: [{ file: 'female-a.obj', sex: 'female', units: 'm' }, { sex: 'male' }, 'x.ply'] })).toEqual([
      { file: 'female-a.obj', label: 'female-a.obj', sex: 'female', units: 'm' },
      { file: 'x.ply', label: 'x.ply', sex: null, units: null },
    ]);
    expect(parseExampleList([{ path: 'male-b.ply', sex: 'male', unit: 'mm', label: 'B' }])[0]).toEqual({ file: 'male-b.ply', label: 'B', sex: 'male', units: 'mm' });
    expect(parseExampleList(null)).toEqual([]);
  });
});

describe('displacement heatmap', () => {
  it('maps 0 and the maximum to the ramp ends and rounds the legend', () => {
    const colors = heatmapColors(Float32Array.from([0, 10, 20]), 20);
    expect(Array.from(colors.slice(0, 3))).toEqual(rampColor(0).map(Math.fround));
    expect(Array.from(colors.slice(6, 9))).toEqual(rampColor(1).map(Math.fround));
    expect(legendMaxMm(Float32Array.from([0.3, 7.2]))).toBe(10);
    expect(legendMaxMm(new Float32Array(3))).toBe(1);
  });
});
