import { describe, expect, it } from 'vitest';
import { standingHeight } from '../../src/geometry/bodyMetrics';
import { ScanError, type ScanErrorReason } from '../../src/scan/scanError';
import { placeRawScan } from '../../src/scan/raw/placement';
import type { RawScan } from '../../src/scan/raw/rawScan';
import { detectRawScanKind, readRawScan } from '../../src/scan/raw/readRawScan';
import { loadBody, makeCase, Y_UP } from './rawScanPlacementCases';
import {
  asciiStl, binaryStl, concat, enc, glb, gltfParts, gltfPlaced, gltfText, SQUARE, SQUARE_OBJ, SQUARE_TRIANGLES,
  squareAsciiPly, squareBinaryPly,
} from './rawScanFiles';

const positionsOf = (scan: RawScan): number[][] =>
  Array.from({ length: scan.positions.length / 3 }, (_, i) => Array.from(scan.positions.subarray(3 * i, 3 * i + 3)));

/** The triangles as sets of corner positions, so welded or renumbered vertices compare. */
function trianglePositions(scan: RawScan): string[] {
  const faces = scan.faces ?? new Uint32Array(0);
  const out: string[] = [];
  for (let f = 0; f < faces.length; f += 3) {
    out.push([0, 1, 2].map((c) => Array.from(scan.positions.subarray(3 * faces[f + c], 3 * faces[f + c] + 3)).join(',')).join(' '));
  }
  return out;
}
const squareTriangles = trianglePositions({ positions: SQUARE, faces: Uint32Array.from(SQUARE_TRIANGLES), sourceFormat: 'obj', notes: [] });

function refusal(read: () => unknown): ScanError {
  try {
    read();
  } catch (error) {
    if (error instanceof ScanError) return error;
    throw error;
  }
  throw new Error('the file was read');
}

