/** Entry point of the page. The bundle is served next to the page (public/models/). */
import { startApp } from './app';

startApp(new URL('./models/', document.baseURI).href);
