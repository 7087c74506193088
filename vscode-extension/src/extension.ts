// The MGF / MGFE extension: starts the mgfe language server through vscode-languageclient and
// adds what an editor needs around it (interpreter discovery, a private environment, status,
// commands, the preview).
import * as fs from 'fs';
import * as path from 'path';
import * as vscode from 'vscode';
import {
  DidChangeConfigurationNotification,
  LanguageClient,
  LanguageClientOptions,
  RevealOutputChannelOn,
  ServerOptions,
  State,
  TransportKind,
} from 'vscode-languageclient/node';
import { PreviewManager } from './preview';
import { activeInterpreter, onDidChangeInterpreter } from './python';
import { Resolution, resolveServer, ServerCommand } from './resolve';
import { run } from './run';
import { applyRules } from './rules';
import { Level, mapSettings, RESTART_KEYS } from './settings';
import { bundledWheel, createPrivateEnvironment, findBasePython, venvPython } from './venv';

export const LANGUAGES = ['mgf', 'mgfe'];
const SELECTOR = LANGUAGES.flatMap((language) => [
  { scheme: 'file', language },
  { scheme: 'untitled', language },
]);

const SEVERITY: Record<Level, vscode.DiagnosticSeverity> = {
  error: vscode.DiagnosticSeverity.Error,
  warning: vscode.DiagnosticSeverity.Warning,
  info: vscode.DiagnosticSeverity.Information,
  hint: vscode.DiagnosticSeverity.Hint,
};

let state: Extension | undefined;

class Extension {
  client: LanguageClient | undefined;
  server: ServerCommand | undefined;
  resolution: Resolution | undefined;
  // Message traces (mgfe.trace.server) go to this channel at log level Trace.
  readonly log = vscode.window.createOutputChannel('MGFE', { log: true });
  readonly status = vscode.languages.createLanguageStatusItem('mgfe.server', SELECTOR);
  readonly preview: PreviewManager;
  private starting: Promise<void> | undefined;
  private settingUp = false;

  constructor(readonly context: vscode.ExtensionContext) {
    this.status.name = 'mgfe language server';
    this.preview = new PreviewManager(context, () => this.client, this.log);
    context.subscriptions.push(this.log, this.status, this.preview);
  }

  get privateDir(): string {
    return path.join(this.context.globalStorageUri.fsPath, 'venv');
  }

  config(): vscode.WorkspaceConfiguration {
    return vscode.workspace.getConfiguration('mgfe', vscode.window.activeTextEditor?.document.uri);
  }

  setStatus(text: string, detail: string, severity: vscode.LanguageStatusSeverity, command?: vscode.Command): void {
    this.status.text = text;
    this.status.detail = detail;
    this.status.severity = severity;
    this.status.command = command;
    this.status.busy = false;
  }

  /** Serialised: a restart while a start is under way waits for it. */
  restart(): Promise<void> {
    const next = (this.starting ?? Promise.resolve()).then(async () => {
      await this.stop();
      await this.start();
    });
    this.starting = next.catch(() => undefined);
    return next;
  }

  async stop(): Promise<void> {
    const client = this.client;
    this.client = undefined;
    if (client) {
      try {
        await client.stop(5000);
      } catch (e) {
        this.log.warn(`stopping the server: ${e}`);
      }
    }
  }

