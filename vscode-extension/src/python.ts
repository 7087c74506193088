// The Python extension's active environment, as a soft dependency (the extension works
// without it): the classic ms-python.python API, as in Microsoft's Python tools template.
import * as vscode from 'vscode';

interface EnvironmentPath {
  id: string;
  path: string;
}
interface ResolvedEnvironment {
  executable: { uri?: vscode.Uri };
}
interface PythonExtensionApi {
  environments?: {
    getActiveEnvironmentPath(resource?: vscode.Uri): EnvironmentPath;
    resolveEnvironment(env: EnvironmentPath | string): Promise<ResolvedEnvironment | undefined>;
    onDidChangeActiveEnvironmentPath: vscode.Event<unknown>;
  };
}

async function api(): Promise<PythonExtensionApi | undefined> {
  const ext = vscode.extensions.getExtension<PythonExtensionApi>('ms-python.python');
  if (!ext) return undefined;
  try {
    return ext.isActive ? ext.exports : await ext.activate();
  } catch {
    return undefined;
  }
}

export async function activeInterpreter(resource?: vscode.Uri): Promise<string[] | undefined> {
  const envs = (await api())?.environments;
  if (!envs) return undefined;
  try {
    const env = await envs.resolveEnvironment(envs.getActiveEnvironmentPath(resource));
    const exe = env?.executable.uri?.fsPath;
    return exe ? [exe] : undefined;
  } catch {
    return undefined;
  }
}

export async function onDidChangeInterpreter(listener: () => void): Promise<vscode.Disposable | undefined> {
  const envs = (await api())?.environments;
  return envs?.onDidChangeActiveEnvironmentPath(() => listener());
}
