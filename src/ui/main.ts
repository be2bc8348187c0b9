/** Entry point of the page. The bundle is served next to the page (public/models/). */
import { App } from './app';

new App(new URL('./models/', document.baseURI).href);
