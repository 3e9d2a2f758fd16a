// Drives the MUSHRA test page in headless Debian chromium (playwright-core, no downloaded
// browser): a tiny experiment-like folder -> `headmotion mushra` -> STIM/index.html from
// file:// -> a video plays, the move-on rule blocks an unplayed/unrated page, sliders are set,
// the CSV downloads with webMUSHRA's columns -> `headmotion mushra-analyze` accepts it. The page
// is also loaded behind `python3 -m http.server` and a video's metadata loads there; a re-run with
// --video-base-url pointing at that server writes HEMVIP configs whose every URL serves its MP4.
// manifest.csv is a plain CSV (no '#' lines; a label column), its notes in manifest.json.
//
//   node tests/mushra/page_test.mjs --cli build/headmotion [--keep DIR]
// Exit 0: passed; 77: skipped (chromium or node_modules missing); 1: failed.
import { spawn, spawnSync } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const opt = (name, fallback) => {
  const i = args.indexOf("--" + name);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : fallback;
};
const cli = opt("cli", path.join(here, "../../build/headmotion"));
const CHROMIUM = "/usr/bin/chromium";

function skip(why) {
  console.log("SKIPPED: " + why);
  process.exit(77);
}
if (!fs.existsSync(CHROMIUM)) skip(CHROMIUM + " is missing (apt-get install chromium chromium-driver)");
let chromium;
try {
  ({ chromium } = await import("playwright-core"));
} catch (e) {
  skip("playwright-core is not installed in tests/mushra (npm ci --prefix tests/mushra)");
}

let failures = 0;
function check(ok, what) {
  console.log((ok ? "ok   " : "FAIL ") + what);
  if (!ok) failures++;
}
function run(cmd, argv) {
  const r = spawnSync(cmd, argv, { encoding: "utf8" });
  if (r.status !== 0) throw new Error(`${cmd} ${argv.join(" ")} exited ${r.status}\n${r.stdout}\n${r.stderr}`);
  return r;
}

// ---- a tiny experiment folder: 40 s of "speech" (noise bursts and pauses), motion CSVs ----
const work = opt("keep", fs.mkdtempSync(path.join(os.tmpdir(), "mushra-page-")));
fs.mkdirSync(work, { recursive: true });
const exp = path.join(work, "exp");
fs.mkdirSync(path.join(exp, "predictions"), { recursive: true });
const rate = 16000, seconds = 40;
{
  const n = rate * seconds;
  const buf = Buffer.alloc(44 + 2 * n);
  buf.write("RIFF", 0); buf.writeUInt32LE(36 + 2 * n, 4); buf.write("WAVE", 8);
  buf.write("fmt ", 12); buf.writeUInt32LE(16, 16); buf.writeUInt16LE(1, 20); buf.writeUInt16LE(1, 22);
  buf.writeUInt32LE(rate, 24); buf.writeUInt32LE(2 * rate, 28); buf.writeUInt16LE(2, 32); buf.writeUInt16LE(16, 34);
  buf.write("data", 36); buf.writeUInt32LE(2 * n, 40);
  let seed = 12345;
  for (let i = 0; i < n; i++) {
    seed = (Math.imul(seed, 1103515245) + 12345) >>> 0;
    const t = i / rate;
    const on = Math.sin(2 * Math.PI * 0.4 * t) > -0.3 ? 1 : 0;
    const v = on * (0.25 * Math.sin(2 * Math.PI * 180 * t) + 0.1 * ((seed / 4294967296) - 0.5));
    buf.writeInt16LE(Math.round(v * 32767), 44 + 2 * i);
  }
  fs.writeFileSync(path.join(exp, "take.wav"), buf);
}
function track(file, from, to, f) {
  const lines = ["time,rx,ry,rz,speaking,take"];
  for (let k = Math.round(from * 100); k < Math.round(to * 100); k++) {
    const t = k / 100;
    lines.push(`${t.toFixed(2)},${(0.1 * Math.sin(f * t)).toFixed(6)},${(0.15 * Math.sin(0.7 * f * t)).toFixed(6)},${(0.05 * Math.cos(f * t)).toFixed(6)},${Math.sin(2 * Math.PI * 0.4 * t) > -0.3 ? 1 : 0},0`);
  }
  fs.writeFileSync(file, lines.join("\n") + "\n");
}
track(path.join(exp, "groundtruth_train.csv"), 0, 20, 1.3);
track(path.join(exp, "groundtruth_valid.csv"), 20, 26, 1.3);
track(path.join(exp, "groundtruth_test.csv"), 26, 40, 1.3);
track(path.join(exp, "predictions/ae_test.csv"), 26, 40, 0.5);
track(path.join(exp, "predictions/cccae_test.csv"), 26, 40, 2.1);
track(path.join(exp, "predictions/mfcc_test.csv"), 26, 40, 3.3);
// The post-filtered systems, which `mushra` shows by default.
track(path.join(exp, "predictions/ae_pf_test.csv"), 26, 40, 0.6);
track(path.join(exp, "predictions/cccae_pf_test.csv"), 26, 40, 1.9);
track(path.join(exp, "predictions/mfcc_pf_test.csv"), 26, 40, 3.0);
// The experiment's record of its take and pieces (experiment_dir.h), at 100 Hz frames.
const piece = (split, from, to) => ({ split, take: 0, start_frame: Math.round(from * 100), frames: Math.round((to - from) * 100) });
fs.writeFileSync(path.join(exp, "config.json"), JSON.stringify({ cccae: { alpha: 1 }, data: {
  takes: [{ audio: path.join(exp, "take.wav"), motion: "none" }],
  pieces: [piece("train", 0, 20), piece("valid", 20, 26), piece("test", 26, 40)] } }));

