/** Kiosk mode and the offline store, as the page starts them (src/ui/main.ts): the settings
 * are read before the app mounts (they set the page's language), the rest is mounted around
 * the page once it is there. Other parts register what they keep of a person with `onForget`. */
import { onLanguageChange, setLanguage, t } from '../i18n';
import { element } from '../panels/dom';
import { forgetPerson } from './forget';
import { IdleTimer } from './idleTimer';
import { mountIdlePrompt, mountNextPersonDialog } from './kioskDialogs';
import { kioskInAddress, readKioskFile, type KioskConfig, type KioskReading } from './kioskConfig';
import { fullscreenOnFirstGesture, lockDownPage } from './lockdown';
import { mountOfflineStore } from './offlineStore';
import './kiosk.css';

export { onForget, forgetPerson } from './forget';
export type { KioskConfig, KioskView } from './kioskConfig';

/** Events that count as someone at the screen. */
const ACTIVITY_EVENTS = ['pointerdown', 'pointermove', 'keydown', 'wheel', 'touchstart'] as const;

let active: KioskConfig | null = null;

/** The kiosk's settings while kiosk mode is on (a study reads `protocol` from it), else null;
 * known from before the app mounts. */
export function kioskSettings(): KioskConfig | null {
  return active;
}

/** Reads kiosk.json beside the page (absent: kiosk mode off) and the address's `?kiosk`, and
 * sets the page's language the kiosk asks for. */
export async function loadKiosk(search: string, baseUri: string): Promise<KioskReading> {
  let text: string | null = null;
  try {
    const response = await fetch(new URL('./kiosk.json', baseUri), { cache: 'no-cache' });
    if (response.ok) text = await response.text();
  } catch {
    // No file to read (offline before the first visit stored it): kiosk mode as the address says.
  }
  const reading = readKioskFile(text);
  if (kioskInAddress(search)) reading.config = { ...reading.config, enabled: true };
  active = reading.config.enabled ? reading.config : null;
  if (active?.language) setLanguage(active.language);
  return reading;
}

/** Mounts the offline line and, when kiosk mode is on, everything of kiosk mode. */
export function mountKiosk(reading: KioskReading): void {
  const topbar = document.querySelector<HTMLElement>('.topbar') ?? document.body;
  const offlineLine = element('p', { className: 'offline-status', role: 'status', hidden: true });
  topbar.append(offlineLine);
  mountOfflineStore(offlineLine);
  if (reading.problems.length > 0) showProblems(topbar, reading);
  const config = reading.config;
  if (!config.enabled) return;
  const root = document.documentElement;
  root.classList.add('kiosk');
  root.dataset.kioskViews = config.views.join(' ');
  lockDownPage();
  fullscreenOnFirstGesture();

  const forget = (): void => {
    timer.stop();
    prompt.forgetting();
    void forgetPerson();
  };
  const timer = new IdleTimer(config.idleTimeoutS * 1000, config.idlePromptS * 1000, {
    prompt: (seconds) => prompt.show(seconds),
    resume: () => prompt.hide(),
    forget,
  });
  const prompt = mountIdlePrompt(document.body, () => timer.activity());
  const confirm = mountNextPersonDialog(document.body);
  const next = element('button', { type: 'button', id: 'next-person', className: 'kiosk-next', textContent: t('kiosk.nextPerson') });
  onLanguageChange(() => {
    next.textContent = t('kiosk.nextPerson');
  });
  next.addEventListener('click', () => confirm.ask(forget));
  topbar.append(next);
  for (const type of ACTIVITY_EVENTS) document.addEventListener(type, () => timer.activity(), { capture: true, passive: true });
  timer.start();
}

function showProblems(topbar: HTMLElement, reading: KioskReading): void {
  const box = element('div', { className: 'kiosk-problems', role: 'alert' });
  const words = (): void => {
    box.replaceChildren(element('p', { textContent: t('kiosk.configTitle') }),
      element('ul', {}, ...reading.problems.map((p) => element('li', { textContent: t(`kiosk.${p.key}`, p.params) }))));
  };
  words();
  onLanguageChange(words);
  topbar.after(box);
}
