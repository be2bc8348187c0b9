import { afterEach, describe, expect, it, vi } from 'vitest';

/** The browser's storage and address, as forgetPerson sees them (node has neither). */
function browserGlobals() {
  const calls: string[] = [];
  const store = () => {
    const data = new Map<string, string>([['participant', 'P-017']]);
    return { clear: () => data.clear(), get length() {
      return data.size;
    } };
  };
  const local = store();
  const session = store();
  const cacheNames = ['tailorme-app-1', `tailorme-models-${'a'.repeat(64)}`, 'person-scan'];
  vi.stubGlobal('localStorage', local);
  vi.stubGlobal('sessionStorage', session);
  vi.stubGlobal('caches', { keys: async () => cacheNames.slice(), delete: async (name: string) => {
    cacheNames.splice(cacheNames.indexOf(name), 1);
    return true;
  } });
  vi.stubGlobal('history', { replaceState: (_s: unknown, _t: string, url: string) => calls.push(`replaceState ${url}`) });
  vi.stubGlobal('location', { pathname: '/app/', search: '?kiosk', replace: (url: string) => calls.push(`replace ${url}`) });
  return { calls, local, session, cacheNames };
}

describe('forgetting the person', () => {
  afterEach(() => {
    vi.unstubAllGlobals();
    vi.resetModules();
  });

  it('runs every hook in order, a failing one included, then clears the storage and loads the page afresh without its hash', async () => {
    const globals = browserGlobals();
    const { onForget, forgetPerson } = await import('../../src/ui/kiosk/forget');
    const order: string[] = [];
    onForget(() => {
      order.push('study');
    });
    onForget(async () => {
      order.push('failing');
      throw new Error('the hook failed');
    });
    const off = onForget(() => {
      order.push('unregistered');
    });
    onForget(async () => {
      await Promise.resolve();
      order.push('late');
      // The storage is still there while the hooks run (a hook may read it).
      order.push(`storage ${globals.local.length}`);
    });
    off();
    await forgetPerson();
    expect(order).toEqual(['study', 'failing', 'late', 'storage 1']);
    expect(globals.local.length).toBe(0);
    expect(globals.session.length).toBe(0);
    expect(globals.cacheNames).toEqual(['tailorme-app-1', `tailorme-models-${'a'.repeat(64)}`]);
    expect(globals.calls).toEqual(['replaceState /app/?kiosk', 'replace /app/?kiosk']);
  });

  it('the next person\'s address keeps the query but the last person\'s language', async () => {
    const { nextPersonAddress } = await import('../../src/ui/kiosk/forget');
    expect(nextPersonAddress('/', '?kiosk&lang=de')).toBe('/?kiosk');
    expect(nextPersonAddress('/app/', '?lang=de&threads=2&kiosk')).toBe('/app/?threads=2&kiosk');
    expect(nextPersonAddress('/', '?lang=en')).toBe('/');
    expect(nextPersonAddress('/', '')).toBe('/');
    expect(nextPersonAddress('/', '?language=de')).toBe('/?language=de');
  });

  it('a second call while forgetting does not run the hooks again', async () => {
    browserGlobals();
    const { onForget, forgetPerson } = await import('../../src/ui/kiosk/forget');
    let runs = 0;
    onForget(() => {
      runs++;
    });
    await Promise.all([forgetPerson(), forgetPerson()]);
    expect(runs).toBe(1);
  });
});
