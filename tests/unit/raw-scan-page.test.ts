/** The page's side of raw scans: which path a file takes in the scan worker (a registered scan
 * keeps its import; another count, an STL or a point cloud is read raw and placed), the
 * placement's summary, and its words with their flags in English and German. */
import { afterEach, describe, expect, it } from 'vitest';
import { placeRaw, readScanForRoute } from '../../src/scan/rawImport';
import { readRawScan } from '../../src/scan/raw/readRawScan';
import { ScanError } from '../../src/scan/scanError';
import { setLanguage } from '../../src/ui/i18n';
import { describeAxis, fileDirection, flagWords, keptWords, placementLines } from '../../src/ui/panels/placementWords';
import { cloudLegendMaxMm } from '../../src/ui/panels/rawScanView';
import { binaryPointCloudPly, binaryStl, exampleMesh, spherePoints, toYUp, triangleCentroids } from '../rawScanMakers';

const body = exampleMesh();
const objBytes = (points: Float32Array, faces: Uint32Array | null): Uint8Array => {
  const lines: string[] = [];
  for (let i = 0; i < points.length; i += 3) lines.push(`v ${points[i]} ${points[i + 1]} ${points[i + 2]}`);
  if (faces) for (let f = 0; f < faces.length; f += 3) lines.push(`f ${faces[f] + 1} ${faces[f + 1] + 1} ${faces[f + 2] + 1}`);
  return new TextEncoder().encode(lines.join('\n'));
};

afterEach(() => setLanguage('en'));

