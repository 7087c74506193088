// "Open Preview to the Side": the scene's thumbnail from the server's `mgfe/preview` request in
// a webview, refreshed as the document changes (debounced; an outdated render is cancelled, so
// typing never waits for it), with a camera picker and, for animated scenes, a time slider and
// a play button. "Render to File" writes a PNG, or an APNG over the scene's time range.
import * as fs from 'fs';
import * as vscode from 'vscode';
import { LanguageClient, State } from 'vscode-languageclient/node';
import { assembleApng } from './apng';
import { mapSettings } from './settings';

export const PREVIEW_REQUEST = 'mgfe/preview';

export interface PreviewParams {
  textDocument: { uri: string };
  camera?: string;
  time?: number;
  width?: number;
  height?: number;
  tolerance?: number;
}

export interface PreviewResult {
  png: string;
  mime: string;
  cameras: string[];
  camera: string | null;
  timeRange: [number, number] | null;
  version: number;
}

const REFRESH_DELAY_MS = 300;

class Preview {
  readonly panel: vscode.WebviewPanel;
  camera: string | undefined;
  time: number | undefined;
  private pending: vscode.CancellationTokenSource | undefined;
  private timer: NodeJS.Timeout | undefined;

  constructor(
    readonly uri: vscode.Uri,
    private readonly manager: PreviewManager,
  ) {
    const name = uri.path.split('/').pop();
    this.panel = vscode.window.createWebviewPanel('mgfe.preview', `Preview ${name}`,
      { viewColumn: vscode.ViewColumn.Beside, preserveFocus: true }, { enableScripts: true, retainContextWhenHidden: true });
    this.panel.webview.html = html(this.panel.webview);
    this.panel.webview.onDidReceiveMessage((m: { type: string; camera?: string; time?: number }) => {
      if (m.type === 'ready') this.refresh(0);
      if (m.type === 'camera') {
        this.camera = m.camera || undefined;
        this.refresh(0);
      }
      if (m.type === 'time') {
        this.time = m.time;
        this.refresh(0);
      }
    });
  }

  refresh(delay = REFRESH_DELAY_MS): void {
    if (this.timer) clearTimeout(this.timer);
    this.timer = setTimeout(() => void this.render(), delay);
  }

  dispose(): void {
    if (this.timer) clearTimeout(this.timer);
    this.pending?.cancel();
  }

  private async render(): Promise<void> {
    this.pending?.cancel(); // the newer text or camera wins; the server drops the old render
    const cts = new vscode.CancellationTokenSource();
    this.pending = cts;
    const doc = vscode.workspace.textDocuments.find((d) => d.uri.toString() === this.uri.toString());
    const wanted = doc?.version ?? 0;
    try {
      const result = await this.manager.request(this.uri, { camera: this.camera, time: this.time }, cts.token);
      if (cts.token.isCancellationRequested) return;
      void this.panel.webview.postMessage({ type: 'image', ...result });
      // The request may have overtaken the last edit's didChange; render once more if so.
      if (doc && doc.version > result.version && doc.version === wanted) this.refresh();
    } catch (e) {
      if (cts.token.isCancellationRequested) return;
      void this.panel.webview.postMessage({ type: 'error', message: String(e instanceof Error ? e.message : e) });
    } finally {
      if (this.pending === cts) this.pending = undefined;
      cts.dispose();
    }
  }
}

export class PreviewManager implements vscode.Disposable {
  private readonly previews = new Map<string, Preview>();
  private readonly subscriptions: vscode.Disposable[] = [];

  constructor(
    private readonly context: vscode.ExtensionContext,
    private readonly client: () => LanguageClient | undefined,
    private readonly log: vscode.LogOutputChannel,
  ) {
    this.subscriptions.push(vscode.workspace.onDidChangeTextDocument((e) => {
      this.previews.get(e.document.uri.toString())?.refresh();
    }));
    void this.context;
  }

  dispose(): void {
    for (const p of this.previews.values()) p.panel.dispose();
    for (const s of this.subscriptions) s.dispose();
  }

  refreshAll(): void {
    for (const p of this.previews.values()) p.refresh(0);
  }

  private size(): number {
    return vscode.workspace.getConfiguration('mgfe').get<number>('preview.size', 384);
  }

  async request(uri: vscode.Uri, opts: { camera?: string; time?: number; size?: number },
    token?: vscode.CancellationToken): Promise<PreviewResult> {
    const client = this.client();
    if (!client || client.state !== State.Running) throw new Error('the mgfe language server is not running');
    const size = opts.size ?? this.size();
    const params: PreviewParams = {
      textDocument: { uri: uri.toString() },
      width: size,
      height: size,
      tolerance: mapSettings(vscode.workspace.getConfiguration('mgfe', uri)).previewTolerance,
      ...(opts.camera ? { camera: opts.camera } : {}),
      ...(opts.time !== undefined ? { time: opts.time } : {}),
    };
    const result = await client.sendRequest<PreviewResult | null>(PREVIEW_REQUEST, params, token);
    if (!result || typeof result.png !== 'string') throw new Error('the server returned no preview for this scene');
    return result;
  }

  private target(uri?: vscode.Uri): vscode.Uri | undefined {
    const u = uri ?? vscode.window.activeTextEditor?.document.uri;
    if (!u) void vscode.window.showWarningMessage('Open an MGF or MGFE scene first.');
    return u;
  }

  open(uri?: vscode.Uri): void {
    const u = this.target(uri);
    if (!u) return;
    const key = u.toString();
    const existing = this.previews.get(key);
    if (existing) {
      existing.panel.reveal(vscode.ViewColumn.Beside, true);
      return;
    }
    const p = new Preview(u, this);
    this.previews.set(key, p);
    p.panel.onDidDispose(() => {
      p.dispose();
      this.previews.delete(key);
    });
  }

