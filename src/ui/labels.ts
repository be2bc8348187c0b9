/** Human names of the bundle's measurement names (the bundle's names stay the keys). */
export function measurementLabel(name: string): string {
  const words = name.replace(/_circumference$/, ' circumference').replace(/_length$/, ' length').replace(/_/g, ' ');
  return words.charAt(0).toUpperCase() + words.slice(1);
}

/** One decimal, the UI's precision for centimeters. */
export const formatCm = (value: number): string => value.toFixed(1);
