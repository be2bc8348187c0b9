/** Entry point of the page. The bundle is served next to the page (public/models/); kiosk.json
 * beside it is read first, since a kiosk sets the page's language. */
import { startApp } from './app';
import { loadKiosk, mountKiosk } from './kiosk';

const kiosk = await loadKiosk(location.search, document.baseURI);
startApp(new URL('./models/', document.baseURI).href);
mountKiosk(kiosk);
