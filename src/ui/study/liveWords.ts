/** Words of the study mode that follow the page's language: each text remembers how it is made
 * and is worded again by `refresh` (on a switch of language, and whenever the clinician's dialog
 * opens: the switch sits behind the modal dialog, so it changes only while the dialog is shut). */
import { onLanguageChange } from '../i18n';

export class LiveWords {
  private readonly texts = new Map<Node, () => string>();
  private readonly attributes = new Map<Element, Map<string, () => string>>();

  constructor() {
    onLanguageChange(() => this.refresh());
  }

  /** A text node worded by `make`. */
  text(make: () => string): Text {
    const node = document.createTextNode(make());
    this.texts.set(node, make);
    return node;
  }

  /** Sets an element's whole text from `make` (null: empties it and forgets it). */
  set(element: HTMLElement, make: (() => string) | null): void {
    if (make) {
      this.texts.set(element, make);
      element.textContent = make();
    } else {
      this.texts.delete(element);
      element.textContent = '';
    }
  }

  attribute(element: Element, name: string, make: () => string): void {
    const known = this.attributes.get(element) ?? new Map<string, () => string>();
    known.set(name, make);
    this.attributes.set(element, known);
    element.setAttribute(name, make());
  }

  /** Words everything again; nodes no longer on the page are let go. */
  refresh(): void {
    for (const [node, make] of this.texts) {
      if (!node.isConnected) this.texts.delete(node);
      else node.textContent = make();
    }
    for (const [element, known] of this.attributes) {
      if (!element.isConnected) this.attributes.delete(element);
      else for (const [name, make] of known) element.setAttribute(name, make());
    }
  }
}
