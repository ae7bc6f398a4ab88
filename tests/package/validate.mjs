// Validates a Frictionless Data Package (a folder's datapackage.json, or a .zip holding one) with the npm
// `datapackage` library (frictionlessdata's own): the descriptor against the Data Package profile, every CSV's
// header against its Table Schema's fields, and every row cast by the schema (types, required, enum, minimum,
// maximum). Usage: node validate.mjs PATH… — exit 1 with the problems, 0 when every package is valid.
import { Package } from 'datapackage';
import path from 'node:path';
import fs from 'node:fs';

export async function validate(target) {
  const problems = [];
  const descriptor = target.endsWith('.zip') ? target : path.join(target, 'datapackage.json');
  if (!fs.existsSync(descriptor)) return [`${descriptor}: missing`];
  const pkg = await Package.load(descriptor);
  if (!pkg.valid) for (const e of pkg.errors) problems.push(`${descriptor}: ${e.message}`);
  let rows = 0;
  for (const resource of pkg.resources) {
    const where = `${target}: ${resource.descriptor.path}`;
    if (!resource.valid) for (const e of resource.errors) problems.push(`${where}: ${e.message}`);
    if (!resource.tabular) {
      problems.push(`${where}: not a tabular data resource`);
      continue;
    }
    const table = await resource.read({ forceCast: true });
    const fields = resource.schema.fieldNames;
    const headers = resource.headers;
    if (JSON.stringify(headers) !== JSON.stringify(fields)) {
      problems.push(`${where}: header ${JSON.stringify(headers)} is not the schema's fields ${JSON.stringify(fields)}`);
      continue;
    }
    for (const [i, row] of table.entries()) {
      if (row instanceof Error) {
        const details = (row.errors || []).map((e) => e.message).join('; ');
        problems.push(`${where}: row ${i + 2}: ${row.message}${details ? ' (' + details + ')' : ''}`);
        if (problems.length > 20) return problems;
      }
    }
    rows += table.length;
  }
  return { problems, rows, resources: pkg.resources.length };
}

if (import.meta.url === `file://${process.argv[1]}`) {
  let failed = false;
  for (const target of process.argv.slice(2)) {
    const r = await validate(target);
    const problems = Array.isArray(r) ? r : r.problems;
    if (problems.length) {
      failed = true;
      for (const p of problems) console.error(p);
    } else {
      console.log(`${target}: valid (${r.resources} resources, ${r.rows} rows)`);
    }
  }
  process.exit(failed ? 1 : 0);
}