const stim = path.join(work, "stim");
const mushraArgs = ["mushra", "--experiment", exp, "--groups", "2", "--samples", "2", "--min", "2", "--max", "3", "--size", "160x120",
  "--lod", "0.2", "--msaa", "0", "--seed", "5", "--out", stim];
const first = run(cli, mushraArgs);
check(/no HEMVIP configs/.test(first.stdout) && !fs.existsSync(path.join(stim, "hemvip")), "no video URLs given: no HEMVIP configs, and it says so");
check(!fs.existsSync(path.join(stim, "hemvip.json")), "no hemvip.json (it ran in neither webMUSHRA nor HEMVIP)");
const manifestLines = fs.readFileSync(path.join(stim, "manifest.csv"), "utf8").split("\n").filter((l) => l);
check(manifestLines.every((l) => !l.startsWith("#")), "manifest.csv has no comment lines");
const header = manifestLines[0].split(",");
check(header[0] === "id" && header.includes("label"), "manifest.csv starts with its header, which has a label column");
const condition = {};
for (const l of manifestLines.slice(1)) {
  const f = l.split(",");
  condition[f[header.indexOf("id")]] = f[header.indexOf("condition")];
}
const notes = JSON.parse(fs.readFileSync(path.join(stim, "manifest.json"), "utf8"));
check(notes.seed === 5 && notes.groups === 2 && notes.conditions.cccae_pf === "M_CCCAE + post-filter" &&
  notes.conditions.reference === "hidden reference (ground truth)", "manifest.json: the design's notes and the paper's labels");
check(Object.values(condition).sort().join() === Array(4).fill(["ae_pf", "anchor", "cccae_pf", "mfcc_pf", "reference"]).flat().sort().join(),
  "the post-filtered systems by default, with the hidden reference and the anchor");

