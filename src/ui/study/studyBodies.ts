/** The bodies a session shows, all through the page's one store, view and weight dial: the
 * participant's own body (kept, and restored at the end), another identity of matched stature
 * and BMI, a body changed by a trial's % BMI, and a still picture of the body on screen (the two
 * bodies of a pair display stand side by side as pictures of the one view). */
import { codeToCentimeters, sampleCode, seededUniform } from '../../model/latentSpace';
import type { View } from '../../study/protocol';
import type { AppHub } from '../hub';
import { showLifeSize } from './calibrationLifeSize';
import type { BodyReadouts } from '../readouts';
import type { WeightControl, WeightOutcome } from './weightControl';

/** Candidates drawn for the other identity; the one whose torso and leg lengths (the code's
 * stature inputs) lie nearest the participant's is taken. */
export const OTHER_CANDIDATES = 24;
/** The other body's BMI is matched to hers within this share, in at most this many dial steps. */
export const BMI_MATCH_TOLERANCE = 0.005;
export const BMI_MATCH_STEPS = 4;
/** Radians a turntable step turns the body. */
export const TURN_STEP_RAD = Math.PI / 8;

/** What was matched for the other identity, for the log. */
export interface OtherIdentityMatch {
  seed: number;
  candidates: number;
  matched: 'stature (nearest torso + leg length of the candidates), then BMI (weight dial)';
  participantStatureCm: number;
  otherStatureCm: number;
  participantBmi: number;
  /** The other body's BMI before and after the dial set it to the participant's. */
  otherBmiDrawn: number;
  otherBmi: number;
  /** The change the dial made, % of the drawn body's BMI (possibly in more than one step). */
  weightPercent: number;
}

interface ViewLook {
  opacity: number;
  bones: boolean;
  wrap: boolean;
}

export class StudyBodies {
  private trueCode: number[] = [];
  private ownReadouts: BodyReadouts | null = null;
  private otherCode: number[] | null = null;
  private identity: 'own' | 'other' | null = null;
  private look: ViewLook | null = null;
  match: OtherIdentityMatch | null = null;
  private pending: Promise<unknown> = Promise.resolve();

  /** `pxPerCm`: the screen's calibration; bodies are then shown at life size (or the largest
   * scale that fits). */
  constructor(private readonly hub: AppHub, private readonly weight: WeightControl, private readonly otherSeed: number,
    private readonly pxPerCm: number | null = null) {}

  /** The participant's BMI as measured on her body at the start (kg/m²). */
  get ownBmi(): number | null {
    return this.ownReadouts?.bmi ?? null;
  }

  /** The body shown now is the participant's: kept, shown opaque without bones, made the dial's 0. */
  async begin(): Promise<void> {
    await this.idle();
    this.trueCode = this.hub.store.state.code.slice();
    this.ownReadouts = this.hub.shown.readouts;
    const toolbar = document.querySelector<HTMLInputElement>('#opacity');
    this.look = {
      opacity: toolbar ? Number(toolbar.value) : 0.75,
      bones: document.querySelector<HTMLInputElement>('#show-bones')?.checked ?? true,
      wrap: document.querySelector<HTMLInputElement>('#show-wrap')?.checked ?? false,
    };
    this.hub.view.setSkinOpacity(1);
    this.hub.view.setLayerVisibility({ bones: false, wrap: false });
    this.weight.rebase();
    this.identity = 'own';
  }

  /** The condition's body at the dial's 0: the participant's own, or the other identity. */
  async useIdentity(identity: 'own' | 'other'): Promise<void> {
    if (identity === this.identity) return;
    if (identity === 'own') {
      await this.showCode(this.trueCode);
    } else {
      this.otherCode ??= await this.matchOther();
      await this.showCode(this.otherCode);
    }
    this.weight.rebase();
    this.identity = identity;
  }

  /** The condition's body changed by `percent` % of its BMI, shown. */
  async show(percent: number): Promise<void> {
    await this.setWeight(percent);
    await this.idle();
  }

  /** A dial move: asked for at once, the page's decodes coalesce them. */
  dial(percent: number): Promise<unknown> {
    return this.setWeight(percent);
  }

  /** The weight dial's answer lands in the store when it comes: the last one asked is kept, so
   * the end of a session waits for it before the own body goes back. */
  private setWeight(percent: number): Promise<WeightOutcome> {
    const asked = this.weight.set(this.clamp(percent));
    this.pending = asked.catch(() => undefined);
    return asked;
  }

