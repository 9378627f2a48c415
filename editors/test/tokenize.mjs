// Tokenise a LiLo program with the TextMate grammar, as VS Code does (vscode-textmate + vscode-oniguruma).
//   node tokenize.mjs GRAMMAR.json PROGRAM.lilo [--html OUT.html]
// Prints {"compiled": N, "lines": [[{"text", "scopes"}...]...]}: every regex of the grammar compiled by
// Oniguruma first (vscode-textmate compiles a rule's only when it is first used), then each line's tokens.
// --html also writes the program coloured with a Dark+-like theme, for a screenshot.
import fs from "node:fs";
import path from "node:path";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const vsctm = require("vscode-textmate");
const oniguruma = require("vscode-oniguruma");

const [grammarPath, programPath, ...rest] = process.argv.slice(2);
const htmlPath = rest[0] === "--html" ? rest[1] : null;
const wasm = fs.readFileSync(path.join(path.dirname(require.resolve("vscode-oniguruma")), "onig.wasm"));
await oniguruma.loadWASM(wasm.buffer.slice(wasm.byteOffset, wasm.byteOffset + wasm.byteLength));

const raw = fs.readFileSync(grammarPath, "utf8");
let compiled = 0;
const problems = [];
(function walk(node, where) {
  if (Array.isArray(node)) return node.forEach((n, i) => walk(n, `${where}[${i}]`));
  if (node === null || typeof node !== "object") return;
  for (const key of ["match", "begin", "end", "while"]) {
    if (typeof node[key] !== "string") continue;
    try {
      new oniguruma.OnigScanner([node[key]]).dispose();
      compiled += 1;
    } catch (e) {
      problems.push(`${where}.${key}: ${e.message}`);
    }
  }
  for (const [k, v] of Object.entries(node)) walk(v, `${where}.${k}`);
})(JSON.parse(raw), "grammar");
if (problems.length) {
  console.error(problems.join("\n"));
  process.exit(1);
}

const registry = new vsctm.Registry({
  onigLib: Promise.resolve({
    createOnigScanner: (patterns) => new oniguruma.OnigScanner(patterns),
    createOnigString: (s) => new oniguruma.OnigString(s),
  }),
  loadGrammar: async () => vsctm.parseRawGrammar(raw, grammarPath),
});
const grammar = await registry.loadGrammar("source.lilo");
let state = vsctm.INITIAL;
const lines = [];
for (const line of fs.readFileSync(programPath, "utf8").replace(/\n$/, "").split("\n")) {
  const result = grammar.tokenizeLine(line, state);
  lines.push(result.tokens.map((t) => ({ text: line.slice(t.startIndex, t.endIndex), scopes: t.scopes })));
  state = result.ruleStack;
}
console.log(JSON.stringify({ compiled, lines }));

if (htmlPath) {
  // Most specific first: the first scope prefix that matches a token's innermost scopes wins.
  const theme = [
    ["comment", "#6a9955"],
    ["string", "#ce9178"],
    ["constant.character.escape", "#d7ba7d"],
    ["constant.numeric", "#b5cea8"],
    ["keyword.other.unit", "#4ec9b0"],
    ["constant.language", "#569cd6"],
    ["constant.other.choice", "#4fc1ff"],
    ["keyword.other.header", "#c586c0"],
    ["keyword.operator.logical", "#c586c0"],
    ["keyword.operator", "#d4d4d4"],
    ["entity.name.type", "#4ec9b0"],
    ["entity.name.namespace", "#4ec9b0"],
    ["entity.name.function", "#dcdcaa"],
    ["support.function", "#dcdcaa"],
    ["variable.parameter", "#9cdcfe"],
    ["variable.other.object", "#9cdcfe"],
  ];
  const colour = (scopes) => {
    for (const scope of [...scopes].reverse()) {
      const hit = theme.find(([prefix]) => scope.startsWith(prefix));
      if (hit) return hit[1];
    }
    return "#d4d4d4";
  };
  const esc = (s) => s.replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;");
  const body = lines
    .map((toks, i) => `<span class="n">${i + 1}</span>` +
      toks.map((t) => `<span style="color:${colour(t.scopes)}" title="${t.scopes.join(" ")}">${esc(t.text)}</span>`).join(""))
    .join("\n");
  const title = esc(path.basename(programPath));
  fs.writeFileSync(htmlPath, `<!doctype html><meta charset="utf-8"><title>${title}</title>
<style>body{margin:0;background:#1e1e1e}.bar{background:#252526;color:#ccc;font:13px sans-serif;padding:6px 12px}
pre{margin:0;padding:10px 0;font:15px/1.45 "DejaVu Sans Mono",monospace;color:#d4d4d4}
.n{display:inline-block;width:3em;margin-right:1.2em;text-align:right;color:#858585}</style>
<div class="bar">${title} — highlighted by editors/lilo.tmLanguage.json (vscode-textmate)</div><pre>${body}</pre>\n`);
}
