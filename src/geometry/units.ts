/** Branded units so meters never meet centimeters by accident (meters inside, cm in the UI). */
export type Meters = number & { readonly __unit: 'm' };
export type Centimeters = number & { readonly __unit: 'cm' };
/** A latent offset from the training mean, in standard deviations. */
export type Sigmas = number & { readonly __unit: 'sigma' };

export const meters = (value: number): Meters => value as Meters;
export const centimeters = (value: number): Centimeters => value as Centimeters;
export const sigmas = (value: number): Sigmas => value as Sigmas;
export const toCentimeters = (value: Meters): Centimeters => (value * 100) as Centimeters;
export const toMeters = (value: Centimeters): Meters => (value / 100) as Meters;
