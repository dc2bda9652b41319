// `npm run build`: copy the ES modules and the pinned vendor builds (three.js, its
// OrbitControls, Plotly) into the Django app's static folder. No bundler: the base
// template's import map resolves "three" and "three/addons/".
import { cpSync, mkdirSync, rmSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const frontend = join(here, "..");
const modules = join(frontend, "node_modules");
const out = join(frontend, "..", "backend", "web", "static", "web");

const copies = [
  [join(frontend, "src"), join(out, "js")],
  [join(modules, "three", "build", "three.module.js"), join(out, "vendor", "three", "three.module.js")],
  [join(modules, "three", "build", "three.core.js"), join(out, "vendor", "three", "three.core.js")],
  [join(modules, "three", "LICENSE"), join(out, "vendor", "three", "LICENSE")],
  [
    join(modules, "three", "examples", "jsm", "controls", "OrbitControls.js"),
    join(out, "vendor", "three", "addons", "controls", "OrbitControls.js"),
  ],
  [join(modules, "plotly.js-dist-min", "plotly.min.js"), join(out, "vendor", "plotly", "plotly.min.js")],
  [join(modules, "plotly.js-dist-min", "LICENSE"), join(out, "vendor", "plotly", "LICENSE")],
];

rmSync(join(out, "js"), { recursive: true, force: true });
rmSync(join(out, "vendor"), { recursive: true, force: true });
for (const [from, to] of copies) {
  mkdirSync(dirname(to), { recursive: true });
  cpSync(from, to, { recursive: true });
  console.log(`build: ${to.slice(out.length + 1)}`);
}
