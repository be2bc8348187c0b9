/** The kiosk's inactivity clock: after `idleMs` without activity it asks whether the person is
 * still there and counts down `promptMs` in whole seconds; at zero it forgets the person. Any
 * activity before that starts the clock again. An inactivity timer on the page's own events
 * (rather than the IdleDetector API, which needs a permission and waits at least 60 s). */
export interface IdleHandlers {
  /** The prompt opens, or its countdown moves on: whole seconds left. */
  prompt(secondsLeft: number): void;
  /** Activity while the prompt was open: it closes. */
  resume(): void;
  /** The countdown ran out. */
  forget(): void;
}

export type IdlePhase = 'active' | 'prompting' | 'forgotten';

export class IdleTimer {
  private timer: ReturnType<typeof setTimeout> | null = null;
  private promptEndsAt = 0;
  private current: IdlePhase = 'active';

  constructor(private readonly idleMs: number, private readonly promptMs: number, private readonly handlers: IdleHandlers,
    private readonly now: () => number = () => Date.now()) {}

  get phase(): IdlePhase {
    return this.current;
  }

  /** Starts the clock (or starts it again). */
  start(): void {
    this.current = 'active';
    this.schedule(this.idleMs, () => this.openPrompt());
  }

  /** A touch, click, key or wheel: the clock starts again (the prompt closes). */
  activity(): void {
    if (this.current === 'forgotten') return;
    const wasPrompting = this.current === 'prompting';
    this.start();
    if (wasPrompting) this.handlers.resume();
  }

  /** Stops the clock for good (the person is being forgotten another way). */
  stop(): void {
    this.current = 'forgotten';
    if (this.timer !== null) clearTimeout(this.timer);
    this.timer = null;
  }

  private openPrompt(): void {
    this.current = 'prompting';
    this.promptEndsAt = this.now() + this.promptMs;
    this.tick();
  }

  private tick(): void {
    const leftMs = this.promptEndsAt - this.now();
    if (leftMs <= 0) {
      this.stop();
      this.handlers.forget();
      return;
    }
    const seconds = Math.ceil(leftMs / 1000);
    this.handlers.prompt(seconds);
    // The next whole second, so the number shown changes on time.
    this.schedule(leftMs - (seconds - 1) * 1000, () => this.tick());
  }

  private schedule(ms: number, run: () => void): void {
    if (this.timer !== null) clearTimeout(this.timer);
    this.timer = setTimeout(() => {
      this.timer = null;
      run();
    }, ms);
  }
}
