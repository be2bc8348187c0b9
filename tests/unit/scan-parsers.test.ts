import { describe, expect, it } from 'vitest';
import { parseObj, parseObjPositions } from '../../src/scan/objParser';
import { parsePly, parsePlyPositions } from '../../src/scan/plyParser';
import { readScanFile, readScanPositions } from '../../src/scan/scanFile';
import { MAX_SCAN_BYTES, ScanError, type ScanErrorReason } from '../../src/scan/scanError';
import { validateScanPositions } from '../../src/scan/scanValidation';
import { personCloud, toAsciiPly, toBinaryPly, toObj } from './scanFixtures';

const N = 300;
const points = personCloud(N);
const text = (s: string): Uint8Array => new TextEncoder().encode(s);

describe('scan parsers read the same positions from every format', () => {
  it('OBJ with faces, normals and comments', () => {
    expect(parseObjPositions(toObj(points))).toEqual(points);
  });
  it('OBJ with CRLF line ends and vertex colours', () => {
    const obj = toObj(points, false).split('\n').map((l) => (l.startsWith('v ') ? `${l} 0.5 0.5 0.5` : l)).join('\r\n');
    expect(parseObjPositions(obj)).toEqual(points);
  });
  it('ASCII PLY with an extra property and faces', () => {
    expect(parsePlyPositions(text(toAsciiPly(points)))).toEqual(points);
  });
  it.each([true, false])('binary PLY (little endian: %s) with an element before the vertices', (little) => {
    expect(parsePlyPositions(toBinaryPly(points, little))).toEqual(points);
  });
  it('binary PLY with double coordinates', () => {
    expect(parsePlyPositions(toBinaryPly(points, true, 'double'))).toEqual(points);
  });
  it('readScanPositions detects the format by content', () => {
    expect(readScanPositions('a.obj', text(toObj(points))).format).toBe('obj');
    expect(readScanPositions('a.dat', toBinaryPly(points, false)).format).toBe('ply');
  });
});

describe('faces are read for the check against the template', () => {
  it('OBJ: v/vt/vn corners, negative (relative) indices and polygons', () => {
    const faces = parseObj('v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1 2/2/2 3/3/3\nv 1 1 0\nf -1 -2 -3 1\nf 2//5 3//5 4//5\n').faces!;
    expect(Array.from(faces.sizes)).toEqual([3, 4, 3]);
    expect(Array.from(faces.corners)).toEqual([1, 2, 3, 4, 3, 2, 1, 2, 3, 4]);
    expect(faces.base).toBe(1);
    expect(Array.from(faces.lines!)).toEqual([4, 6, 7]);
    expect(parseObj(toObj(points, false)).faces).toBeNull();
  });
  it.each(['ascii', 'little', 'big'] as const)('PLY (%s)', (encoding) => {
    const bytes = encoding === 'ascii' ? text(toAsciiPly(points)) : toBinaryPly(points, encoding === 'little');
    const faces = parsePly(bytes).faces!;
    expect(faces.base).toBe(0);
    expect(faces.count).toBe(N / 3);
    expect(Array.from(faces.corners.subarray(0, 6))).toEqual([0, 1, 2, 3, 4, 5]);
    expect(readScanFile('a.ply', bytes).faces?.count).toBe(N / 3);
  });
  it('OBJ face corner that is no number is refused', () => {
    expect(() => parseObj('v 0 0 0\nf 1 x 2\n')).toThrow(/line 2: face corner "x" is not a vertex number/);
  });
});