  async start(): Promise<void> {
    const cfg = this.config();
    if (!cfg.get<boolean>('server.enable', true)) {
      this.log.info('the server is disabled (mgfe.server.enable is false)');
      this.setStatus('mgfe: off', 'the language server is disabled', vscode.LanguageStatusSeverity.Warning, {
        title: 'Settings',
        command: 'workbench.action.openSettings',
        arguments: ['mgfe.server.enable'],
      });
      return;
    }
    this.status.busy = true;
    this.status.text = 'mgfe: starting';
    const privatePython = venvPython(this.privateDir);
    const resolution = await resolveServer(
      {
        command: cfg.get<string[]>('server.command', []),
        interpreter: cfg.get<string[]>('interpreter', []),
        serverArgs: cfg.get<string[]>('server.args', []),
        pythonExtension: () => activeInterpreter(vscode.window.activeTextEditor?.document.uri),
        privatePython: fs.existsSync(privatePython) ? privatePython : undefined,
      },
      run,
    );
    this.resolution = resolution;
    for (const line of resolution.tried) this.log.info(`server lookup: ${line}`);
    if (resolution.kind === 'broken') {
      this.setStatus('mgfe: error', `mgfe.interpreter cannot run the server: ${resolution.detail}`,
        vscode.LanguageStatusSeverity.Error, { title: 'Show Logs', command: 'mgfe.showLogs' });
      const choice = await vscode.window.showErrorMessage(
        `The interpreter in mgfe.interpreter cannot run the mgfe server (${resolution.detail}). ` +
          'Install mgfe there (pip install mgfe), or clear the setting to use a private environment.',
        'Open Settings', 'Show Logs');
      if (choice === 'Open Settings') void vscode.commands.executeCommand('workbench.action.openSettings', 'mgfe.interpreter');
      if (choice === 'Show Logs') this.log.show();
      return;
    }
    if (resolution.kind === 'none') {
      this.setStatus('mgfe: not set up', 'no Python environment with mgfe was found',
        vscode.LanguageStatusSeverity.Warning, { title: 'Set Up', command: 'mgfe.setUpEnvironment' });
      void this.offerSetUp();
      return;
    }
    await this.launch(resolution.server);
  }

  async launch(server: ServerCommand): Promise<void> {
    this.server = server;
    const cwd = vscode.workspace.workspaceFolders?.[0]?.uri.fsPath;
    const serverOptions: ServerOptions = {
      command: server.command,
      args: server.args,
      transport: TransportKind.stdio,
      options: { cwd, env: { ...process.env, PYTHONUNBUFFERED: '1', PYTHONUTF8: '1' } },
    };
    const mapped = mapSettings(this.config());
    for (const w of mapped.warnings) this.log.warn(w);
    const clientOptions: LanguageClientOptions = {
      documentSelector: SELECTOR,
      outputChannel: this.log,
      traceOutputChannel: this.log,
      revealOutputChannelOn: RevealOutputChannelOn.Never,
      initializationOptions: mapped.settings,
      middleware: {
        workspace: {
          // The server asks for the `mgfe` section: answer in its keys, not VS Code's.
          configuration: async (params, token, next) => {
            const answers = await next(params, token);
            if (!Array.isArray(answers)) return answers;
            return params.items.map((item, i) => item.section === 'mgfe'
              ? mapSettings(vscode.workspace.getConfiguration('mgfe', item.scopeUri ? vscode.Uri.parse(item.scopeUri) : undefined)).settings
              : answers[i]);
          },
        },
        handleDiagnostics: (uri, diagnostics, next) => next(uri, this.filter(uri, diagnostics)),
        provideDiagnostics: async (document, previousResultId, token, next) => {
          const report = await next(document, previousResultId, token);
          if (report && report.kind === 'full') {
            const uri = document instanceof vscode.Uri ? document : document.uri;
            report.items = this.filter(uri, report.items);
          }
          return report;
        },
      },
      synchronize: {
        fileEvents: vscode.workspace.createFileSystemWatcher('**/{*.mgf,*.mgfe,*.MGF,*.MGFE,mgfe.toml,pyproject.toml}'),
      },
    };
    this.log.info(`starting the server (${server.source}): ${server.command} ${server.args.join(' ')}`);
    const client = new LanguageClient('mgfe', 'mgfe language server', serverOptions, clientOptions);
    client.onDidChangeState((e) => {
      if (e.newState === State.Stopped && this.client === client) {
        this.setStatus('mgfe: stopped', 'the server stopped; see the log', vscode.LanguageStatusSeverity.Error,
          { title: 'Restart', command: 'mgfe.restartServer' });
      }
    });
    this.client = client;
    try {
      await client.start();
    } catch (e) {
      this.client = undefined;
      this.log.error(`the server did not start: ${e}`);
      this.setStatus('mgfe: error', `the server did not start: ${e}`, vscode.LanguageStatusSeverity.Error,
        { title: 'Show Logs', command: 'mgfe.showLogs' });
      void vscode.window.showErrorMessage(`The mgfe server did not start: ${e}`, 'Show Logs').then((c) => {
        if (c) this.log.show();
      });
      return;
    }
    const info = client.initializeResult?.serverInfo;
    const where = { command: 'mgfe.server.command', interpreter: 'mgfe.interpreter',
      'python-extension': 'the Python extension\'s environment', 'private-environment': 'the private environment' }[server.source];
    this.setStatus(`mgfe ${info?.version ?? server.version ?? ''}`.trim(), `${info?.name ?? 'server'} from ${where}`,
      vscode.LanguageStatusSeverity.Information, { title: 'Show Logs', command: 'mgfe.showLogs' });
  }

