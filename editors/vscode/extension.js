// Starts `swarm lsp` for .swarm files (the server does diagnostics, hover, definitions,
// references, completion, symbols and formatting).
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration("swarmlang").get("server.path", "swarm");
  const server = { command, args: ["lsp"] };
  client = new LanguageClient(
    "swarmlang",
    "swarmlang",
    { run: server, debug: server },
    { documentSelector: [{ scheme: "file", language: "swarm" }] }
  );
  context.subscriptions.push(client);
  client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
