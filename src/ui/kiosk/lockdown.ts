/** What a kiosk's page must not do in front of a patient: select text, open the context menu,
 * drag images or the canvas out, open a file chooser, take a dropped file, or save anything to
 * the device. The controls for files are hidden by kiosk.css; this stops what is left (labels
 * that open a chooser, the browser's own save and open keys, a download started in code). */

const isTextField = (target: EventTarget | null): boolean =>
  target instanceof HTMLInputElement ? !['checkbox', 'radio', 'range', 'file', 'button'].includes(target.type)
    : target instanceof HTMLTextAreaElement;

/** Keys that would save the page, open a file or print it. */
const blockedKey = (event: KeyboardEvent): boolean =>
  (event.ctrlKey || event.metaKey) && ['s', 'o', 'p'].includes(event.key.toLowerCase());

export function lockDownPage(root: Document = document): void {
  const block = (event: Event): void => event.preventDefault();
  root.addEventListener('contextmenu', block, { capture: true });
  root.addEventListener('dragstart', block, { capture: true });
  root.addEventListener('dragover', block, { capture: true });
  root.addEventListener('drop', (event) => {
    event.preventDefault();
    event.stopPropagation();
  }, { capture: true });
  root.addEventListener('selectstart', (event) => {
    if (!isTextField(event.target)) event.preventDefault();
  }, { capture: true });
  root.addEventListener('click', (event) => {
    const target = event.target;
    if (target instanceof HTMLInputElement && target.type === 'file') event.preventDefault();
    if (target instanceof Element && target.closest('a[download]')) event.preventDefault();
  }, { capture: true });
  root.addEventListener('keydown', (event) => {
    if (blockedKey(event)) event.preventDefault();
  }, { capture: true });
  for (const input of root.querySelectorAll<HTMLInputElement>('input[type=file]')) input.disabled = true;
}

/** Fullscreen on the first touch, click or key (the browser allows it only then), and again
 * after the page left it; a browser that refuses is left as it is. */
export function fullscreenOnFirstGesture(root: Document = document): void {
  const enter = (): void => {
    if (root.fullscreenElement || !root.fullscreenEnabled) return;
    root.documentElement.requestFullscreen({ navigationUI: 'hide' }).catch(() => undefined);
  };
  root.addEventListener('click', enter, { capture: true });
  root.addEventListener('keydown', enter, { capture: true });
}