describe('raw scan readers: every format and variant', () => {
  it('OBJ: colours ignored, a quad split as a fan, negative and slashed corners, other lines skipped', () => {
    const scan = readRawScan('scan.obj', enc(SQUARE_OBJ));
    expect(scan.sourceFormat).toBe('obj');
    expect(Array.from(scan.positions)).toEqual(Array.from(SQUARE));
    expect(Array.from(scan.faces ?? [])).toEqual(SQUARE_TRIANGLES);
    expect(scan.notes.join(' ')).toMatch(/1 polygons with more than three corners were split/);
  });

  it('OBJ without faces is a point cloud', () => {
    const scan = readRawScan('cloud.obj', enc('v 1 2 3\nv 4 5 6\n'));
    expect(scan.faces).toBeNull();
    expect(scan.notes.join(' ')).toMatch(/point cloud/);
  });

  it('PLY ASCII: properties in any order, extra properties skipped, with and without faces', () => {
    const scan = readRawScan('scan.ply', squareAsciiPly());
    expect(scan.sourceFormat).toBe('ply-ascii');
    expect(Array.from(scan.positions)).toEqual(Array.from(SQUARE));
    expect(Array.from(scan.faces ?? [])).toEqual(SQUARE_TRIANGLES);
    const cloud = readRawScan('cloud.ply', squareAsciiPly(false));
    expect(cloud.faces).toBeNull();
    expect(Array.from(cloud.positions)).toEqual(Array.from(SQUARE));
  });

  it.each([true, false])('PLY binary (little endian %s): doubles, uint32 lists, elements before and after', (little) => {
    const scan = readRawScan('scan.ply', squareBinaryPly(little));
    expect(scan.sourceFormat).toBe(little ? 'ply-binary-little-endian' : 'ply-binary-big-endian');
    expect(Array.from(scan.positions)).toEqual(Array.from(SQUARE));
    expect(Array.from(scan.faces ?? [])).toEqual(SQUARE_TRIANGLES);
    expect(readRawScan('cloud.ply', squareBinaryPly(little, { withFaces: false })).faces).toBeNull();
  });

  it('STL binary (even with a header starting "solid") and ASCII: corners welded into shared vertices', () => {
    for (const [bytes, format] of [
      [binaryStl(SQUARE, SQUARE_TRIANGLES), 'stl-binary'],
      [binaryStl(SQUARE, SQUARE_TRIANGLES, 'solid but binary'), 'stl-binary'],
      [enc(asciiStl(SQUARE, SQUARE_TRIANGLES)), 'stl-ascii'],
    ] as const) {
      const scan = readRawScan('scan.stl', bytes);
      expect(scan.sourceFormat).toBe(format);
      expect(scan.positions.length / 3).toBe(5);
      expect(trianglePositions(scan)).toEqual(squareTriangles);
    }
  });

  it('glTF with an embedded buffer and GLB: node transforms applied down the tree, indices kept', () => {
    const parts = gltfParts(SQUARE, SQUARE_TRIANGLES);
    for (const [name, bytes, format] of [['scan.gltf', enc(gltfText(parts)), 'gltf'], ['scan.glb', glb(parts), 'glb']] as const) {
      const scan = readRawScan(name, bytes);
      expect(scan.sourceFormat).toBe(format);
      positionsOf(scan).forEach((p, v) => {
        const expected = gltfPlaced(SQUARE[3 * v], SQUARE[3 * v + 1], SQUARE[3 * v + 2]);
        p.forEach((value, k) => expect(value).toBeCloseTo(expected[k], 5));
      });
      expect(Array.from(scan.faces ?? [])).toEqual(SQUARE_TRIANGLES);
    }
  });

  it('glTF: a primitive listing Draco beside plain data is read from the plain data, with a note', () => {
    const parts = gltfParts(SQUARE, SQUARE_TRIANGLES);
    parts.json.extensionsUsed = ['KHR_draco_mesh_compression'];
    const meshes = parts.json.meshes as { primitives: Record<string, unknown>[] }[];
    meshes[0].primitives[0].extensions = { KHR_draco_mesh_compression: { bufferView: 0, attributes: { POSITION: 0 } } };
    const scan = readRawScan('scan.glb', glb(parts));
    expect(Array.from(scan.faces ?? [])).toEqual(SQUARE_TRIANGLES);
    expect(scan.notes.join(' ')).toMatch(/1 Draco-compressed primitives were read from their uncompressed copy/);
    // Without the plain data (POSITION has no buffer view), it is refused.
    (parts.json.accessors as Record<string, unknown>[])[0].bufferView = undefined;
    expect(refusal(() => readRawScan('scan.glb', glb(parts))).message).toMatch(/Draco mesh compression, which is not supported/);
  });

  it('tells the formats by content, whatever the name', () => {
    expect(detectRawScanKind('a.bin', squareAsciiPly())).toBe('ply');
    expect(detectRawScanKind('a.bin', glb(gltfParts(SQUARE, SQUARE_TRIANGLES)))).toBe('glb');
    expect(detectRawScanKind('a.bin', binaryStl(SQUARE, SQUARE_TRIANGLES))).toBe('stl');
    expect(detectRawScanKind('a.txt', enc(gltfText(gltfParts(SQUARE, SQUARE_TRIANGLES))))).toBe('gltf');
    expect(detectRawScanKind('a.txt', enc(SQUARE_OBJ))).toBe('obj');
  });

  it('reports progress as increasing fractions up to 1', () => {
    const body = loadBody();
    for (const bytes of [binaryStl(body.positions, body.faces), glb(gltfParts(body.positions, body.faces))]) {
      const fractions: number[] = [];
      readRawScan('body', bytes, (f) => fractions.push(f));
      expect(fractions.length).toBeGreaterThan(1);
      expect(fractions.every((f, i) => i === 0 || f >= fractions[i - 1])).toBe(true);
      expect(fractions[fractions.length - 1]).toBe(1);
    }
  });
});

