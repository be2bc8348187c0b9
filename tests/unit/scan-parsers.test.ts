import { describe, expect, it } from 'vitest';
import { parseObjPositions } from '../../src/scan/objParser';
import { parsePlyPositions } from '../../src/scan/plyParser';
import { readScanPositions } from '../../src/scan/scanFile';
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
  it('accepts a good scan', () => {
    expect(() => validateScanPositions(points, N)).not.toThrow();
  });
});