describe('the scan worker\'s route', () => {
  it('keeps a registered scan on its import', () => {
    const route = readScanForRoute('female-a.obj', objBytes(body.positions, body.faces), body.positions, body.faces);
    expect(route.kind).toBe('registered');
  });

  it('reads an STL and a point cloud of another count as raw scans, and refuses the template\'s count out of order as before', () => {
    const stl = readScanForRoute('body.stl', binaryStl(body), body.positions, body.faces);
    expect(stl.kind).toBe('raw');
    const cloud = readScanForRoute('cloud.ply', binaryPointCloudPly(toYUp(triangleCentroids(body), 1000)), body.positions, body.faces);
    expect(cloud.kind).toBe('raw');
    if (cloud.kind === 'raw') expect(cloud.raw.positions.length).toBe(body.faces.length);
    // The template's count, its vertices shuffled: a registered scan gone wrong, refused with that reason.
    const n = body.positions.length / 3;
    const order = Array.from({ length: n }, (_, i) => (i * 7919) % n);
    const shuffled = new Float32Array(3 * n);
    order.forEach((from, to) => shuffled.set(body.positions.subarray(3 * from, 3 * from + 3), 3 * to));
    expect(() => readScanForRoute('shuffled.obj', objBytes(shuffled, null), body.positions, body.faces)).toThrow(/not in the template's order/);
  });

  it('refuses a broken file with the reason, not as a raw scan', () => {
    expect(() => readScanForRoute('empty.obj', new Uint8Array(0), body.positions, body.faces)).toThrow(ScanError);
    const garbage = Uint8Array.from({ length: 4096 }, (_, i) => (i * 131) % 256);
    expect(() => readScanForRoute('noise.bin', garbage, body.positions, body.faces)).toThrow(/binary file of no format/);
    const utf16 = new Uint8Array([0xff, 0xfe, ...[...'v 0 0 0\nv 0 0 1\n'].flatMap((c) => [c.charCodeAt(0), 0])]);
    expect(() => readScanForRoute('wide.obj', utf16, body.positions, body.faces)).toThrow(/UTF-16 text: save it as UTF-8/);
  });
});

describe('the placement summary and its words', () => {
  const cloud = readRawScan('cloud.ply', binaryPointCloudPly(toYUp(triangleCentroids(body), 1000)));

  it('places a Y-up point cloud in mm: units, up and facing in the file\'s axes, confident', () => {
    const { summary, points, faces } = placeRaw(cloud);
    expect(faces).toBeNull();
    expect(points.length / 3).toBe(summary.keptPoints);
    expect(summary).toMatchObject({ unit: 'mm', up: '+Y', facing: '+Z', mirrored: false, confident: true, triangles: 0 });
    expect(summary.scale).toBeCloseTo(0.001, 9);
    expect(summary.heightM).toBeGreaterThan(1.4);
    expect(summary.heightM).toBeLessThan(2);
    expect(describeAxis(fileDirection(summary, 'up'))).toBe('+Y');
    expect(describeAxis(fileDirection(summary, 'front'))).toBe('+Z');
    const lines = placementLines(summary);
    expect(lines.map((l) => l.question)).toEqual(['units', 'up', 'facing', 'mirror', 'floor', 'strays']);
    expect(lines[0].text).toMatch(/^Units: millimetres, 1\d\d cm tall$/);
    expect(lines[1]).toEqual({ question: 'up', text: 'Up: the file\'s +Y axis', flag: null });
    expect(lines[2].text).toBe('Facing: the file\'s +Z axis');
    expect(lines[3].flag).toBeNull();
    expect(keptWords(summary)).toMatch(/ of 26,\d{3} points kept \(point cloud\)$/);
  });

  it('names each correction as set by hand, and the mirror in the file\'s axes', () => {
    const { summary } = placeRaw(cloud, { flipUp: true, unit: 'cm', mirrored: true });
    expect(summary.corrections).toEqual({ flipUp: true, unit: 'cm', mirrored: true });
    expect(summary.up).toBe('−Y');
    const lines = placementLines(summary);
    expect(lines.find((l) => l.question === 'up')).toMatchObject({ text: 'Up: the file\'s −Y axis', flag: 'by-hand' });
    expect(lines.find((l) => l.question === 'units')).toMatchObject({ flag: 'by-hand' });
    expect(lines.find((l) => l.question === 'mirror')).toMatchObject({ text: 'Mirrored back (left and right swapped)', flag: 'by-hand' });
    expect(lines.find((l) => l.question === 'facing')?.flag).not.toBe('by-hand');
    // A mirror flips the file's x: the model's up, read back into the file's axes, is still −Y.
    expect(describeAxis(fileDirection(summary, 'up'))).toBe('−Y');
  });

  it('flags a decision placement was unsure of, and words it in German with decimal commas', () => {
    const { summary } = placeRaw(readRawScan('body.stl', binaryStl(body)));
    const unsure = { ...summary, confident: false, decisions: { ...summary.decisions, facing: { ...summary.decisions.facing, confident: false } } };
    expect(placementLines(unsure).find((l) => l.question === 'facing')?.flag).toBe('unsure');
    expect(flagWords('unsure')).toBe('unsure: check it');
    setLanguage('de');
    expect(flagWords('by-hand')).toBe('von Hand gesetzt');
    expect(placementLines(summary)[1].text).toBe('Oben: die +Z-Achse der Datei');
    expect(describeAxis([0.6, 0.8, 0])).toBe('(0,60 | 0,80 | 0,00)');
    expect(keptWords(summary)).toMatch(/Punkten behalten \(\d{1,2}\.\d{3} Dreiecke\)$/);
  });

  it('refuses a scan of too few points to be a body, with the count', () => {
    expect(() => placeRaw(readRawScan('few.ply', binaryPointCloudPly(spherePoints(100, 0.3))))).toThrow(/100 points, too few/);
  });
});

describe('the scan\'s heatmap legend', () => {
  it('tops out above 98 % of the points, so a few far strays do not wash out the rest', () => {
    const distances = new Float32Array(1000).map((_, i) => (i < 990 ? (i % 9) + 0.5 : 400));
    expect(cloudLegendMaxMm(distances)).toBe(10);
    expect(cloudLegendMaxMm(new Float32Array(0))).toBe(1);
  });
});

describe('a few points in an OBJ', () => {
  it('are refused with the template\'s count, as before raw scans were read', () => {
    const three = new TextEncoder().encode('v 0 0 0\nv 0 0 1.7\nv 0.3 0 1\n');
    expect(() => readScanForRoute('small.obj', three, body.positions, body.faces)).toThrow(/13,348/);
  });
});

describe('a registration\'s refusal in words', () => {
  it('words the figure it rests on in the page\'s language, else keeps the sentence without its stop', async () => {
    const { refusalReason } = await import('../../src/ui/panels/refusalWords');
    const depth = { measure: 'depth-to-height', value: 1.0012, limit: 0.6, unit: 'ratio' } as const;
    expect(refusalReason('The scan is 1.68 m deep.', depth)).toBe('the scan is 1.00 of its height deep; a standing person is at most 0.60 of their height deep');
    expect(refusalReason('x', { measure: 'height', value: 0.9, limit: 1.2, unit: 'm' })).toMatch(/^the scan is only 0.90 m tall/);
    expect(refusalReason('x', { measure: 'height', value: 2.9, limit: 2.5, unit: 'm' })).toMatch(/^the scan stands 2.90 m tall; no person/);
    expect(refusalReason('x', { measure: 'coverage', value: 0.31, limit: 0.5, unit: 'share' })).toBe('the scan covers 31 % of the body; at least 50 % is needed');
    expect(refusalReason('The scan was odd.')).toBe('The scan was odd');
    setLanguage('de');
    expect(refusalReason('x', depth)).toBe('der Scan ist 1,00 seiner Höhe tief; ein stehender Mensch ist höchstens 0,60 seiner Größe tief');
    expect(refusalReason('x', { measure: 'points', value: 12_000, limit: 20_000, unit: 'count' })).toBe('der Scan hat nur 12.000 Punkte; ein Körper braucht mindestens 20.000');
  });
});