const broken: { name: string; file: string; bytes: () => Uint8Array; reason: ScanErrorReason; message: RegExp }[] = [
  { name: 'an empty file', file: 'scan.stl', bytes: () => new Uint8Array(0), reason: 'empty', message: /is empty/ },
  { name: 'an OBJ without vertices', file: 'scan.obj', bytes: () => enc('# nothing\ng body\n'), reason: 'empty', message: /no vertices/ },
  { name: 'a NaN in an OBJ', file: 'scan.obj', bytes: () => enc('v 0 0 0\nv nan 1 0\nv 1 1 1\n'), reason: 'non-finite', message: /vertex 2 .*NaN/ },
  { name: 'an OBJ face past the last vertex', file: 'scan.obj', bytes: () => enc('v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 9\n'), reason: 'face-index', message: /vertex 9.*3 vertices/ },
  { name: 'an OBJ face of two corners', file: 'scan.obj', bytes: () => enc('v 0 0 0\nv 1 0 0\nf 1 2\n'), reason: 'malformed', message: /three corners/ },
  { name: 'a truncated binary PLY', file: 'scan.ply', bytes: () => squareBinaryPly(true).subarray(0, squareBinaryPly(true).length - 30), reason: 'truncated', message: /ends early.*truncated/ },
  { name: 'a binary PLY listing more vertices than it holds', file: 'scan.ply', bytes: () => squareBinaryPly(false, { vertexCount: 7 }), reason: 'truncated', message: /lists 7 vertex rows/ },
  { name: 'a binary PLY listing fewer vertices than it holds', file: 'scan.ply', bytes: () => squareBinaryPly(true, { vertexCount: 4, withFaces: false }), reason: 'malformed', message: /more than its header lists/ },
  { name: 'an ASCII PLY listing fewer faces than it holds', file: 'scan.ply', bytes: () => enc(new TextDecoder().decode(squareAsciiPly()).replace('element face 2', 'element face 1')), reason: 'malformed', message: /more values than its header lists/ },
  { name: 'a NaN in a binary PLY', file: 'scan.ply', bytes: () => squareBinaryPly(true, { nanAt: 3 }), reason: 'non-finite', message: /vertex 4/ },
  { name: 'a PLY face naming a missing vertex', file: 'scan.ply', bytes: () => enc(new TextDecoder().decode(squareAsciiPly()).replace('3 1 4 2 7', '3 1 40 2 7')), reason: 'face-index', message: /vertex 41/ },
  { name: 'a PLY of more than 2M vertices', file: 'scan.ply', bytes: () => enc('ply\nformat binary_little_endian 1.0\nelement vertex 2000001\nproperty float x\nproperty float y\nproperty float z\nend_header\n'), reason: 'too-large', message: /2,000,001 vertices/ },
  { name: 'a truncated binary STL', file: 'scan.stl', bytes: () => binaryStl(SQUARE, SQUARE_TRIANGLES).subarray(0, 84 + 50 * 2 + 10), reason: 'truncated', message: /lists 3 triangles but holds only 2/ },
  { name: 'a binary STL whose count is too small', file: 'scan.stl', bytes: () => { const b = binaryStl(SQUARE, SQUARE_TRIANGLES); new DataView(b.buffer).setUint32(80, 2, true); return b; }, reason: 'malformed', message: /lists 2 triangles but holds 50 bytes more/ },
  { name: 'a binary STL listing more than 4M triangles', file: 'scan.stl', bytes: () => { const b = new Uint8Array(84 + 50); new DataView(b.buffer).setUint32(80, 4_000_001, true); return b; }, reason: 'too-large', message: /4,000,001 triangles/ },
  { name: 'an ASCII STL cut inside a facet', file: 'scan.stl', bytes: () => enc(asciiStl(SQUARE, SQUARE_TRIANGLES).split('endloop')[0]), reason: 'truncated', message: /ends inside a facet/ },
  { name: 'a binary STL with a NaN', file: 'scan.stl', bytes: () => binaryStl(Float32Array.from([...SQUARE.slice(0, 3), NaN, 0, 0, ...SQUARE.slice(6)]), SQUARE_TRIANGLES), reason: 'non-finite', message: /NaN/ },
  { name: 'a GLB with Draco compression', file: 'scan.glb', bytes: () => { const p = gltfParts(SQUARE, SQUARE_TRIANGLES); p.json.extensionsUsed = ['KHR_draco_mesh_compression']; p.json.extensionsRequired = ['KHR_draco_mesh_compression']; return glb(p); }, reason: 'unknown-format', message: /Draco mesh compression, which is not supported/ },
  { name: 'a glTF with meshopt compression', file: 'scan.gltf', bytes: () => { const p = gltfParts(SQUARE, SQUARE_TRIANGLES); p.json.extensionsUsed = ['EXT_meshopt_compression']; return enc(gltfText(p)); }, reason: 'unknown-format', message: /meshopt/ },
  { name: 'a glTF with an external buffer', file: 'scan.gltf', bytes: () => { const p = gltfParts(SQUARE, SQUARE_TRIANGLES); (p.json.buffers as { uri?: string }[])[0].uri = 'scan.bin'; return enc(JSON.stringify(p.json)); }, reason: 'unknown-format', message: /external file \("scan.bin"\).*GLB/ },
  { name: 'a truncated GLB', file: 'scan.glb', bytes: () => glb(gltfParts(SQUARE, SQUARE_TRIANGLES)).subarray(0, 100), reason: 'truncated', message: /truncated/ },
  { name: 'a glTF cut short', file: 'scan.gltf', bytes: () => enc(gltfText(gltfParts(SQUARE, SQUARE_TRIANGLES)).slice(0, 80)), reason: 'malformed', message: /JSON does not parse/ },
  { name: 'a glTF whose indices name a missing vertex', file: 'scan.gltf', bytes: () => enc(gltfText(gltfParts(SQUARE, [0, 1, 7]))), reason: 'face-index', message: /vertex 7/ },
  { name: 'a glTF 1.0 file', file: 'scan.gltf', bytes: () => { const p = gltfParts(SQUARE, SQUARE_TRIANGLES); p.json.asset = { version: '1.0' }; return enc(gltfText(p)); }, reason: 'unknown-format', message: /only glTF 2.0/ },
  { name: 'a binary file of no known format', file: 'scan.dat', bytes: () => Uint8Array.from([1, 0, 2, 0, 3, 0, 255, 7]), reason: 'binary-garbage', message: /no format read here/ },
];

