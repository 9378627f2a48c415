// Starts `lilo lsp` (stdio) for .lilo files; the command comes from the `lilo.server.command` setting.
"use strict";
const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const [command, ...args] = vscode.workspace
    .getConfiguration("lilo")
    .get("server.command", ["lilo", "lsp"]);
  const serverOptions = { command, args, transport: TransportKind.stdio };
  const clientOptions = {
    documentSelector: [
      { scheme: "file", language: "lilo" },
      { scheme: "untitled", language: "lilo" },
    ],
  };
  client = new LanguageClient("lilo", "LiLo language server", serverOptions, clientOptions);
  context.subscriptions.push(client);
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
