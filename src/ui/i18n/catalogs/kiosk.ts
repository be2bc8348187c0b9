/** The strings of kiosk mode (idle prompt, next person, offline state). */
import type { AreaCatalog } from '../types';

export const KIOSK_STRINGS: AreaCatalog = {
  en: {},
  de: {},
};
