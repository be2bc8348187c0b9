/** The strings of the study mode (clinician set-up, participant view, results). */
import type { AreaCatalog } from '../types';

export const STUDY_STRINGS: AreaCatalog = {
  en: {},
  de: {},
};
