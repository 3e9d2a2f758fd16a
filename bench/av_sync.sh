#!/usr/bin/env bash
# Audio/video sync of the GUI against a sound server that plays in real time. There is no sound
# card on these machines, so the sound goes the way it would to one (PortAudio -> ALSA) and then
# through ALSA's jack plugin into JACK's dummy driver, which consumes it at the sample rate. The
# take is silence with a click every second; the GUI logs each frame's swap time and playhead
# (--clock-log) and a JACK client (bench/av_sync_probe.cpp) timestamps each click at the moment
# JACK plays it (its cycle time + the port's playback latency). For each click, two offsets
# (> 0: the heads are ahead of the sound), against the click's time in the file:
#   clock   = the playhead the GUI's clock gave at that moment (interpolated between frames)
#   picture = the playhead of the frame on screen then (drawn a little earlier) Exit 2 unless every click's clock offset is within
# 30 ms (the device latency the clock must take off is ~40 ms here) and the picture's within 80 ms
# (two frames at 25 fps: an ASan build draws slowly). A click in the second after a JACK xrun is
# not judged: there the sound itself was cut or late (on a loaded machine JACK's --no-realtime
# dummy driver misses cycles: 127 xruns in one 10 s run at load 11, clicks 0.95 and 1.16 s apart);
# with fewer than 3 clicks left it exits 77 (skipped) and says so. Also a ctest (Gui.HeadsFollow...),
# which sets BENCH_NO_INSTALL=1: without jackd it then exits 77 (skipped) instead of installing.
# Installs jackd2, libjack-jackd2-dev and libasound2-plugins otherwise (apt-get, once; setup.sh
# has them too).
#   bench/av_sync.sh [BUILD_DIR]           BENCH_SECONDS=10  BENCH_KEEP=1 (keep the logs)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
seconds=${BENCH_SECONDS:-10}
need=()
for p in jackd2 libjack-jackd2-dev libasound2-plugins xvfb xauth; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || need+=("$p")
done
if [ ${#need[@]} -gt 0 ] && [ -n "${BENCH_NO_INSTALL:-}" ]; then
  echo "av_sync: ${need[*]} not installed (scripts/setup.sh installs them): skipped"; exit 77
fi
if [ ${#need[@]} -gt 0 ]; then
  s=""; [ "$(id -u)" -eq 0 ] || s=sudo
  DEBIAN_FRONTEND=noninteractive $s apt-get install -y -qq --no-install-recommends "${need[@]}"
fi
work=$(mktemp -d)
pids=()
cleanup() {
  # Clients first, the server last, each waited for: a jackd that ends with its clients gone
  # leaves the shared-memory registry (below) clean.
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill "${pids[i]}" 2>/dev/null || true; wait "${pids[i]}" 2>/dev/null || true; done
  if [ -n "${BENCH_KEEP:-}" ]; then echo "av_sync: files kept in $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT

rate=48000
g++ -O2 -std=c++17 "$here/bench/av_sync_probe.cpp" -o "$work/probe" -ljack -lpthread
python3 - "$work" "$rate" "$seconds" <<'PY'
import struct, sys, wave
work, rate, seconds = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
samples = [0] * (rate * seconds)
for k in range(1, seconds):                      # a 5 ms click at each whole second
    for i in range(int(0.005 * rate)):
        samples[k * rate + i] = 24000 if i % 2 == 0 else -24000
with wave.open(f"{work}/clicks.wav", "wb") as w:
    w.setnchannels(1); w.setsampwidth(2); w.setframerate(rate)
    w.writeframes(struct.pack(f"<{len(samples)}h", *samples))
with open(f"{work}/still.csv", "w") as f:        # a head that does not move, 100 Hz
    f.write("time,rx,ry,rz\n")
    for i in range(seconds * 100):
        f.write(f"{i / 100:.2f},0,0,0\n")
PY
cat > "$work/.asoundrc" <<'ALSA'
pcm.!default { type plug slave.pcm "jackout" }
pcm.jackout { type jack playback_ports { 0 system:playback_1 1 system:playback_2 } }
ALSA

# A server of our own name, so that a user's own JACK is not touched, and one run at a time (a
# lock: two runs at once would meet in the same server). JACK registers servers in shared memory,
# 8 slots for the whole machine, and a server that died without unregistering keeps its slot
# until one of the same name starts: so the name is fixed per user, and a registry full of dead
# servers (no jackd running at all) is cleared. (A name per process filled the registry after 8
# killed runs: "Too many servers already active".)
exec 9> "${TMPDIR:-/tmp}/headmotion-av-sync-$(id -u).lock"
flock -w 150 9 || { echo "av_sync: another run held the lock for 150 s"; exit 1; }
export JACK_DEFAULT_SERVER=headmotion-av-sync-$(id -u)
start_jackd() {
  local attempt log=$work/jackd.log
  for attempt in 1 2; do
    jackd --no-realtime -n "$JACK_DEFAULT_SERVER" -d dummy -r "$rate" -p 256 > "$log" 2>&1 &
    local pid=$!
    for _ in $(seq 50); do
      jack_lsp > /dev/null 2>&1 && { pids+=("$pid"); return 0; }
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true
    grep -q "Too many servers" "$log" && ! pgrep -x jackd > /dev/null && ! pgrep -x jackdbus > /dev/null || break
    echo "av_sync: JACK's server registry is full of servers that are gone; clearing it"
    rm -f /dev/shm/jack-shm-registry /dev/shm/jack_sem.*_headmotion-av-sync-* /dev/shm/jack_db-* /dev/shm/jack-[0-9]*-[0-9]*
  done
  echo "av_sync: jackd did not start"; cat "$log"; return 1
}
start_jackd || exit 1
"$work/probe" headmotion-gui > "$work/probe.log" 2>&1 &
pids+=($!)
sleep 0.5
HOME=$work xvfb-run -a -s '-screen 0 1280x720x24' "$build/headmotion-gui" --size 1280x720 --audio "$work/clicks.wav" \
  --motion "still=$work/still.csv" --seconds "$((seconds - 1))" --clock-log "$work/clock.csv" > "$work/gui.out" 2> "$work/gui.err" ||
  { cat "$work/gui.err"; exit 1; }
sleep 0.3
grep -q "portaudio clock" "$work/gui.out" || { echo "av_sync: the GUI did not play through PortAudio:"; cat "$work/gui.out" "$work/gui.err"; exit 1; }
grep "connected\|probe ready" "$work/probe.log" | sed 's/^/av_sync: /'
python3 - "$work" <<'PY'
import sys
work = sys.argv[1]
clicks = [int(l.split()[1]) for l in open(f"{work}/probe.log") if l.startswith("click ")]
xruns = [int(l.split()[1]) for l in open(f"{work}/probe.log") if l.startswith("xrun ")]
frames = [tuple(float(v) for v in l.split(",")) for l in open(f"{work}/clock.csv").readlines()[1:]]
if not clicks or len(frames) < 2:
    sys.exit(f"av_sync: {len(clicks)} clicks heard, {len(frames)} frames logged: nothing to compare")
clock, shown, cut = [], [], 0
for c in clicks:
    # JACK tells of an xrun a little after it: up to 50 ms after the click counts too.
    if any(c - 1_000_000 <= x <= c + 50_000 for x in xruns):
        cut += 1
        continue
    # The clock: the playhead read just before and just after the click was played, interpolated.
    before = [f for f in frames if f[0] <= c]
    after = [f for f in frames if f[0] > c]
    # What was on screen: the last frame swapped in before the click.
    onScreen = [f for f in frames if f[1] <= c]
    if not before or not after or not onScreen:
        continue
    (u0, _, t0), (u1, _, t1) = before[-1], after[0]
    t = t0 + (t1 - t0) * (c - u0) / (u1 - u0)
    second = round(t)
    clock.append(t - second)
    shown.append(onScreen[-1][2] - second)
    print(f"av_sync: click at {second} s: the clock read {t:.4f} s ({1000 * (t - second):+.1f} ms), "
          f"the picture on screen showed {onScreen[-1][2]:.4f} s ({1000 * (onScreen[-1][2] - second):+.1f} ms)")
if cut:
    print(f"av_sync: {cut} of {len(clicks)} clicks not judged: JACK had an xrun in the second before ({len(xruns)} xruns in the run)")
if len(clock) < 3 and cut:
    print("av_sync: fewer than 3 clicks played cleanly (the machine is too busy for a real-time check): skipped")
    sys.exit(77)
if not clock:
    sys.exit("av_sync: no click fell inside the logged frames")
mean = lambda v: sum(v) / len(v)
worst = lambda v: max(v, key=abs)
gaps = [b[1] - a[1] for a, b in zip(frames, frames[1:])]
print(f"av_sync: {len(clock)} clicks; clock - sound: mean {1000 * mean(clock):+.1f} ms, worst {1000 * worst(clock):+.1f} ms; "
      f"picture on screen - sound: mean {1000 * mean(shown):+.1f} ms, worst {1000 * worst(shown):+.1f} ms "
      f"(limits 30 and 80 ms; a frame every {mean(gaps) / 1000:.1f} ms)")
sys.exit(0 if abs(worst(clock)) <= 0.030 and abs(worst(shown)) <= 0.080 else 2)
PY
