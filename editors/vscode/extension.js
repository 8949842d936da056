// The .task language in VS Code: highlighting (syntaxes/), and `smart lsp` for diagnostics as you
// type, hover, definition, references, completion, outline, rename and formatting.
"use strict";
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration("smartTasks").get("command", "smart");
  const server = { command, args: ["lsp"] };
  client = new LanguageClient(
    "smartTasks",
    "smart-tasks",
    { run: server, debug: server },
    { documentSelector: [{ scheme: "file", language: "task" }] }
  );
  context.subscriptions.push(client);
  return client.start().catch((err) => {
    vscode.window.showErrorMessage(
      `smart-tasks: cannot start '${command} lsp' (${err.message}). Install smart-tasks in the ` +
        "Python environment VS Code uses, or set smartTasks.command to the path of its 'smart'."
    );
  });
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