  /** The editor's rule selection and severities (mgfe.lint.*) on the server's diagnostics. */
  filter(uri: vscode.Uri, diagnostics: vscode.Diagnostic[]): vscode.Diagnostic[] {
    const lint = mapSettings(vscode.workspace.getConfiguration('mgfe', uri)).lint;
    if (!lint.select && lint.ignore.length === 0 && Object.keys(lint.severity).length === 0) return diagnostics;
    return applyRules(diagnostics, lint, SEVERITY) as vscode.Diagnostic[];
  }

  async offerSetUp(): Promise<void> {
    const choice = await vscode.window.showInformationMessage(
      'MGF / MGFE: no Python environment with the mgfe language server was found. ' +
        'Set up a private one (this installs mgfe and its dependencies with pip)?',
      'Set Up', 'Open Settings');
    if (choice === 'Set Up') await this.setUp();
    if (choice === 'Open Settings') void vscode.commands.executeCommand('workbench.action.openSettings', 'mgfe.interpreter');
  }

  /** One click: find a Python >= 3.11, create the venv, install the bundled wheel, start. */
  async setUp(): Promise<void> {
    if (this.settingUp) return;
    this.settingUp = true;
    try {
      const wheel = bundledWheel(this.context.extensionPath);
      if (!wheel) {
        void vscode.window.showErrorMessage('This build of the extension has no bundled mgfe wheel; set mgfe.interpreter instead.');
        return;
      }
      const fromExtension = await activeInterpreter();
      const candidates = [...(fromExtension ? [fromExtension] : []),
        ...(process.platform === 'win32' ? [['py', '-3'], ['python']] : [['python3'], ['python']])];
      const base = await findBasePython(run, candidates);
      for (const line of base.tried) this.log.info(`base Python: ${line}`);
      if (!base.found) {
        this.setStatus('mgfe: no Python', 'no Python 3.11 or newer with venv was found', vscode.LanguageStatusSeverity.Error,
          { title: 'Show Logs', command: 'mgfe.showLogs' });
        const c = await vscode.window.showErrorMessage(
          'The mgfe language server needs Python 3.11 or newer (with its venv module), and none was found ' +
            `(tried ${candidates.map((c) => c.join(' ')).join(', ')}). Install Python, then run "MGFE: Set Up a Private Python Environment".`,
          'Download Python', 'Show Logs');
        if (c === 'Download Python') void vscode.env.openExternal(vscode.Uri.parse('https://www.python.org/downloads/'));
        if (c === 'Show Logs') this.log.show();
        return;
      }
      const started = Date.now();
      const python = await vscode.window.withProgress(
        { location: vscode.ProgressLocation.Notification, title: 'MGF / MGFE: setting up the language server' },
        async (progress) => {
          progress.report({ message: `Python ${base.found!.version}: creating the environment` });
          return createPrivateEnvironment(run, {
            base: base.found!.python,
            dir: this.privateDir,
            wheel,
            systemSitePackages: this.config().get<boolean>('privateEnvironment.systemSitePackages', false),
            log: (line) => {
              this.log.info(`setup: ${line}`);
              if (/^(Collecting|Installing|Successfully)/.test(line)) progress.report({ message: line.slice(0, 80) });
            },
          });
        });
      this.log.info(`private environment ready in ${((Date.now() - started) / 1000).toFixed(1)} s: ${python}`);
      await this.restart();
    } catch (e) {
      this.log.error(`setting up the private environment failed: ${e}`);
      const c = await vscode.window.showErrorMessage(`Setting up the mgfe environment failed: ${e}`, 'Show Logs', 'Retry');
      if (c === 'Show Logs') this.log.show();
      if (c === 'Retry') {
        this.settingUp = false;
        await this.setUp();
      }
    } finally {
      this.settingUp = false;
    }
  }