/** A PLY whose header lists one vertex less than its data holds. */
const headerShort = (bytes: Uint8Array): Uint8Array => {
  const head = new TextDecoder('latin1').decode(bytes.subarray(0, 400));
  const fixed = head.replace(`element vertex ${N}\n`, `element vertex ${N - 1}\n`);
  const out = bytes.slice();
  out.set(Uint8Array.from(fixed, (c) => c.charCodeAt(0)), 0);
  return out;
};
const plyWithoutFaces = (binary: boolean): Uint8Array => {
  const header = text(`ply\nformat ${binary ? 'binary_little_endian' : 'ascii'} 1.0\nelement vertex ${N}\nproperty float x\nproperty float y\nproperty float z\nend_header\n`);
  if (!binary) return text(new TextDecoder().decode(header) + Array.from({ length: N }, (_, i) => `${points[3 * i]} ${points[3 * i + 1]} ${points[3 * i + 2]}`).join('\n') + '\n');
  const out = new Uint8Array(header.length + points.byteLength);
  out.set(header, 0);
  out.set(new Uint8Array(points.buffer.slice(0)), header.length);
  return out;
};
const utf16 = (s: string, little: boolean, bom: boolean): Uint8Array => {
  const out = new Uint8Array(2 * s.length + (bom ? 2 : 0));
  if (bom) out.set(little ? [0xff, 0xfe] : [0xfe, 0xff], 0);
  for (let i = 0; i < s.length; i++) out[(bom ? 2 : 0) + 2 * i + (little ? 0 : 1)] = s.charCodeAt(i);
  return out;
};

/** Broken inputs: each must be refused with its own reason and a message naming the problem. */
const binaryPly = toBinaryPly(points, true);
const garbage = new Uint8Array(5000).map((_, i) => (i * 7919) % 256);
const broken: { name: string; file: string; bytes: () => Uint8Array; reason: ScanErrorReason; message: RegExp }[] = [
  { name: 'empty file', file: 'a.obj', bytes: () => new Uint8Array(0), reason: 'empty', message: /empty/ },
  { name: 'whitespace only', file: 'a.obj', bytes: () => text('  \n\n  \n'), reason: 'empty', message: /no vertices/ },
  { name: 'OBJ with faces but no vertices', file: 'a.obj', bytes: () => text('f 1 2 3\n'), reason: 'empty', message: /no vertices/ },
  { name: 'binary garbage', file: 'a.obj', bytes: () => garbage, reason: 'binary-garbage', message: /binary/ },
  { name: 'a PNG renamed to .obj', file: 'a.obj', bytes: () => Uint8Array.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0, 0, 0, 13]), reason: 'binary-garbage', message: /binary/ },
  { name: 'OBJ vertex with two coordinates', file: 'a.obj', bytes: () => text('v 1 2 3\nv 1 2\n'), reason: 'malformed', message: /line 2.*three coordinates/ },
  { name: 'OBJ vertex with a word', file: 'a.obj', bytes: () => text('v 1 2 abc\n'), reason: 'malformed', message: /"abc" is not a number/ },
  { name: 'PLY without end_header', file: 'a.ply', bytes: () => text('ply\nformat ascii 1.0\nelement vertex 3\n'), reason: 'truncated', message: /end_header/ },
  { name: 'truncated binary PLY', file: 'a.ply', bytes: () => binaryPly.subarray(0, binaryPly.length - 200), reason: 'truncated', message: /truncated/ },
  { name: 'truncated ASCII PLY', file: 'a.ply', bytes: () => text(toAsciiPly(points).slice(0, 2000)), reason: 'truncated', message: /truncated/ },
  { name: 'PLY with an unknown format', file: 'a.ply', bytes: () => text('ply\nformat binary_middle_endian 1.0\nend_header\n'), reason: 'malformed', message: /binary_middle_endian/ },
  { name: 'PLY vertex without z', file: 'a.ply', bytes: () => text('ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n'), reason: 'malformed', message: /"z"/ },
  { name: 'PLY with an unknown property type', file: 'a.ply', bytes: () => text('ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n'), reason: 'malformed', message: /float128/ },
  { name: '.ply file that is text', file: 'a.ply', bytes: () => text('v 1 2 3\n'), reason: 'unknown-format', message: /PLY header/ },
  { name: 'ASCII PLY whose header lists fewer vertices than its data', file: 'a.ply', bytes: () => headerShort(text(toAsciiPly(points))), reason: 'malformed', message: /the header lists 299 vertices but the file holds more data/ },
  { name: 'binary PLY whose header lists fewer vertices than its data', file: 'a.ply', bytes: () => headerShort(binaryPly), reason: 'malformed', message: /the header lists 299 vertices but the file holds more data/ },
  { name: 'big-endian PLY whose header lists fewer vertices than its data', file: 'a.ply', bytes: () => headerShort(toBinaryPly(points, false)), reason: 'malformed', message: /the header lists 299 vertices but the file holds more data/ },
  { name: 'ASCII PLY without faces, header short', file: 'a.ply', bytes: () => headerShort(plyWithoutFaces(false)), reason: 'malformed', message: /the header lists 299 vertices but the file holds more data/ },
  { name: 'binary PLY without faces, header short', file: 'a.ply', bytes: () => headerShort(plyWithoutFaces(true)), reason: 'malformed', message: /the header lists 299 vertices but the file holds more data/ },
  { name: 'UTF-16 OBJ (little endian, BOM)', file: 'a.obj', bytes: () => utf16(toObj(points), true, true), reason: 'text-encoding', message: /a\.obj is UTF-16 text: save it as UTF-8/ },
  { name: 'UTF-16 OBJ (big endian, BOM)', file: 'a.obj', bytes: () => utf16(toObj(points), false, true), reason: 'text-encoding', message: /UTF-16 text: save it as UTF-8/ },
  { name: 'UTF-16 OBJ without a BOM', file: 'a.obj', bytes: () => utf16(toObj(points), true, false), reason: 'text-encoding', message: /UTF-16 text: save it as UTF-8/ },
  { name: 'UTF-16 PLY', file: 'a.ply', bytes: () => utf16(toAsciiPly(points), true, true), reason: 'text-encoding', message: /UTF-16 text/ },
  { name: 'file over 64 MB', file: 'big.obj', bytes: () => new Uint8Array(MAX_SCAN_BYTES + 1), reason: 'too-large', message: /64 MB/ },
];

