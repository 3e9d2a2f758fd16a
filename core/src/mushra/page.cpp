// The participants' page: one self-contained index.html (works from file:// and behind any
// static server, videos by relative path). HEMVIP's configs are in hemvip.cpp.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <map>

#include "headmotion/mushra.h"
#include "headmotion/table.h"

namespace headmotion::mushra {
namespace {

const char* kInstructions =
    "You will see short videos of a talking head. Each page shows several animations of the same speech: the voice is the same, only the "
    "head motion differs. Play every video to the end (you may replay them), then rate how natural the head motion looks with the speech, "
    "from 0 (bad) to 100 (excellent). One of the videos on each page is the real recorded motion; rate it as you see it. You can move on "
    "only when every video on the page has been played and every slider moved.";

// Trials of the design, stimuli listed by hidden id (random) so the page source shows no
// condition order.
nlohmann::json trialsJson(const Design& d) {
    std::map<std::string, std::vector<const Stimulus*>> byTrial;
    std::vector<std::string> order;
    for (const Stimulus& s : d.stimuli) {
        if (!byTrial.count(s.trialId)) order.push_back(s.trialId);
        byTrial[s.trialId].push_back(&s);
    }
    nlohmann::json trials = nlohmann::json::array();
    for (const std::string& t : order) {
        std::vector<const Stimulus*> v = byTrial[t];
        std::sort(v.begin(), v.end(), [](const Stimulus* a, const Stimulus* b) { return a->id < b->id; });
        nlohmann::json stimuli = nlohmann::json::array();
        for (const Stimulus* s : v) stimuli.push_back({{"id", s->id}, {"file", s->file}});
        trials.push_back({{"trialId", t}, {"group", v.front()->group}, {"trial", v.front()->trial}, {"stimuli", stimuli}});
    }
    return trials;
}

const char* kPage = R"HTML(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>Head-motion naturalness test (MUSHRA)</title>
<style>
body { font-family: system-ui, sans-serif; margin: 0; background: #f4f4f6; color: #222; }
main { max-width: 1400px; margin: 0 auto; padding: 16px 24px; }
section { display: none; }
section.active { display: block; }
.stimuli { display: flex; flex-wrap: wrap; gap: 14px; }
.card { background: #fff; border: 2px solid #ccc; border-radius: 8px; padding: 8px; width: 250px; }
.card.played { border-color: #6a6; }
.card video { width: 100%; background: #000; }
.card .letter { font-weight: bold; font-size: 1.2em; }
.card .state { font-size: 0.85em; color: #666; }
.scale { display: flex; justify-content: space-between; font-size: 0.75em; color: #555; }
input[type=range] { width: 100%; }
.value { font-weight: bold; }
#message { color: #b00; min-height: 1.4em; }
button { font-size: 1em; padding: 6px 16px; }
textarea { width: 100%; max-width: 800px; }
</style>
</head>
<body>
<main>
<section id="page-start" class="active">
  <h1>Head-motion naturalness test</h1>
  <p><label>Participant id: <input id="participant" autocomplete="off"></label></p>
  <p><label>Test group: <select id="group"></select></label></p>
  <p><button id="begin">Start</button></p>
  <p id="start-message" style="color:#b00"></p>
</section>
<section id="page-instructions">
  <h1>Instructions</h1>
  <p id="instructions-text"></p>
  <p>Scale: 0&ndash;20 Bad, 20&ndash;40 Poor, 40&ndash;60 Fair, 60&ndash;80 Good, 80&ndash;100 Excellent.</p>
  <p><button id="to-trials">Begin the test</button></p>
</section>
<section id="page-trial">
  <h2 id="trial-title"></h2>
  <p>Play every video, then rate the naturalness of each head's motion with the speech.</p>
  <div class="stimuli" id="stimuli"></div>
  <p><label>Comment (optional):<br><textarea id="comment" rows="2"></textarea></label></p>
  <p id="message"></p>
  <p><button id="next">Next</button></p>
</section>
<section id="page-done">
  <h1>Thank you</h1>
  <p>Download your results and send the file to the experimenter.</p>
  <p><button id="download">Download results (CSV)</button></p>
</section>
</main>
<script id="mushra-config" type="application/json">@CONFIG@</script>
<script>
"use strict";
const CONFIG = JSON.parse(document.getElementById("mushra-config").textContent);
const LABELS = ["Bad", "Poor", "Fair", "Good", "Excellent"];
const state = { participant: "", group: 1, trials: [], index: 0, rows: [], pageStart: 0, cards: [] };

function hashString(s) {  // FNV-1a, 32 bits
  let h = 0x811c9dc5;
  for (let i = 0; i < s.length; i++) { h ^= s.charCodeAt(i); h = Math.imul(h, 0x01000193) >>> 0; }
  return h >>> 0;
}
function makeRng(seed) {  // mulberry32: the order depends only on participant and group
  let a = seed >>> 0;
  return function () {
    a = (a + 0x6D2B79F5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}
function shuffle(list, rng) {
  const a = list.slice();
  for (let i = a.length - 1; i > 0; i--) { const j = Math.floor(rng() * (i + 1)); [a[i], a[j]] = [a[j], a[i]]; }
  return a;
}
function show(id) {
  for (const s of document.querySelectorAll("section")) s.classList.toggle("active", s.id === id);
  window.scrollTo(0, 0);
}
function csvField(v) {
  const s = String(v);
  return /[",\r\n]/.test(s) ? '"' + s.replace(/"/g, '""') + '"' : s;
}

const groupSelect = document.getElementById("group");
for (let g = 1; g <= CONFIG.groups; g++) {
  const o = document.createElement("option");
  o.value = String(g); o.textContent = "Group " + g; groupSelect.appendChild(o);
}
const params = new URLSearchParams(window.location.search);
let groupChosen = false;
if (params.has("group")) {
  const g = parseInt(params.get("group"), 10);
  if (g >= 1 && g <= CONFIG.groups) { groupSelect.value = String(g); groupChosen = true; }
}
if (params.has("participant")) document.getElementById("participant").value = params.get("participant");
groupSelect.addEventListener("change", () => { groupChosen = true; });
document.getElementById("participant").addEventListener("input", (e) => {
  if (!groupChosen && e.target.value.trim()) groupSelect.value = String(hashString(e.target.value.trim()) % CONFIG.groups + 1);
});
document.getElementById("instructions-text").textContent = CONFIG.instructions;

document.getElementById("begin").addEventListener("click", () => {
  const p = document.getElementById("participant").value.trim();
  if (!p) { document.getElementById("start-message").textContent = "Enter your participant id first."; return; }
  state.participant = p;
  state.group = parseInt(groupSelect.value, 10);
  const rng = makeRng(hashString(p + "|" + state.group));
  state.trials = shuffle(CONFIG.trials.filter((t) => t.group === state.group), rng)
    .map((t) => ({ trialId: t.trialId, stimuli: shuffle(t.stimuli, rng) }));
  state.index = 0; state.rows = [];
  show("page-instructions");
});
document.getElementById("to-trials").addEventListener("click", () => { showTrial(); });

function showTrial() {
  const trial = state.trials[state.index];
  document.getElementById("trial-title").textContent = "Page " + (state.index + 1) + " of " + state.trials.length;
  document.getElementById("message").textContent = "";
  document.getElementById("comment").value = "";
  const box = document.getElementById("stimuli");
  box.innerHTML = "";
  state.cards = [];
  trial.stimuli.forEach((s, k) => {
    const card = document.createElement("div");
    card.className = "card";
    card.dataset.stimulus = s.id;
    const letter = String.fromCharCode(65 + k);
    card.innerHTML = '<div class="letter">' + letter + '</div><video preload="auto" controls playsinline></video>' +
      '<div class="state">not played yet</div>' +
      '<input type="range" class="score" min="0" max="100" step="1" value="0" aria-label="score for ' + letter + '">' +
      '<div class="scale">' + LABELS.map((l) => "<span>" + l + "</span>").join("") + '</div>' +
      '<div>score: <span class="value">&ndash;</span></div>';
    const video = card.querySelector("video");
    video.src = s.file;
    const entry = { id: s.id, card, video, played: false, rated: false, slider: card.querySelector(".score") };
    const markPlayed = () => {
      if (entry.played) return;
      entry.played = true;
      card.classList.add("played");
      card.querySelector(".state").textContent = "played";
    };
    video.addEventListener("ended", markPlayed);
    video.addEventListener("timeupdate", () => {
      if (video.duration && video.currentTime >= video.duration - 0.3) markPlayed();
    });
    video.addEventListener("play", () => { for (const c of state.cards) if (c !== entry) c.video.pause(); });
    entry.slider.addEventListener("input", () => {
      entry.rated = true;
      card.querySelector(".value").textContent = entry.slider.value + " (" + LABELS[Math.min(4, Math.floor(entry.slider.value / 20))] + ")";
    });
    state.cards.push(entry);
    box.appendChild(card);
  });
  state.pageStart = performance.now();
  show("page-trial");
}

document.getElementById("next").addEventListener("click", () => {
  const unplayed = state.cards.filter((c) => !c.played).length;
  const unrated = state.cards.filter((c) => !c.rated).length;
  if (unplayed || unrated) {
    document.getElementById("message").textContent = "Before moving on: " +
      (unplayed ? unplayed + " video(s) not played to the end" : "") + (unplayed && unrated ? ", " : "") +
      (unrated ? unrated + " slider(s) not moved" : "") + ".";
    return;
  }
  const elapsed = Math.round(performance.now() - state.pageStart);
  const comment = document.getElementById("comment").value;
  const trial = state.trials[state.index];
  for (const c of state.cards) {
    c.video.pause();
    state.rows.push([state.participant, trial.trialId, c.id, c.slider.value, elapsed, comment]);
  }
  for (const c of state.cards) { c.video.removeAttribute("src"); c.video.load(); }
  state.index++;
  if (state.index < state.trials.length) showTrial(); else show("page-done");
});

function resultsCsv() {
  const lines = [["session_test_id", "trial_id", "rating_stimulus", "rating_score", "rating_time", "rating_comment"].join(",")];
  for (const r of state.rows) lines.push(r.map(csvField).join(","));
  return lines.join("\n") + "\n";
}
document.getElementById("download").addEventListener("click", () => {
  const blob = new Blob([resultsCsv()], { type: "text/csv" });
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = "mushra_" + state.participant.replace(/[^A-Za-z0-9_.-]/g, "_") + ".csv";
  document.body.appendChild(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
});
</script>
</body>
</html>
)HTML";

}  // namespace

std::string testPageHtml(const Design& d) {
    nlohmann::json config = {{"groups", d.options.groups}, {"instructions", kInstructions}, {"trials", trialsJson(d)}};
    std::string json = config.dump();
    // Inside <script>, "</" could end the element.
    for (std::size_t at = json.find("</"); at != std::string::npos; at = json.find("</", at + 3)) json.replace(at, 2, "<\\/");
    std::string page = kPage;
    page.replace(page.find("@CONFIG@"), 8, json);
    return page;
}

void writeTestPage(const std::string& stimDir, const Design& d) {
    ensureDirectory(stimDir);
    const std::string html = testPageHtml(d);
    writeFileAtomically(stimDir + "/index.html", [&](std::ostream& o) { o << html; });
    // A STIM/hemvip.json is a single config that neither webMUSHRA nor HEMVIP runs; left beside
    // these outputs it would be mistaken for one that works.
    std::error_code ec;
    std::filesystem::remove(stimDir + "/hemvip.json", ec);
}

}  // namespace headmotion::mushra
