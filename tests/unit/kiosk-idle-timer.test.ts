import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { IdleTimer } from '../../src/ui/kiosk/idleTimer';

describe('the kiosk idle timer', () => {
  beforeEach(() => vi.useFakeTimers({ now: 0 }));
  afterEach(() => vi.useRealTimers());

  const make = () => {
    const events: string[] = [];
    const timer = new IdleTimer(120_000, 20_000, {
      prompt: (s) => events.push(`prompt ${s}`),
      resume: () => events.push('resume'),
      forget: () => events.push('forget'),
    });
    return { timer, events };
  };

  it('asks after the idle time, counts down whole seconds, then forgets once', () => {
    const { timer, events } = make();
    timer.start();
    vi.advanceTimersByTime(119_999);
    expect(events).toEqual([]);
    vi.advanceTimersByTime(1);
    expect(events).toEqual(['prompt 20']);
    expect(timer.phase).toBe('prompting');
    vi.advanceTimersByTime(19_000);
    expect(events).toEqual(['prompt 20', ...Array.from({ length: 19 }, (_, i) => `prompt ${19 - i}`)]);
    vi.advanceTimersByTime(999);
    expect(events.at(-1)).toBe('prompt 1');
    vi.advanceTimersByTime(1);
    expect(events.at(-1)).toBe('forget');
    expect(timer.phase).toBe('forgotten');
    vi.advanceTimersByTime(600_000);
    expect(events.filter((e) => e === 'forget')).toHaveLength(1);
  });

  it('activity starts the clock again, and closes the prompt', () => {
    const { timer, events } = make();
    timer.start();
    vi.advanceTimersByTime(100_000);
    timer.activity();
    vi.advanceTimersByTime(100_000);
    expect(events).toEqual([]);
    vi.advanceTimersByTime(20_000);
    expect(events).toEqual(['prompt 20']);
    vi.advanceTimersByTime(5_000);
    timer.activity();
    expect(events.at(-1)).toBe('resume');
    expect(timer.phase).toBe('active');
    vi.advanceTimersByTime(119_000);
    expect(events.filter((e) => e === 'forget')).toHaveLength(0);
    vi.advanceTimersByTime(1_000 + 20_000);
    expect(events.at(-1)).toBe('forget');
  });

  it('a stopped clock ignores activity and never forgets', () => {
    const { timer, events } = make();
    timer.start();
    timer.stop();
    timer.activity();
    vi.advanceTimersByTime(1_000_000);
    expect(events).toEqual([]);
  });
});
