/** The strings of the weight dial. */
import type { AreaCatalog } from '../types';

export const WEIGHT_STRINGS: AreaCatalog = {
  en: {
    title: 'Weight',
    label: 'Weight change',
    value: '{value} % of BMI',
    valueText: '{value} percent of the body mass index',
    reset: 'Back to 0 %',
    note: 'Soft tissue only: the skeleton and the bones stay. 0 % is the body before the dial was first turned.',
    bmi: 'BMI {from} → {to} kg/m²',
    preparing: 'Preparing the dial for this body…',
    reach: 'For this body the model reaches {min} to {max} % of BMI.',
    failed: 'The weight dial could not change this body: {reason}',
  },
  de: {
    title: 'Gewicht',
    label: 'Gewichtsänderung',
    value: '{value} % des BMI',
    valueText: '{value} Prozent des Body-Mass-Index',
    reset: 'Zurück auf 0 %',
    note: 'Nur das Weichgewebe: Skelett und Knochen bleiben. 0 % ist der Körper, bevor der Regler zuerst bewegt wurde.',
    bmi: 'BMI {from} → {to} kg/m²',
    preparing: 'Der Regler wird für diesen Körper vorbereitet …',
    reach: 'Für diesen Körper erreicht das Modell {min} bis {max} % des BMI.',
    failed: 'Der Gewichtsregler konnte diesen Körper nicht ändern: {reason}',
  },
};
