/** The shape of the catalogs. */
export type Language = 'en' | 'de';
export const LANGUAGES: readonly Language[] = ['en', 'de'];

/** One area's strings: English is the reference, every other language has the same keys. */
export type AreaCatalog = Record<Language, Record<string, string>>;
