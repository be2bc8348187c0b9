/** Types of figures-table.mjs for the TypeScript tests that import it. */
export declare const START_MARKER: string;
export declare const END_MARKER: string;
export declare function figuresTable(root: string): string;
export declare function withFiguresTable(readme: string, table: string): string;
