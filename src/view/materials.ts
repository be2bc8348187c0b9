/** Materials that read as skin and bone under soft studio light: a warm, slightly sheened
 * translucent skin; matte ivory bone; a muted red for the skeleton wrap. */
import * as THREE from 'three';

/** `sheen` false: the same skin as a standard material, without the sheen's second lobe (for
 * software renderers, where it costs about a sixth of the layered view's frame). */
export function skinMaterial(sheen = true): THREE.MeshStandardMaterial {
  if (!sheen) {
    return new THREE.MeshStandardMaterial({ color: new THREE.Color(0xd39a80), roughness: 0.55, metalness: 0,
      transparent: true, opacity: 0.75, depthWrite: false, side: THREE.FrontSide });
  }
  return new THREE.MeshPhysicalMaterial({
    color: new THREE.Color(0xd39a80),
    roughness: 0.55,
    metalness: 0,
    sheen: 0.6,
    sheenRoughness: 0.5,
    sheenColor: new THREE.Color(0xffd2c0),
    transparent: true,
    opacity: 0.75,
    depthWrite: false,
    side: THREE.FrontSide,
  });
}

/** Depth-only pre-pass sharing the skin geometry: only the front-most skin surface is blended,
 * so a translucent body never shows its own back side or inner folds muddled over the bones.
 * Marked transparent so it sorts into three's transparent list, after the translucent wrap. */
export function skinDepthMaterial(): THREE.MeshBasicMaterial {
  return new THREE.MeshBasicMaterial({ colorWrite: false, depthWrite: true, transparent: true });
}

export function boneMaterial(): THREE.MeshStandardMaterial {
  return new THREE.MeshStandardMaterial({ color: new THREE.Color(0xeadfc4), roughness: 0.7, metalness: 0 });
}

export function wrapMaterial(): THREE.MeshStandardMaterial {
  return new THREE.MeshStandardMaterial({
    color: new THREE.Color(0xa34a40), roughness: 0.6, metalness: 0,
    transparent: true, opacity: 0.55, depthWrite: false,
    polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
  });
}

export function tapeMaterial(): THREE.LineBasicMaterial {
  return new THREE.LineBasicMaterial({ color: new THREE.Color(0x1a7cff), depthTest: false, transparent: true });
}
