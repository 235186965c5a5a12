// The library compiled to WebAssembly gives, run for run, the per-step measures the native
// command line writes: for each case, the rows of timeseries.csv of one variant and run from
// the module (forage_measures) against those rows of the native `forage run` output folder.
// Usage: node tests/portable/wasm.mjs MODULE.wasm NATIVE_OUT_DIR SCENARIO.toml:VARIANTS:RUNS ...
import { readFileSync } from "node:fs";
import { join } from "node:path";

const [moduleFile, nativeDir, ...cases] = process.argv.slice(2);
const { instance } = await WebAssembly.instantiate(readFileSync(moduleFile));
const w = instance.exports;
const encoder = new TextEncoder();
const decoder = new TextDecoder();

function measures(text, variant, run) {
  const bytes = encoder.encode(text);
  const ptr = w.forage_alloc(bytes.length);
  new Uint8Array(w.memory.buffer, ptr, bytes.length).set(bytes);
  const code = w.forage_measures(ptr, bytes.length, variant, run);
  w.forage_dealloc(ptr, bytes.length);
  const answer = decoder.decode(new Uint8Array(w.memory.buffer, w.forage_result_ptr(), w.forage_result_len()));
  if (code !== 0) throw new Error(`forage_measures: ${answer}`);
  return answer;
}

let failed = 0;
for (const spec of cases) {
  const [name, variants, runs] = spec.split(":");
  const folder = join(nativeDir, name);
  // The resolved scenario the native job ran, so that --runs and the defaults are the same.
  const text = readFileSync(join(folder, "scenario.toml"), "utf8");
  const native = readFileSync(join(folder, "timeseries.csv"), "utf8").split("\n");
  const header = native[0];
  // A row's first cell, the variant as the file writes it: quoted (with its quotes doubled) when
  // the name holds a comma or a quote, so that the prefix below matches the row's own bytes.
  const firstCell = (line) => (line.startsWith('"') ? line.match(/^"(?:[^"]|"")*"/)[0] : line.split(",")[0]);
  const variantNames = [...new Set(native.slice(1).filter((l) => l).map(firstCell))];
  for (let v = 0; v < Number(variants); v++) {
    for (let r = 0; r < Number(runs); r++) {
      const got = measures(text, v, r);
      const prefix = `${variantNames[v]},${r},`;
      const want = [header, ...native.slice(1).filter((l) => l.startsWith(prefix))].join("\n") + "\n";
      const same = got === want;
      console.log(`${same ? "same" : "DIFFERENT"}: ${name} variant ${v} (${variantNames[v]}) run ${r}, ${want.split("\n").length - 2} steps`);
      if (!same) failed++;
    }
  }
}
if (failed > 0) {
  console.error(`${failed} run(s) differ between WebAssembly and native`);
  process.exit(1);
}