  async showServerInfo(): Promise<void> {
    const doc = vscode.window.activeTextEditor?.document;
    const mapped = mapSettings(this.config());
    const info: Record<string, unknown> = {
      extension: this.context.extension.packageJSON.version,
      vscode: vscode.version,
      server: this.client?.initializeResult?.serverInfo ?? null,
      state: this.client ? State[this.client.state] : 'not running',
      command: this.server ? [this.server.command, ...this.server.args] : null,
      source: this.server?.source ?? null,
      lookup: this.resolution?.tried ?? [],
      serverSettings: mapped.settings,
      ruleSelection: mapped.lint,
      previewTolerance: mapped.previewTolerance,
      settingWarnings: mapped.warnings,
    };
    // The configuration the checker applies to this file: the project's (mgfe.toml or
    // pyproject.toml) with the editor's selection on top, as mgfe-lint resolves it.
    const python = this.server?.python;
    if (python && doc && doc.uri.scheme === 'file') {
      const lint = mapped.lint;
      const argv = [...python, '-m', 'mgfe_lsp.lint.cli', '--show-settings',
        ...(lint.select ? ['--select', lint.select.join(',')] : []),
        ...(lint.ignore.length ? ['--ignore', lint.ignore.join(',')] : []), doc.uri.fsPath];
      const r = await run(argv, { timeoutMs: 30_000 });
      try {
        info.resolvedConfiguration = JSON.parse(r.stdout);
      } catch {
        info.resolvedConfiguration = (r.error ?? r.stderr.trim()) || null;
      }
    }
    const text = JSON.stringify(info, null, 2);
    this.log.info(`server information:\n${text}`);
    const shown = await vscode.workspace.openTextDocument({ language: 'json', content: text });
    await vscode.window.showTextDocument(shown, { preview: true, viewColumn: vscode.ViewColumn.Beside });
  }

  onConfigurationChanged(e: vscode.ConfigurationChangeEvent): void {
    if (!e.affectsConfiguration('mgfe')) return;
    if (RESTART_KEYS.some((k) => e.affectsConfiguration(k))) {
      void this.restart();
      return;
    }
    const client = this.client;
    if (client && client.state === State.Running) {
      const mapped = mapSettings(this.config());
      for (const w of mapped.warnings) this.log.warn(w);
      void client.sendNotification(DidChangeConfigurationNotification.type, { settings: mapped.settings });
    }
    this.preview.refreshAll();
  }
}

export async function activate(context: vscode.ExtensionContext): Promise<void> {
  const ext = new Extension(context);
  state = ext;
  context.subscriptions.push(
    vscode.commands.registerCommand('mgfe.restartServer', () => ext.restart()),
    vscode.commands.registerCommand('mgfe.showLogs', () => ext.log.show()),
    vscode.commands.registerCommand('mgfe.showServerInfo', () => ext.showServerInfo()),
    vscode.commands.registerCommand('mgfe.setUpEnvironment', () => ext.setUp()),
    vscode.commands.registerCommand('mgfe.openPreviewToSide', (uri?: vscode.Uri) => ext.preview.open(uri)),
    vscode.commands.registerCommand('mgfe.renderToFile', (uri?: vscode.Uri) => ext.preview.renderToFile(uri)),
    vscode.workspace.onDidChangeConfiguration((e) => ext.onConfigurationChanged(e)),
  );
  const sub = await onDidChangeInterpreter(() => {
    if (ext.server?.source !== 'command' && ext.server?.source !== 'interpreter') void ext.restart();
  });
  if (sub) context.subscriptions.push(sub);
  await ext.restart();
}

export async function deactivate(): Promise<void> {
  await state?.stop();
}