// ---- the page from file:// ----
const browser = await chromium.launch({
  executablePath: CHROMIUM,
  headless: true,
  args: ["--no-sandbox", "--autoplay-policy=no-user-gesture-required", "--allow-file-access-from-files"],
});
let csvPath = "";
try {
  const context = await browser.newContext({ acceptDownloads: true });
  const page = await context.newPage();
  const pageErrors = [];
  page.on("pageerror", (e) => pageErrors.push(String(e)));
  await page.goto(pathToFileURL(path.join(stim, "index.html")).href);
  check(await page.isVisible("#page-start"), "file:// page loads, start page shown");
  await page.click("#begin");
  check(await page.isVisible("#page-start"), "no participant id: the start page stays");
  await page.fill("#participant", "p1");
  await page.selectOption("#group", "1");
  await page.click("#begin");
  await page.click("#to-trials");
  const pages = await page.evaluate(() => state.trials.length);
  check(pages === 2, `group 1 has 2 pages (got ${pages})`);

  for (let p = 0; p < pages; p++) {
    const title = await page.textContent("#trial-title");
    const cards = await page.$$eval(".card", (cs) => cs.map((c) => c.dataset.stimulus));
    check(cards.length === 5, `page ${p + 1}: 5 videos (${cards.length})`);
    await page.click("#next");
    check((await page.textContent("#trial-title")) === title && /not played/.test(await page.textContent("#message")),
      `page ${p + 1}: Next on an unplayed, unrated page is refused`);
    // Play every video to the end (fast), checking that playback advances.
    for (let k = 0; k < cards.length; k++) {
      const r = await page.evaluate(async (k) => {
        const v = document.querySelectorAll(".card video")[k];
        v.muted = true;
        v.playbackRate = 8;
        if (v.readyState < 1) await new Promise((res, rej) => { v.onloadedmetadata = res; v.onerror = () => rej(new Error("video error " + (v.error && v.error.code))); });
        const ended = new Promise((res) => v.addEventListener("ended", res, { once: true }));
        await v.play();
        await new Promise((res) => setTimeout(res, 150));
        const moving = v.currentTime > 0;
        await Promise.race([ended, new Promise((res) => setTimeout(res, 8000))]);
        return { moving, duration: v.duration, ended: v.ended, played: v.closest(".card").classList.contains("played") };
      }, k);
      if (p === 0 && k === 0) check(r.moving && r.duration > 1.9 && r.duration < 3.2, `a video plays (duration ${r.duration.toFixed(2)} s, time advancing)`);
      check(r.played, `page ${p + 1} video ${k + 1} marked played`);
    }
    await page.click("#next");
    check((await page.textContent("#trial-title")) === title && /slider/.test(await page.textContent("#message")),
      `page ${p + 1}: Next with every video played but no slider moved is refused`);
    for (let k = 0; k < cards.length; k++) {
      const c = condition[cards[k]];
      const score = c === "reference" ? 95 : c === "anchor" ? 20 : 40 + 10 * k;
      await page.locator(".card .score").nth(k).fill(String(score));
    }
    check(/score: \d+/.test(await page.textContent(".card")), `page ${p + 1}: sliders set and shown`);
    await page.fill("#comment", p === 0 ? 'fine, "really"' : "");
    await page.click("#next");
  }
  check(await page.isVisible("#page-done"), "after the last page: the download page");
  const [download] = await Promise.all([page.waitForEvent("download"), page.click("#download")]);
  csvPath = path.join(work, "p1.csv");
  await download.saveAs(csvPath);
  const csv = fs.readFileSync(csvPath, "utf8").split("\n");
  check(csv[0] === "session_test_id,trial_id,rating_stimulus,rating_score,rating_time,rating_comment", "CSV header has webMUSHRA's columns");
  check(csv.filter((l) => l).length === 1 + pages * 5, `CSV has ${pages * 5} ratings`);
  check(pageErrors.length === 0, "no page errors " + pageErrors.join("; "));

  // ---- the same page behind python3 -m http.server ----
  const server = spawn("/usr/bin/python3", ["-m", "http.server", "0", "--bind", "127.0.0.1", "--directory", stim], { stdio: ["ignore", "pipe", "pipe"] });
  try {
    const port = await new Promise((res, rej) => {
      const timer = setTimeout(() => rej(new Error("http.server did not start")), 10000);
      const onData = (d) => { const m = /port (\d+)/.exec(String(d)); if (m) { clearTimeout(timer); res(m[1]); } };
      server.stdout.on("data", onData);
      server.stderr.on("data", onData);
    });
    const page2 = await context.newPage();
    await page2.goto(`http://127.0.0.1:${port}/index.html?group=2&participant=p2`);
    await page2.click("#begin");
    await page2.click("#to-trials");
    const meta = await page2.evaluate(async () => {
      const v = document.querySelector(".card video");
      if (v.readyState < 1) await new Promise((res, rej) => { v.onloadedmetadata = res; v.onerror = () => rej(new Error("video error")); });
      return { duration: v.duration, group: state.group };
    });
    check(meta.group === 2 && meta.duration > 1.9, `behind http.server: group from the URL, a video loads (${meta.duration.toFixed(2)} s)`);

    // HEMVIP's configs with the videos "uploaded" to this server: every URL serves its MP4.
    const again = run(cli, [...mushraArgs, "--video-base-url", `http://127.0.0.1:${port}/videos`]);
    check(/0 to render/.test(again.stdout), "a re-run with --video-base-url renders nothing");
    const served = [];
    // Participants 1 and 2 take groups 1 and 2.
    for (const name of ["001_g1.json", "002_g2.json"]) {
      const config = JSON.parse(fs.readFileSync(path.join(stim, "hemvip", name), "utf8"));
      for (const page of config.pages.filter((p) => p.type === "video")) for (const [id, url] of page.stimuli) served.push([id, url]);
    }
    check(served.length === Object.keys(condition).length && served.every(([id]) => id in condition),
      `hemvip/001_g1.json and 002_g2.json hold every stimulus once (${served.length})`);
    let good = 0;
    for (const [id, url] of served) {
      const response = await fetch(url);
      const bytes = Buffer.from(await response.arrayBuffer());
      if (response.ok && /video\/mp4/.test(response.headers.get("content-type") || "") &&
          bytes.equals(fs.readFileSync(path.join(stim, "videos", id + ".mp4")))) good++;
    }
    check(good === served.length, `every HEMVIP URL serves its stimulus's MP4 (${good}/${served.length})`);
  } finally {
    server.kill();
  }
} finally {
  await browser.close();
}

// ---- the downloaded CSV through mushra-analyze ----
if (csvPath) {
  const out = path.join(work, "analysis");
  const r = spawnSync(cli, ["mushra-analyze", "--ratings", csvPath, "--manifest", path.join(stim, "manifest.csv"), "--out", out], { encoding: "utf8" });
  check(r.status === 0, "mushra-analyze accepts the downloaded CSV " + (r.status ? r.stderr : ""));
  if (r.status === 0) {
    const summary = fs.readFileSync(path.join(out, "summary.csv"), "utf8");
    check(/^reference,2,95,/m.test(summary), "summary: the reference's 2 ratings have median 95");
    check(/^anchor,2,20,/m.test(summary), "summary: the anchor's 2 ratings have median 20");
    check(fs.existsSync(path.join(out, "boxplot.png")) && fs.existsSync(path.join(out, "report.md")), "boxplot.png and report.md written");
  }
}
if (!opt("keep", "")) fs.rmSync(work, { recursive: true, force: true });
console.log(failures ? `${failures} check(s) failed` : "all checks passed");
process.exit(failures ? 1 : 0);
