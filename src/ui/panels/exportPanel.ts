/** Mesh export of what is shown (a layer or all, OBJ / PLY / GLB); the bones are taken once
 * they were warped into the body shown. */
import type { AppHub } from '../hub';
import { exportLayers, type ExportFormat, type ExportLayer } from '../exportActions';
import { part } from './dom';

export function mountExport(hub: AppHub, root: HTMLElement): void {
  const layer = part<HTMLSelectElement>(root, '#export-layer');
  const format = part<HTMLSelectElement>(root, '#export-format');
  part(root, '#export').addEventListener('click', () => void exportShown(hub, layer, format));
}

async function exportShown(hub: AppHub, layer: HTMLSelectElement, format: HTMLSelectElement): Promise<void> {
  const { shown } = hub;
  if (!shown.body || !hub.loadedModel) return;
  if (!shown.bonesAreCurrent) await shown.bonesReady();
  const { body, bones } = shown;
  const model = hub.loadedModel;
  if (!body || !model || !bones) return;
  exportLayers({ skin: body.skin, wrap: body.wrap, bones, faces: model.faces, boneFaces: model.boneFaces },
    layer.value as ExportLayer, format.value as ExportFormat, `tailorme-${hub.store.state.sex}`);
}
