/** Which path a scan file takes in the scan worker, and the raw path's reading and placing.
 *
 * A registered scan (the template's vertex count, OBJ or PLY) keeps the import it always had
 * (importScan.ts), its refusals included: the template's count out of order is a registered
 * scan gone wrong (a tool that reorders vertices), refused with that reason, not a raw scan.
 * Anything else — STL, glTF, GLB, another vertex count, a file too big to be a registered
 * scan — is read as a raw scan (raw/readRawScan.ts) and placed in the model's frame
 * (raw/placement.ts), for registration. */
import { importScan, type ImportedScan } from './importScan';
import { MAX_SCAN_BYTES, ScanError } from './scanError';
import { detectScanFormat } from './scanFile';
import { detectRawScanKind, readRawScan } from './raw/readRawScan';
import type { RawScan, RawScanFormat, ReadProgress } from './raw/rawScan';
import { placeRawScan, type LengthUnitGuess, type PlacementCorrections, type PlacementDecision, type ScanPlacement } from './raw/placement';

export type PlacementQuestion = 'units' | 'up' | 'facing' | 'mirror' | 'floor' | 'strays';

export const PLACEMENT_QUESTIONS: readonly PlacementQuestion[] = ['units', 'up', 'facing', 'mirror', 'floor', 'strays'];

/** What placement decided, as plain data the page words in its own language. */
export interface PlacementSummary {
  /** Row-major 3×3 rotation, file axes (mirrored first when `mirrored`) to the model's. */
  rotation: number[];
  /** File units to metres. */
  scale: number;
  mirrored: boolean;
  /** Metres, added last. */
  translation: number[];
  unit: LengthUnitGuess;
  /** The file's up and front directions ("+Y", or components). */
  up: string;
  facing: string;
  /** Whether units, up and facing were each decided with confidence (or set by hand); a
   * mirror image cannot be told from a body's shape, so the mirror does not count. */
  confident: boolean;
  heightM: number;
  /** Points in the file, and kept (floor and stray pieces removed). */
  filePoints: number;
  keptPoints: number;
  /** Triangles kept; 0 for a point cloud. */
  triangles: number;
  decisions: Record<PlacementQuestion, { choice: string; confidence: number; confident: boolean }>;
  /** The corrections this placement was made with. */
  corrections: PlacementCorrections;
  sourceFormat: RawScanFormat;
  /** The reader's notes (polygons split, parts skipped), in English. */
  readerNotes: string[];
}

export interface PlacedRawScan {
  summary: PlacementSummary;
  /** Kept points in the model's frame, metres (3 per point). */
  points: Float32Array;
  faces: Uint32Array | null;
}

export type ScanFileRoute =
  | { kind: 'registered'; scan: ImportedScan }
  | { kind: 'raw'; raw: RawScan };

/** Formats that never hold a registered scan: their readers exist for raw scans only. */
const RAW_ONLY = new Set(['stl', 'gltf', 'glb']);
/** The registered import's refusal that means "not of the template's vertices", not "broken". */
const NOT_REGISTERED = new Set(['vertex-count']);

/** Fewer points than placement places (raw/placement.ts refuses under 500): such an OBJ or
 * PLY is no raw body scan, and the registered import's refusal (the template's count) says
 * more about it than "too few points". */
const FEWEST_RAW_POINTS = 500;

/** The registered import when the file is one, else the raw scan read from it; a file that is
 * broken either way is refused with the registered reader's words when it is an OBJ / PLY of
 * registered size, else with the raw reader's. */
export function readScanForRoute(name: string, bytes: Uint8Array, meanSkin: Float32Array, templateFaces: Uint32Array,
  progress?: ReadProgress): ScanFileRoute {
  // UTF-16 text is neither kind of scan: the registered reader says how to save it.
  try {
    detectScanFormat(name, bytes);
  } catch (error) {
    if (error instanceof ScanError && error.reason === 'text-encoding') throw error;
  }
  const kind = bytes.byteLength === 0 ? 'obj' : detectRawScanKind(name, bytes);
  let notRegistered: ScanError | null = null;
  if (!RAW_ONLY.has(kind) && bytes.byteLength <= MAX_SCAN_BYTES) {
    try {
      return { kind: 'registered', scan: importScan(name, bytes, meanSkin, templateFaces) };
    } catch (error) {
      if (!(error instanceof ScanError) || !NOT_REGISTERED.has(error.reason)) throw error;
      notRegistered = error;
    }
  }
  const raw = readRawScan(name, bytes, progress);
  if (notRegistered && raw.positions.length / 3 < FEWEST_RAW_POINTS) throw notRegistered;
  return { kind: 'raw', raw };
}

const summaryOf = (d: PlacementDecision): { choice: string; confidence: number; confident: boolean } =>
  ({ choice: d.choice, confidence: d.confidence, confident: d.confident });

/** Places `raw` with `corrections` and gathers what the page shows of it. */
export function placeRaw(raw: RawScan, corrections: PlacementCorrections = {}): PlacedRawScan {
  const placement: ScanPlacement = placeRawScan({ positions: raw.positions, faces: raw.faces }, corrections);
  const { transform, decisions } = placement;
  const summary: PlacementSummary = {
    rotation: Array.from(transform.rotation), scale: transform.scale, mirrored: transform.mirrored,
    translation: Array.from(transform.translation), unit: decisions.units.choice as LengthUnitGuess,
    up: decisions.up.choice, facing: decisions.facing.choice,
    confident: decisions.units.confident && decisions.up.confident && decisions.facing.confident,
    heightM: placement.heightM, filePoints: raw.positions.length / 3, keptPoints: placement.points.length / 3,
    triangles: placement.faces ? placement.faces.length / 3 : 0,
    decisions: {
      units: summaryOf(decisions.units), up: summaryOf(decisions.up), facing: summaryOf(decisions.facing),
      mirror: summaryOf(decisions.mirror), floor: summaryOf(decisions.floor), strays: summaryOf(decisions.strays),
    },
    corrections: { ...corrections }, sourceFormat: raw.sourceFormat, readerNotes: [...raw.notes],
  };
  return { summary, points: placement.points, faces: placement.faces };
}