describe('broken scan files are refused with a clear reason', () => {
  it.each(broken)('$name', ({ file, bytes, reason, message }) => {
    let caught: unknown = null;
    try {
      readScanPositions(file, bytes());
    } catch (error) {
      caught = error;
    }
    expect(caught).toBeInstanceOf(ScanError);
    expect((caught as ScanError).reason).toBe(reason);
    expect((caught as ScanError).message).toMatch(message);
  });
});

describe('validation', () => {
  it('names the expected vertex count and asks for registration', () => {
    expect(() => validateScanPositions(points, 13348)).toThrow(/300 vertices.*13,348.*register the scan to the template first/);
  });
  it('refuses NaN and infinite coordinates', () => {
    const nan = parseObjPositions('v 0 0 0\nv nan 1 2\n');
    expect(() => validateScanPositions(nan, 2)).toThrow(/vertex 2 has a non-finite coordinate/);
    const inf = parsePlyPositions(text('ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 inf 2\n'));
    expect(() => validateScanPositions(inf, 1)).toThrow(ScanError);
  });
  it.each([['Inf', '+'], ['inf', '+'], ['Infinity', '+'], ['-inf', '-'], ['+INFINITY', '+'], ['1e999', '+']])('"%s" is reported as infinite, not NaN', (token, sign) => {
    const obj = parseObjPositions(`v 0 0 0\nv 1 ${token} 2\n`);
    expect(() => validateScanPositions(obj, 2)).toThrow(new RegExp(`vertex 2 has a non-finite coordinate: y is infinite \\(\\${sign}Infinity\\)`));
    const ply = parsePlyPositions(text(`ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n${token} 0 2\n`));
    expect(() => validateScanPositions(ply, 1)).toThrow(/x is infinite/);
  });
  it('NaN is named as such', () => {
    expect(() => validateScanPositions(parseObjPositions('v 0 NaN 0\n'), 1)).toThrow(/vertex 1 has a non-finite coordinate: y is NaN \(not a number\)/);
  });
  it('accepts a good scan', () => {
    expect(() => validateScanPositions(points, N)).not.toThrow();
  });
});