describe('raw scan readers: broken files', () => {
  it.each(broken)('refuses $name, naming the problem', ({ file, bytes, reason, message }) => {
    const error = refusal(() => readRawScan(file, bytes()));
    expect(error.reason).toBe(reason);
    expect(error.message).toMatch(message);
  });
});

describe('raw scan readers with placement', () => {
  const body = loadBody();
  const raw = makeCase('Y-up mm', body, { axes: Y_UP, unitsPerMeter: 1000, turnDegrees: 60 });
  it.each([
    ['binary STL', (): Uint8Array => binaryStl(raw.positions, body.faces)],
    ['GLB', (): Uint8Array => {
      const parts = gltfParts(raw.positions, body.faces);
      parts.json.nodes = [{ mesh: 0 }];
      return glb(parts);
    }],
    ['binary PLY', (): Uint8Array => concat(enc(['ply', 'format binary_little_endian 1.0', `element vertex ${raw.positions.length / 3}`,
      'property float x', 'property float y', 'property float z', 'end_header', ''].join('\n')), new Uint8Array(raw.positions.buffer.slice(0)))],
  ])('the example body written as %s reads back and stands up in metres', (_, write) => {
    const scan = readRawScan('body', write());
    const placement = placeRawScan(scan);
    expect(placement.decisions.units.choice).toBe('mm');
    expect(Math.abs(placement.heightM - standingHeight(body.positions))).toBeLessThan(0.02);
    // Up is the file's +Y, which the rotation's last row (the model's z) must follow.
    expect(placement.transform.rotation[7]).toBeGreaterThan(Math.cos((10 * Math.PI) / 180));
  });
});