  /** The camera for the block's view, at life size on a calibrated screen. */
  setView(view: View): void {
    const stature = this.hub.shown.readouts?.heightCm;
    if (this.pxPerCm !== null && stature !== undefined) showLifeSize(this.hub.view, this.pxPerCm, stature / 100);
    this.hub.view.view(view === 'side' ? 'side' : 'front');
  }

  turn(direction: -1 | 1): void {
    this.hub.view.turn(direction * TURN_STEP_RAD);
  }

  /** The body on screen as a picture, taken with the frame that draws it. */
  snapshot(): Promise<string> {
    return new Promise((resolve) => {
      this.hub.view.afterNextRender(() => resolve(this.hub.view.renderer.domElement.toDataURL('image/png')));
    });
  }

  /** The participant's own body again, as the page showed it before the session. */
  async end(): Promise<void> {
    await this.pending;
    if (this.trueCode.length > 0) await this.showCode(this.trueCode);
    this.weight.rebase();
    this.identity = null;
    if (this.look) {
      this.hub.view.setSkinOpacity(this.look.opacity);
      this.hub.view.setLayerVisibility({ bones: this.look.bones, wrap: this.look.wrap });
    }
    this.hub.view.view('front');
  }

  /** The part of a protocol's dial range the weight dial can show (the dial never offers a body
   * it cannot draw, so the value logged is the body shown). */
  dialRange(range: { min: number; max: number }): { min: number; max: number } {
    return { min: Math.max(range.min, this.weight.range.min), max: Math.min(range.max, this.weight.range.max) };
  }

  private clamp(percent: number): number {
    const { min, max } = this.weight.range;
    return Math.min(max, Math.max(min, percent));
  }

  private async showCode(code: readonly number[]): Promise<void> {
    const current = this.hub.store.state.code;
    if (current.length !== code.length || current.some((value, i) => value !== code[i])) this.hub.store.setCode(code);
    await this.idle();
  }

  /** Another body: drawn from the model's sampler with a seed, the one of nearest stature taken
   * by its code's torso and leg lengths, then set to the participant's BMI by the weight dial. */
  private async matchOther(): Promise<number[]> {
    const own = this.ownReadouts;
    const latents = this.hub.latents();
    if (!own || latents.length === 0) throw new Error('the participant’s body has no readouts yet');
    const torso = latents.find((l) => l.name === 'torso_length');
    const leg = latents.find((l) => l.name === 'leg_length');
    const length = (code: readonly number[]): number =>
      (torso ? codeToCentimeters(torso, code[torso.index]) : 0) + (leg ? codeToCentimeters(leg, code[leg.index]) : 0);
    const uniform = seededUniform(this.otherSeed);
    const target = length(this.trueCode);
    let best: number[] | null = null;
    for (let i = 0; i < OTHER_CANDIDATES; i++) {
      const candidate = sampleCode(latents, this.trueCode, 1, 'all', uniform, this.hub.loadedModel?.sampler ?? null);
      if (!best || Math.abs(length(candidate) - target) < Math.abs(length(best) - target)) best = candidate;
    }
    const drawn = best as number[];
    await this.showCode(drawn);
    const drawnReadouts = this.hub.shown.readouts;
    if (!drawnReadouts) throw new Error('the other body has no readouts');
    // The dial reaches its range from each base: a body far from her BMI takes more than one step.
    let weightPercent = 0;
    let current = drawnReadouts;
    for (let step = 0; step < BMI_MATCH_STEPS && Math.abs(current.bmi / own.bmi - 1) > BMI_MATCH_TOLERANCE; step++) {
      this.weight.rebase();
      const percent = this.clamp((own.bmi / current.bmi - 1) * 100);
      await this.setWeight(percent);
      await this.idle();
      const reached = this.hub.shown.readouts;
      if (!reached) break;
      weightPercent = (reached.bmi / drawnReadouts.bmi - 1) * 100;
      current = reached;
    }
    this.match = {
      seed: this.otherSeed, candidates: OTHER_CANDIDATES,
      matched: 'stature (nearest torso + leg length of the candidates), then BMI (weight dial)',
      participantStatureCm: own.heightCm, otherStatureCm: current.heightCm, participantBmi: own.bmi,
      otherBmiDrawn: drawnReadouts.bmi, otherBmi: current.bmi, weightPercent,
    };
    return this.hub.store.state.code.slice();
  }

  private idle(): Promise<void> {
    const { shown } = this.hub;
    if (shown.idle) return Promise.resolve();
    return new Promise((resolve, reject) => {
      shown.onIdle(resolve);
      this.hub.onFailure(reject);
    });
  }
}
