/** Undo / redo over state snapshots. Each user edit is a step from `before` to `after`;
 * consecutive edits with the same merge key (the input events of one slider drag) fold into
 * one step, so a drag undoes in one go. */

interface Step<T> {
  before: T;
  after: T;
  mergeKey?: string;
}

export class UndoHistory<T> {
  private done: Step<T>[] = [];
  private undone: Step<T>[] = [];

  constructor(private readonly limit = 200) {}

  record(before: T, after: T, mergeKey?: string): void {
    const last = this.done[this.done.length - 1];
    if (mergeKey !== undefined && last?.mergeKey === mergeKey && this.undone.length === 0) {
      last.after = after;
    } else {
      this.done.push({ before, after, mergeKey });
      if (this.done.length > this.limit) this.done.shift();
    }
    this.undone = [];
  }

  /** Ends merging into the last step (a drag was released). */
  seal(): void {
    const last = this.done[this.done.length - 1];
    if (last) last.mergeKey = undefined;
  }

  undo(): T | undefined {
    const step = this.done.pop();
    if (!step) return undefined;
    this.undone.push(step);
    return step.before;
  }

  redo(): T | undefined {
    const step = this.undone.pop();
    if (!step) return undefined;
    this.done.push(step);
    return step.after;
  }

  get canUndo(): boolean {
    return this.done.length > 0;
  }

  get canRedo(): boolean {
    return this.undone.length > 0;
  }

  clear(): void {
    this.done = [];
    this.undone = [];
  }
}