  async renderToFile(uri?: vscode.Uri): Promise<void> {
    const u = this.target(uri);
    if (!u) return;
    const open = this.previews.get(u.toString());
    const camera = open?.camera;
    let first: PreviewResult;
    try {
      first = await this.request(u, { camera, time: open?.time, size: 1024 });
    } catch (e) {
      void vscode.window.showErrorMessage(`Render to File: ${e instanceof Error ? e.message : e}`);
      return;
    }
    const animated = first.timeRange !== null && first.timeRange[1] > first.timeRange[0];
    const base = u.with({ path: u.path.replace(/\.[^./]*$/, '') + (animated ? '.apng' : '.png') });
    const dest = await vscode.window.showSaveDialog({
      defaultUri: base,
      filters: animated ? { 'Animated PNG': ['apng', 'png'], PNG: ['png'] } : { PNG: ['png'] },
    });
    if (!dest) return;
    const still = !animated || (dest.path.endsWith('.png') && !base.path.endsWith('.png'));
    if (still) {
      fs.writeFileSync(dest.fsPath, Buffer.from(first.png, 'base64'));
      this.log.info(`rendered ${u.fsPath} to ${dest.fsPath}`);
      return;
    }
    const [t0, t1] = first.timeRange!;
    const frames = 24;
    await vscode.window.withProgress(
      { location: vscode.ProgressLocation.Notification, title: 'Rendering the animation', cancellable: true },
      async (progress, token) => {
        const pngs: Buffer[] = [];
        for (let i = 0; i < frames && !token.isCancellationRequested; i++) {
          const time = t0 + ((t1 - t0) * i) / (frames - 1);
          progress.report({ message: `frame ${i + 1} of ${frames}`, increment: 100 / frames });
          const r = await this.request(u, { camera, time, size: this.size() }, token);
          pngs.push(Buffer.from(r.png, 'base64'));
        }
        if (token.isCancellationRequested) return;
        fs.writeFileSync(dest.fsPath, assembleApng(pngs, (1000 * (t1 - t0)) / (frames - 1) || 100));
        this.log.info(`rendered ${frames} frames of ${u.fsPath} to ${dest.fsPath}`);
      });
  }
}

function html(webview: vscode.Webview): string {
  const nonce = Math.random().toString(36).slice(2);
  return `<!DOCTYPE html><html><head><meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src data: ${webview.cspSource}; style-src 'unsafe-inline'; script-src 'nonce-${nonce}';">
<style>
body { font-family: var(--vscode-font-family); color: var(--vscode-foreground); padding: 8px; }
#bar { display: flex; gap: 8px; align-items: center; margin-bottom: 8px; flex-wrap: wrap; }
#image { max-width: 100%; image-rendering: auto; border: 1px solid var(--vscode-panel-border); }
#error { color: var(--vscode-errorForeground); white-space: pre-wrap; }
.hidden { display: none !important; }
select, button { font: inherit; }
</style></head><body>
<div id="bar">
  <label id="cameraBox" class="hidden">Camera <select id="camera"></select></label>
  <span id="timeBox" class="hidden"><button id="play" title="Play">&#9654;</button>
  <input id="time" type="range" min="0" max="1" step="0.001" value="0"> <span id="timeLabel"></span></span>
</div>
<img id="image" alt="scene preview" class="hidden">
<div id="error"></div>
<script nonce="${nonce}">
const vscode = acquireVsCodeApi();
const $ = (id) => document.getElementById(id);
let range = null, playing = false, waiting = false;
$('camera').addEventListener('change', () => vscode.postMessage({ type: 'camera', camera: $('camera').value }));
$('time').addEventListener('input', () => { showTime(); send(); });
$('play').addEventListener('click', () => { playing = !playing; $('play').innerHTML = playing ? '&#10074;&#10074;' : '&#9654;'; if (playing) step(); });
function showTime() { $('timeLabel').textContent = 't = ' + Number($('time').value).toFixed(2); }
function send() { waiting = true; vscode.postMessage({ type: 'time', time: Number($('time').value) }); }
function step() {
  if (!playing || !range || waiting) return;
  const span = range[1] - range[0], t = Number($('time').value) + span / 48;
  $('time').value = String(t > range[1] ? range[0] : t); showTime(); send();
}
window.addEventListener('message', (e) => {
  const m = e.data;
  if (m.type === 'error') { waiting = false; $('error').textContent = m.message; return; }
  if (m.type !== 'image') return;
  waiting = false;
  $('error').textContent = '';
  const img = $('image');
  img.src = 'data:' + (m.mime || 'image/png') + ';base64,' + m.png;
  img.dataset.version = String(m.version);
  img.classList.remove('hidden');
  const sel = $('camera');
  const names = m.cameras || [];
  if (sel.options.length !== names.length || names.some((n, i) => sel.options[i].value !== n)) {
    sel.innerHTML = '';
    for (const n of names) { const o = document.createElement('option'); o.value = n; o.textContent = n; sel.appendChild(o); }
  }
  if (m.camera) sel.value = m.camera;
  $('cameraBox').classList.toggle('hidden', names.length < 2);
  range = m.timeRange;
  $('timeBox').classList.toggle('hidden', !range || !(range[1] > range[0]));
  if (range && (Number($('time').min) !== range[0] || Number($('time').max) !== range[1])) {
    $('time').min = String(range[0]); $('time').max = String(range[1]);
    $('time').step = String((range[1] - range[0]) / 1000 || 0.001); showTime();
  }
  if (playing) setTimeout(step, 40);
});
vscode.postMessage({ type: 'ready' });
</script></body></html>`;
}
