// Bundles the report page into ONE self-contained HTML template: the page's JavaScript (three.js,
// uPlot and src/*.js, minified by esbuild) and CSS are inlined into src/template.html. The C++
// side (`polygmap report`) replaces the data placeholder with the run's JSON.
//
//   node build.mjs [OUT_FILE]      (default: dist/report_template.html)
import { build } from 'esbuild';
import { readFileSync, writeFileSync, mkdirSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const out = process.argv[2] || join(here, 'dist', 'report_template.html');

const result = await build({
  entryPoints: [join(here, 'src', 'main.js')],
  bundle: true,
  minify: true,
  format: 'iife',
  target: ['es2020'],
  write: false,
  legalComments: 'none',
  loader: { '.css': 'css' },
  outdir: join(here, 'dist'),
  logLevel: 'warning',
});
let js = '', css = '';
for (const f of result.outputFiles) {
  if (f.path.endsWith('.js')) js += f.text;
  else if (f.path.endsWith('.css')) css += f.text;
}
// Inline safely: neither may close its element early.
js = js.replace(/<\/script/gi, '<\\/script').replace(/<!--/g, '<\\!--');
css = css.replace(/<\/style/gi, '<\\/style');

const template = readFileSync(join(here, 'src', 'template.html'), 'utf8');
for (const marker of ['/*POLYGMAP_CSS*/', '/*POLYGMAP_JS*/', '__POLYGMAP_RUN_DATA__']) {
  if (template.split(marker).length !== 2) throw new Error(`template.html: marker ${marker} must occur exactly once`);
}
// Function replacers: the bundle contains '$&' sequences that String.replace would expand.
const html = template.replace('/*POLYGMAP_CSS*/', () => css).replace('/*POLYGMAP_JS*/', () => js);
if (html.split('__POLYGMAP_RUN_DATA__').length !== 2) throw new Error('bundle contains the data marker');
mkdirSync(dirname(out), { recursive: true });
writeFileSync(out, html);
console.log(`report template: ${out} (${(html.length / 1024).toFixed(0)} KiB)`);
