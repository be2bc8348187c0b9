/** The header of a PLY file, shared by the registered-scan parser (plyParser.ts) and the raw
 * scan reader (raw/readPly.ts): its encoding, its elements with their properties (a list's
 * count type checked to be a whole number), where the data starts, and the columns of the
 * vertices' x, y, z and of the faces' corner list. */
import { ScanError } from './scanError';

export type Encoding = 'ascii' | 'binary_little_endian' | 'binary_big_endian';

export interface Property {
  name: string;
  type: string;
  /** Set for `property list <countType> <type> name`, else null. */
  countType: string | null;
}

export interface Element {
  name: string;
  count: number;
  properties: Property[];
}

export interface PlyHeader {
  encoding: Encoding;
  elements: Element[];
  /** Byte offset of the first data byte after `end_header`. */
  dataOffset: number;
}

export const TYPE_BYTES: Record<string, number> = {
  char: 1, uchar: 1, int8: 1, uint8: 1, short: 2, ushort: 2, int16: 2, uint16: 2,
  int: 4, uint: 4, int32: 4, uint32: 4, float: 4, float32: 4, double: 8, float64: 8,
};
export const INTEGER_TYPES = new Set(['char', 'uchar', 'int8', 'uint8', 'short', 'ushort', 'int16', 'uint16', 'int', 'uint', 'int32', 'uint32']);

export function parsePlyHeader(bytes: Uint8Array): PlyHeader {
  const head = new TextDecoder('latin1').decode(bytes.subarray(0, Math.min(bytes.length, 64 * 1024)));
  const marker = head.search(/end_header[ \t]*\r?\n/);
  if (marker < 0) throw new ScanError('truncated', 'PLY header has no end_header line (file truncated or not a PLY)');
  const dataOffset = marker + head.slice(marker).indexOf('\n') + 1;
  const lines = head.slice(0, marker).split(/\r?\n/).map((l) => l.trim()).filter((l) => l.length > 0);
  if (lines[0] !== 'ply') throw new ScanError('unknown-format', 'not a PLY file: the first line must be "ply"');
  let encoding: Encoding | null = null;
  const elements: Element[] = [];
  for (const line of lines.slice(1)) {
    const fields = line.split(/\s+/);
    if (fields[0] === 'format') {
      if (fields[1] !== 'ascii' && fields[1] !== 'binary_little_endian' && fields[1] !== 'binary_big_endian') {
        throw new ScanError('malformed', `PLY format "${fields[1]}" is not ascii, binary_little_endian or binary_big_endian`);
      }
      encoding = fields[1];
    } else if (fields[0] === 'element') {
      const count = Number(fields[2]);
      if (!Number.isInteger(count) || count < 0) throw new ScanError('malformed', `PLY element "${fields[1]}" has a bad count "${fields[2]}"`);
      elements.push({ name: fields[1], count, properties: [] });
    } else if (fields[0] === 'property') {
      const element = elements[elements.length - 1];
      if (!element) throw new ScanError('malformed', 'PLY property before any element');
      const property: Property = fields[1] === 'list'
        ? { countType: fields[2], type: fields[3], name: fields[4] }
        : { countType: null, type: fields[1], name: fields[2] };
      for (const type of [property.type, property.countType]) {
        if (type !== null && !(type in TYPE_BYTES)) throw new ScanError('malformed', `PLY property type "${type}" is unknown`);
      }
      if (property.countType !== null && !INTEGER_TYPES.has(property.countType)) {
        throw new ScanError('malformed', `PLY list "${property.name}" counts its entries as ${property.countType}, not as a whole number`);
      }
      element.properties.push(property);
    }
  }
  if (!encoding) throw new ScanError('malformed', 'PLY header has no format line');
  return { encoding, elements, dataOffset };
}

/** The columns of x, y, z in the vertex element. */
export function vertexColumns(element: Element): [number, number, number] {
  const index = (name: string): number => {
    const i = element.properties.findIndex((p) => p.name === name && p.countType === null);
    if (i < 0) throw new ScanError('malformed', `PLY vertex element has no "${name}" property`);
    return i;
  };
  return [index('x'), index('y'), index('z')];
}

/** The face element's corner list: `vertex_indices` (or `vertex_index`), else its first list. */
export function cornerList(element: Element): number {
  const named = element.properties.findIndex((p) => p.countType !== null && (p.name === 'vertex_indices' || p.name === 'vertex_index'));
  return named >= 0 ? named : element.properties.findIndex((p) => p.countType !== null);
}
