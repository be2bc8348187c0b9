/** Typed arrays that grow while a file is read, so a 2M-vertex scan never lives in a JS array
 * of boxed numbers. */

export class GrowableFloat32 {
  private data = new Float32Array(3 * 1024);
  length = 0;

  push3(a: number, b: number, c: number): void {
    if (this.length + 3 > this.data.length) this.grow();
    this.data[this.length++] = a;
    this.data[this.length++] = b;
    this.data[this.length++] = c;
  }

  private grow(): void {
    const next = new Float32Array(this.data.length * 2);
    next.set(this.data);
    this.data = next;
  }

  toArray(): Float32Array {
    return this.data.slice(0, this.length);
  }
}

export class GrowableUint32 {
  private data = new Uint32Array(3 * 1024);
  length = 0;

  push(value: number): void {
    if (this.length === this.data.length) {
      const next = new Uint32Array(this.data.length * 2);
      next.set(this.data);
      this.data = next;
    }
    this.data[this.length++] = value;
  }

  toArray(): Uint32Array {
    return this.data.slice(0, this.length);
  }
}

/** Progress reported at most every `step` of the file, never more than once per fraction
 * step, so the callback costs nothing measurable on a large file. */
export function throttledProgress(report: ((fraction: number) => void) | undefined, total: number, step = 0.02): (done: number) => void {
  if (!report || total <= 0) return () => undefined;
  let next = 0;
  return (done: number): void => {
    const fraction = Math.min(1, done / total);
    if (fraction >= next) {
      report(fraction);
      next = fraction + step;
    }
  };
}
