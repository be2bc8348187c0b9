import { describe, expect, it } from 'vitest';
import { Signal } from '../../src/ui/signals';

describe('hub signals', () => {
  it('call lasting listeners in the order added, then the once listeners, each of those only once', () => {
    const heard: string[] = [];
    const signal = new Signal<[number]>();
    signal.add((n) => heard.push(`a${n}`));
    signal.once((n) => heard.push(`once${n}`));
    signal.add((n) => heard.push(`b${n}`));
    signal.dispatch(1);
    signal.dispatch(2);
    expect(heard).toEqual(['a1', 'b1', 'once1', 'a2', 'b2']);
  });

  it('keep a once listener added during a dispatch for the next one', () => {
    const heard: number[] = [];
    const signal = new Signal<[number]>();
    signal.add((n) => {
      if (n === 1) signal.once((m) => heard.push(m));
    });
    signal.dispatch(1);
    expect(heard).toEqual([]);
    signal.dispatch(2);
    expect(heard).toEqual([2]);
  });
});
