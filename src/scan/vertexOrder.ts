/** Whether a scan's vertices are in the template's order. The fit compares vertex i of the
 * scan with vertex i of the model, so a scan with the right vertex count in another order
 * (re-indexed by a tool, or registered to another template) must be refused before fitting.
 * The test reads the template's edges on the scan: in the template's order every edge joins
 * two neighbours and is about as long as on the mean body, whatever the person's shape; a
 * vertex out of place makes each of its edges span the body. The rule is rotation invariant
 * and runs on the scan in meters (after the unit guess), before any alignment. */
import { ScanError } from './scanError';

/** An edge is stretched when it is longer than STRETCH × its length on the mean skin plus
 * SLACK_M: a person's shape changes edges by tens of percent, and 1 mm scanner noise swamps only
 * the template's shortest edges (0.2 mm), which the slack absorbs. */
export const STRETCH = 3;
export const SLACK_M = 0.02;
/** Share of stretched edges above which the order is refused. The example scans have at most
 * 0.002 % (two of the 80,076 face edges); 0.5 % of the vertices moved to random places stretch
 * 0.97 % of the edges, 5 % stretch 9.6 %, and a full shuffle 96 %. */
export const MAX_STRETCHED_SHARE = 0.01;

export interface VertexOrderCheck {
  /** Share of the template faces' edges that are stretched on the scan (0–1). */
  stretchedShare: number;
  /** Median of the edges' length on the scan over their length on the mean skin. */
  medianRatio: number;
}

export function measureVertexOrder(scanM: Float32Array, meanSkin: Float32Array, faces: Uint32Array): VertexOrderCheck {
  const ratios = new Float32Array(faces.length);
  let stretched = 0;
  for (let f = 0; f < faces.length; f += 3) {
    for (let k = 0; k < 3; k++) {
      const a = 3 * faces[f + k];
      const b = 3 * faces[f + (k + 1) % 3];
      const scan = Math.hypot(scanM[a] - scanM[b], scanM[a + 1] - scanM[b + 1], scanM[a + 2] - scanM[b + 2]);
      const mean = Math.hypot(meanSkin[a] - meanSkin[b], meanSkin[a + 1] - meanSkin[b + 1], meanSkin[a + 2] - meanSkin[b + 2]);
      if (scan > STRETCH * mean + SLACK_M) stretched++;
      ratios[f + k] = mean > 0 ? scan / mean : scan > 0 ? Infinity : 1;
    }
  }
  ratios.sort();
  return { stretchedShare: faces.length > 0 ? stretched / faces.length : 0, medianRatio: ratios[ratios.length >> 1] ?? 1 };
}

export function checkVertexOrder(scanM: Float32Array, meanSkin: Float32Array, faces: Uint32Array): VertexOrderCheck {
  const check = measureVertexOrder(scanM, meanSkin, faces);
  if (check.stretchedShare > MAX_STRETCHED_SHARE) {
    const percent = check.stretchedShare * 100;
    throw new ScanError('vertex-order',
      `the scan's vertices are not in the template's order (${percent < 10 ? percent.toFixed(1) : percent.toFixed(0)} % of the ` +
      `template's edges join vertices that lie far apart on the scan): register it to the template first`);
  }
  return check;
}
