/** Where a perspective camera must stand so the body is shown at its true size on a calibrated
 * screen. A camera with vertical field of view θ shows, at distance d, a plane 2 d tan(θ / 2)
 * metres high over the viewport's H CSS px; life size is `pxPerCm × 100` CSS px per metre on
 * the body's plane (the plane through the point the camera looks at), so
 *
 *   d = H / (2 tan(θ / 2) · pxPerCm · 100).
 *
 * When the body would not fit at that scale (a desk screen is shorter than a person), the
 * camera backs off to the largest scale that fits, and the plan says which scale it used.
 * Parts of the body nearer the camera than that plane look a little larger, as in a mirror. */

export const CM_PER_METRE = 100;

/** The share of the viewport's height the body may take: the view frames a body in 1.28 of its
 * heights so the toolbar above and the floor below stay clear. */
export const DEFAULT_BODY_SHARE = 1 / 1.28;

export interface LifeSizeInput {
  /** The screen's calibration: CSS px per physical cm. */
  pxPerCm: number;
  /** The viewport's height in CSS px. */
  viewportHeightPx: number;
  /** The camera's vertical field of view in degrees. */
  fovDeg: number;
  /** The body's stature in metres. */
  bodyHeightM: number;
  /** See DEFAULT_BODY_SHARE. */
  bodyShare?: number;
}

export interface LifeSizePlan {
  /** Camera distance to the body's plane, in metres. */
  distanceM: number;
  /** Shown size over true size: 1 at life size, below 1 when the body did not fit. */
  scale: number;
  /** CSS px per metre on the body's plane at that distance. */
  pxPerMetre: number;
  /** The body's height on screen in CSS px. */
  bodyHeightPx: number;
}

function positive(value: number, what: string): void {
  if (!(Number.isFinite(value) && value > 0)) throw new RangeError(`${what} must be a positive number, got ${value}`);
}

/** The camera distance at which the body's plane shows `pxPerMetre` CSS px per metre. */
export function distanceForScale(pxPerMetre: number, viewportHeightPx: number, fovDeg: number): number {
  return viewportHeightPx / (2 * Math.tan((fovDeg * Math.PI) / 360) * pxPerMetre);
}

/** The camera distance for life size, or for the largest scale at which the body fits. */
export function lifeSizePlan(input: LifeSizeInput): LifeSizePlan {
  const { pxPerCm, viewportHeightPx, fovDeg, bodyHeightM } = input;
  const bodyShare = input.bodyShare ?? DEFAULT_BODY_SHARE;
  positive(pxPerCm, 'the screen calibration (CSS px per cm)');
  positive(viewportHeightPx, 'the viewport height (CSS px)');
  positive(bodyHeightM, 'the body height (m)');
  if (!(fovDeg > 0 && fovDeg < 180)) throw new RangeError(`the field of view must lie between 0 and 180 degrees, got ${fovDeg}`);
  if (!(bodyShare > 0 && bodyShare <= 1)) throw new RangeError(`the body's share of the viewport must lie in (0, 1], got ${bodyShare}`);
  const lifePxPerMetre = pxPerCm * CM_PER_METRE;
  const scale = Math.min(1, (viewportHeightPx * bodyShare) / (bodyHeightM * lifePxPerMetre));
  const pxPerMetre = lifePxPerMetre * scale;
  return {
    distanceM: distanceForScale(pxPerMetre, viewportHeightPx, fovDeg),
    scale,
    pxPerMetre,
    bodyHeightPx: bodyHeightM * pxPerMetre,
  };
}
