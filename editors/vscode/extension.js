// The client side of the vib extension: starts `vib lsp` on stdio for
// .vib files. Everything the editor shows comes from the server.
const vscode = require('vscode');
const { LanguageClient, TransportKind } = require('vscode-languageclient/node');

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration('vib').get('path') || 'vib';
  const server = { command, args: ['lsp'], transport: TransportKind.stdio };
  client = new LanguageClient(
    'vib',
    'vib',
    { run: server, debug: server },
    { documentSelector: [{ scheme: 'file', language: 'vib' }, { scheme: 'untitled', language: 'vib' }] },
  );
  context.subscriptions.push(client);
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
