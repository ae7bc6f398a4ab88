// Several `tava serve` processes on one PostgreSQL database, through real HTTP (ctest store.postgres_multiprocess).
//   1. One participant's whole run with every call sent to the next of 4 servers (a load balancer without
//      sticky sessions): it completes, and its missions.csv / trials.csv rows are identical to the same answers
//      given to one server on a SQLite file.
//   2. 4 servers × 30 enrolments fired at the same moment, plus one Prolific id (the same submission: the same
//      SESSION_ID, which is what lets an enrolled id resume) sent to all 4 at once: every
//      participant number is given once, the Prolific id makes one participant, and the Latin-square rows in
//      enrolment order cycle 0, 1, 2, 0, … exactly (each enrolment saw every earlier one, whichever server).
// Needs TAVA_TEST_POSTGRES_URL (.ci/run sets it) and psql; exits 77 (skipped) without the URL.
import { spawn, execFileSync } from "node:child_process";
import { mkdtempSync, writeFileSync, rmSync, mkdirSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

const URL_BASE = process.env.TAVA_TEST_POSTGRES_URL;
if (!URL_BASE) {
  console.log("skipped: TAVA_TEST_POSTGRES_URL is not set (.ci/run starts a PostgreSQL and sets it)");
  process.exit(77);
}
const TAVA = process.env.TAVA_BIN;
const SERVERS = 4, EACH = 30, SITES = 3;
const ADMIN = "multiprocess-admin-token-0123456789";

const dir = mkdtempSync(join(tmpdir(), "tava-multiprocess-"));
const schema = `tava_mp_${process.pid}_${Date.now()}`;
const withSchema = (url, s) => `${url}${url.includes("?") ? "&" : "?"}options=-csearch_path%3D${s}`;
const DB = withSchema(URL_BASE, schema);
const psql = (sql) => execFileSync("psql", ["-v", "ON_ERROR_STOP=1", "-qAt", URL_BASE, "-c", sql],
                                  { encoding: "utf8", env: { ...process.env, PGOPTIONS: "-c client_min_messages=warning" } });

const study = join(dir, "mp.toml");
writeFileSync(study, `base = "exp2"
name = "mp"
sites = ${SITES}

[testbed]
completion_url = "https://example.org/done?cc=MP"
deploy_wait_s = 0
search_wait_s = 0

[[testbed.comprehension]]
id = "scan"
question = "What does the drone's scan tell you?"
options = ["The chance that a threat is at the site", "Where the next site is"]
answer = "The chance that a threat is at the site"
`);
mkdirSync(join(dir, "web"));

const children = [];
function serve(db) {
  return new Promise((ok, fail) => {
    const p = spawn(TAVA, ["serve", "--study", study, "--db", db, "--port", "0", "--web", join(dir, "web"),
                           "--admin-token", ADMIN, "--enroll-rate", "0"], { stdio: ["ignore", "pipe", "pipe"] });  // 124 enrolments from 127.0.0.1
    children.push(p);
    let out = "", err = "";
    p.stdout.on("data", (d) => {
      out += d;
      const m = out.match(/participant link: (http:\/\/127\.0\.0\.1:\d+)\//);
      if (m) ok(m[1]);
    });
    p.stderr.on("data", (d) => (err += d));
    p.on("exit", (code) => fail(new Error(`tava serve exited with ${code}: ${err}`)));
  });
}

async function call(base, method, path, token, body) {
  const headers = { "Content-Type": "application/json" };
  if (token) headers.Authorization = `Bearer ${token}`;
  const r = await fetch(base + path, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
  const text = await r.text();
  if (r.status !== 200) throw new Error(`${method} ${base}${path}: ${r.status} ${text}`);
  return r.headers.get("content-type")?.startsWith("application/json") ? JSON.parse(text) : text;
}

// The whole run of one participant; `at(i)` is the server of the i-th call.
async function run(at, recruitment) {
  let i = 0;
  const next = () => at(i++);
  const { token } = await call(next(), "POST", "/api/studies/mp/enroll", "", { recruitment });
  await call(next(), "POST", "/api/consent", token, { accept: true });
  // the presets' pre-experiment questionnaires (docs/questionnaires.md)
  await call(next(), "POST", "/api/demographics", token, {
    demographics: { age: 30, gender: "Woman", department: "Engineering", nationality: "Dutch",
      video_game_frequency: "Never", video_game_skill: "Expert", ai_familiarity: "Very familiar" },
    ipip: Array.from({ length: 20 }, (_, k) => 1 + (k % 5)),
    propensity: [4, 2, 4, 3, 4, 2],
  });
  await call(next(), "POST", "/api/instructions", token, { comprehension: { scan: "The chance that a threat is at the site" } });
  for (let m = 1; m <= 3; ++m) {
    await call(next(), "POST", `/api/missions/${m}/start`, token, { preference_health: 0.7, initial_trust: 0.6 });
    for (let s = 1; s <= SITES; ++s) {
      const site = `/api/missions/${m}/sites/${s}`;
      await call(next(), "GET", site, token);
      await call(next(), "POST", `${site}/choice`, token, { action: (m + s) % 2, decision_ms: 1000 + s });
      await call(next(), "POST", `${site}/trust`, token, { trust_report: 0.5 + 0.02 * (m * 3 + s) });
    }
    await call(next(), "POST", `/api/missions/${m}/questionnaire`, token, {
      muir: [50, 60, 70, 80, 90, 40, 30, 20, 10], reliance: [1, 2, 3, 4, 5, 6],
      tlx: { mental: 40, temporal: 30, performance: 80, effort: 50, frustration: 20 } });
  }
  return call(next(), "POST", "/api/complete", token, {});
}
const csvOf = (base, file) => call(base, "GET", `/api/admin/export/${file}`, ADMIN);

let failures = 0;
const check = (ok, what) => {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures++;
};

try {
  psql(`CREATE SCHEMA ${schema}`);
  execFileSync(TAVA, ["migrate", "--db", DB], { stdio: "inherit" });
  const servers = await Promise.all(Array.from({ length: SERVERS }, () => serve(DB)));
  console.log(`${SERVERS} servers on one PostgreSQL database: ${servers.join(" ")}`);

  // 1. One participant, every call to the next server; control: the same answers to one SQLite server.
  const done = await run((i) => servers[i % SERVERS], { PROLIFIC_PID: "ROUND-ROBIN" });
  check(done.step === "done", `a run with every call on the next of ${SERVERS} servers completes`);
  const control = await serve(join(dir, "control.db"));
  await run(() => control, { PROLIFIC_PID: "ROUND-ROBIN" });
  for (const file of ["missions.csv", "trials.csv", "questionnaires.csv"]) {
    const [a, b] = [await csvOf(servers[1], file), await csvOf(control, file)];
    check(a === b && a.split("\n").length > 2, `${file} of the round-robin run equals the single-server run (${a.split("\n").length - 1} lines)`);
  }

  // 2. Concurrent enrolments on every server at once.
  const t0 = Date.now();
  const jobs = [];
  for (let s = 0; s < SERVERS; ++s) {
    for (let k = 0; k < EACH; ++k) jobs.push(call(servers[s], "POST", "/api/studies/mp/enroll", "", { recruitment: {} }));
    jobs.push(call(servers[s], "POST", "/api/studies/mp/enroll", "", { recruitment: { PROLIFIC_PID: "SAME-PERSON", SESSION_ID: "one-submission" } }));
  }
  const replies = await Promise.all(jobs);
  console.log(`${jobs.length} enrolments on ${SERVERS} servers at once: ${Date.now() - t0} ms`);
  const same = new Set(replies.filter((r, i) => i % (EACH + 1) === EACH).map((r) => r.participant));
  check(same.size === 1, `one Prolific id sent to ${SERVERS} servers at once is one participant (${[...same]})`);
  const { participants } = await call(servers[2], "GET", "/api/admin/participants", ADMIN);
  const expected = 1 + SERVERS * EACH + 1;
  check(participants.length === expected, `${participants.length} participants stored (expected ${expected})`);
  check(new Set(participants.map((p) => p.id)).size === participants.length, "every participant number given once");
  const rows = Math.max(...participants.map((p) => p.latin_row)) + 1;
  const counts = Array(rows).fill(0);
  participants.forEach((p) => counts[p.latin_row]++);
  console.log(`participants per Latin-square row: ${counts.join(", ")}`);
  check(Math.max(...counts) - Math.min(...counts) <= 1, `rows balanced within one (${counts.join(", ")})`);
  const cyclic = participants.every((p, i) => p.id === `p${String(i + 1).padStart(5, "0")}` && p.latin_row === i % rows);
  check(cyclic, "in enrolment order the rows cycle 0, 1, 2, … with no gap or repeat");
} catch (e) {
  console.error(e);
  failures++;
} finally {
  for (const c of children) c.kill("SIGTERM");
  await new Promise((r) => setTimeout(r, 300));
  try {
    psql(`DROP SCHEMA IF EXISTS ${schema} CASCADE`);
  } catch (e) {
    /* left behind: harmless */
  }
  rmSync(dir, { recursive: true, force: true });
}
process.exit(failures === 0 ? 0 : 1);
