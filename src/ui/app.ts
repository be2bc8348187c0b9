/** Puts the page together: one hub (the store, the model worker's client, the view, the body
 * shown, the signals) and the panels around it, each owning the part of the page it is given.
 * Panels never hold one another; what one does, the others hear through the hub. */
import { BodyView } from '../view/bodyView';
import { ACTIONS } from './actions';
import { AppHub } from './hub';
import { installHubTestHook } from './hubTestHook';
import { mountExport } from './panels/exportPanel';
import { mountHistory } from './panels/historyPanel';
import { mountLanguageSwitch, startLanguage } from './panels/languageSwitch';
import { mountLinkSync } from './panels/linkSync';
import { mountErrorBanner, mountLoading, mountNotice } from './panels/messages';
import { mountModelControls } from './panels/modelControls';
import { mountModelSwitch } from './panels/modelSwitch';
import { mountRandomBody } from './panels/randomBody';
import { mountReadouts } from './panels/readoutsPanel';
import { mountScanPanel } from './panels/scanPanel';
import { mountStateFiles } from './panels/stateFiles';
import { mountViewToolbar } from './panels/viewToolbar';
import { mountWeightDial } from './panels/weightPanel';
import { installShortcuts } from './shortcuts';
import { mountStudyMode } from './study/studyMode';
import { sexInHash } from './urlState';

const region = <T extends HTMLElement = HTMLElement>(selector: string): T => {
  const element = document.querySelector<T>(selector);
  if (!element) throw new Error(`page element ${selector} is missing`);
  return element;
};

/** Starts the app on the page (web/index.html), its bundle at `modelsUrl`. */
export function startApp(modelsUrl: string): AppHub {
  startLanguage();
  const view = new BodyView(region('#viewport'));
  const hub = new AppHub(modelsUrl, view, sexInHash(location.hash) ?? 'female');
  const controls = region('aside.panel');

  mountModelControls(hub, controls);
  const scan = mountScanPanel(hub, controls);
  mountModelSwitch(hub, region('.sex-switch'));
  mountLanguageSwitch(region('.language-switch'));
  mountHistory(hub, region('.topbar .history'));
  mountWeightDial(hub, region('section.random'));
  mountRandomBody(hub, region('section.random'));
  mountReadouts(hub, region('section.readouts'));
  mountViewToolbar(hub, region('.view-toolbar'));
  mountExport(hub, region('.export-row'));
  mountStateFiles(hub, region('.state-row'));
  mountLinkSync(hub);
  mountNotice(hub, region('#notice'));
  mountErrorBanner(hub, region('#error'));
  mountLoading(hub, region('#loading'));
  installShortcuts(hub, ACTIONS);
  mountStudyMode(hub, hub.weight, { buttonHost: region('.topbar'), viewArea: region('.viewport-area'),
    protocolsUrl: new URL('../protocols/', modelsUrl).href });

  installHubTestHook(hub, scan.testHook());
  hub.start();
  return hub;
}
