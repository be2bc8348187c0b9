/** The bench's handle on its audit worker (scanAudit.worker.ts), which the test hook starts at
 * its first audit: one worker per page, loaded with the sex asked for (again when it changes). */
import type { Sex } from '../model/bundleTypes';
import type { FixedLayer } from '../postprocess/postprocessLayers';
import type { AuditedBody, PersonEdit, PushOutRace, ScanAuditRequest, ScanAuditResponse } from './scanAuditProtocol';

type Answer = { bodies: AuditedBody[] } | { race: PushOutRace } | { rows: Float32Array };

export class ScanAuditClient {
  private readonly worker = new Worker(new URL('./scanAudit.worker.ts', import.meta.url), { type: 'module', name: 'tailorme-scan-audit' });
  private nextId = 1;
  private sex: Sex | null = null;
  private readonly waiters = new Map<number, { resolve: (answer: Answer) => void; reject: (error: Error) => void }>();

  constructor(private readonly modelsUrl: string) {
    this.worker.onmessage = (event: MessageEvent<ScanAuditResponse>) => this.receive(event.data);
    this.worker.onerror = (event) => this.failAll(new Error(`the audit worker failed: ${event.message}`));
  }

  /** Protrusions after post-processing of model bodies of `codes` (flat K × code size). */
  async codes(sex: Sex, codes: Float32Array, fixedLayer: FixedLayer): Promise<AuditedBody[]> {
    return ((await this.ask(sex, (requestId) => ({ type: 'codes', requestId, codes, fixedLayer }))) as { bodies: AuditedBody[] }).bodies;
  }

  /** Protrusions of a person's post-processed layers. */
  async person(sex: Sex, skin: Float32Array, wrap: Float32Array): Promise<AuditedBody[]> {
    return ((await this.ask(sex, (requestId) => ({ type: 'person', requestId, skin, wrap }))) as { bodies: AuditedBody[] }).bodies;
  }

  /** The push-out of `edit`, timed in both builds. */
  async race(sex: Sex, edit: PersonEdit, repeats: number): Promise<PushOutRace> {
    return ((await this.ask(sex, (requestId) => ({ type: 'race', requestId, edit, repeats }))) as { race: PushOutRace }).race;
  }

  /** g(`code`) of the model of `sex`: skin rows then wrap rows (2 × 3N, meters). */
  async decode(sex: Sex, code: Float32Array): Promise<Float32Array> {
    return ((await this.ask(sex, (requestId) => ({ type: 'decode', requestId, code }))) as { rows: Float32Array }).rows;
  }

  dispose(): void {
    this.worker.terminate();
  }

  private ask(sex: Sex, request: (requestId: number) => ScanAuditRequest): Promise<Answer> {
    if (this.sex !== sex) {
      this.sex = sex;
      this.worker.postMessage({ type: 'load', sex, modelsUrl: this.modelsUrl } satisfies ScanAuditRequest);
    }
    const requestId = this.nextId++;
    return new Promise((resolve, reject) => {
      this.waiters.set(requestId, { resolve, reject });
      this.worker.postMessage(request(requestId));
    });
  }

  private failAll(error: Error): void {
    for (const waiter of this.waiters.values()) waiter.reject(error);
    this.waiters.clear();
    this.sex = null;
  }

  private receive(message: ScanAuditResponse): void {
    if (message.type === 'error' && message.requestId === null) {
      this.failAll(new Error(message.message));
      return;
    }
    const waiter = this.waiters.get(message.requestId!);
    if (!waiter) return;
    this.waiters.delete(message.requestId!);
    if (message.type === 'error') waiter.reject(new Error(message.message));
    else if (message.type === 'bodies') waiter.resolve({ bodies: message.bodies });
    else if (message.type === 'decoded') waiter.resolve({ rows: message.rows });
    else waiter.resolve({ race: message.race });
  }
}
