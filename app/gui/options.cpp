#include "options.h"

#include <cstdio>
#include <cstdlib>

#include "headmotion/error.h"

namespace headmotion::gui {

const char* const kUsage =
    "usage: headmotion-gui [--experiment DIR] [--audio A.wav] [--motion NAME=R.csv ...] [--head H.glb] [--lod R]\n"
    "                      [--jaw-morph NAME] [--blink on|off]\n"
    "                      [--msaa auto|0|4 [--min-fps F]]\n"
    "                      [--size WxH] [--play] [--frames N [--screenshot P.png]] [--seconds S] [--wait]\n"
    "                      [--take A.wav:M.bvh [--out DIR] [--split S] [--quick] [--config C.json]]\n"
    "                      [--alpha A] [--threads N] [--benchmark SECONDS] [--clock-log P.csv]\n"
    "  --experiment DIR   a finished `headmotion experiment` folder: ground truth and every prediction of the test split\n"
    "  --audio A.wav      the take's audio when DIR/config.json names none (the jaw follows its energy)\n"
    "  --motion NAME=R.csv  one more head (time,rx,ry,rz at 100 Hz); the first track is the reference\n"
    "  --jaw-morph NAME   the morph target that opens the mouth (default: jawOpen, mouthOpen, viseme_aa or MouthOpen)\n"
    "  --blink on|off     seeded eye blinks, the same in every head and in `render` and `mushra` (default on)\n"
    "  --msaa M           the heads' multisampling: 4, 0, or auto (default: 4x, but while playing none\n"
    "                     once 4x falls under --min-fps frames/s, default 30, as on llvmpipe with several\n"
    "                     heads; a paused picture is 4x)\n"
    "  --frames N         run N frames and exit 0; with --screenshot, save the last one as PNG\n"
    "  --seconds S        like --frames, but run S seconds of wall time (playback plays S seconds)\n"
    "  --wait             with --frames/--seconds: start counting once the experiment and any retraining are done\n"
    "  --take A.wav:M.bvh run the experiment on this take in the background (into --out, default\n"
    "                     ./headmotion-experiment), then show it; --quick for few epochs\n"
    "  --alpha A          retrain the CCCAE and its regressor for alpha A once loaded (from the pre-trained autoencoder, the experiment's epochs; saved in DIR/alpha/A)\n"
    "  --threads N        threads for retraining (default 1: the other core draws the window)\n"
    "  --benchmark S      loop playback for S seconds; print frames/s and resident memory every minute\n"
    "  --clock-log P.csv  at exit, per frame: when the playhead was read and when the frame was swapped in\n"
    "                     (monotonic clock, us) and the playhead (s), for bench/av_sync.sh\n"
    "keys: space play/pause, left/right seek 1 s (shift: 5 s), L loop the timeline selection; drag on the\n"
    "timeline selects, a click seeks; mouse drag on the heads orbits, wheel zooms; drop files on the window\n";

Options parseOptions(int argc, char** argv, bool& help) {
    Options o;
    help = false;
    auto value = [&](int& i) -> std::string {
        if (i + 1 >= argc) throw UsageError(std::string("headmotion-gui: ") + argv[i] + " needs a value");
        return argv[++i];
    };
    auto number = [&](int& i) {
        const std::string flag = argv[i], v = value(i);
        char* end = nullptr;
        const double d = std::strtod(v.c_str(), &end);
        if (end == v.c_str() || *end != '\0') throw UsageError("headmotion-gui: " + flag + " needs a number, got '" + v + "'");
        return d;
    };
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--help" || a == "-h") help = true;
        else if (a == "--experiment") o.experiment = value(i);
        else if (a == "--audio") o.audio = value(i);
        else if (a == "--head") o.head = value(i);
        else if (a == "--screenshot") o.screenshot = value(i);
        else if (a == "--clock-log") o.clockLog = value(i);
        else if (a == "--play") o.play = true;
        else if (a == "--quick") o.quick = true;
        else if (a == "--wait") o.wait = true;
        else if (a == "--out") o.out = value(i);
        else if (a == "--split") o.split = value(i);
        else if (a == "--config") o.config = value(i);
        else if (a == "--take") {
            const std::string t = value(i);
            const std::size_t colon = t.find(':');
            if (colon == std::string::npos || colon == 0 || colon + 1 == t.size())
                throw UsageError("headmotion-gui: --take needs AUDIO:MOTION, e.g. a.wav:a.bvh, got '" + t + "'");
            o.takeAudio = t.substr(0, colon);
            o.takeMotion = t.substr(colon + 1);
        } else if (a == "--alpha") {
            o.alpha = number(i);
            if (!(o.alpha >= 0 && o.alpha <= 100)) throw UsageError("headmotion-gui: --alpha needs a number from 0 to 100");
        } else if (a == "--threads") {
            const double e = number(i);
            if (e < 1 || e > 256 || e != long(e)) throw UsageError("headmotion-gui: --threads needs a whole number from 1");
            o.threads = int(e);
        } else if (a == "--seconds") {
            o.seconds = number(i);
            if (!(o.seconds > 0 && o.seconds <= 86400)) throw UsageError("headmotion-gui: --seconds needs a duration, more than 0");
        } else if (a == "--benchmark") {
            o.benchmark = number(i);
            if (!(o.benchmark > 0 && o.benchmark <= 86400)) throw UsageError("headmotion-gui: --benchmark needs seconds, more than 0");
        }
        else if (a == "--jaw-morph") o.jawMorph = value(i);
        else if (a == "--blink") {
            const std::string b = value(i);
            if (b != "on" && b != "off") throw UsageError("headmotion-gui: --blink is on or off, got '" + b + "'");
            o.blink = b == "on";
        } else if (a == "--msaa") {
            const std::string m = value(i);
            if (m == "auto") o.msaa = -1;
            else if (m == "0" || m == "4") o.msaa = m == "4" ? 4 : 0;
            else throw UsageError("headmotion-gui: --msaa is auto, 0 or 4, got '" + m + "'");
        } else if (a == "--min-fps") {
            o.minFps = number(i);
            if (!(o.minFps > 0 && o.minFps <= 1e6)) throw UsageError("headmotion-gui: --min-fps needs frames per second, more than 0");
        } else if (a == "--lod") {
            o.lod = number(i);
            if (!(o.lod > 0 && o.lod <= 1)) throw UsageError("headmotion-gui: --lod is a triangle ratio in (0, 1]");
        } else if (a == "--frames") {
            const double f = number(i);
            if (f < 1 || f > 1e7 || f != long(f)) throw UsageError("headmotion-gui: --frames needs a whole number from 1");
            o.frames = long(f);
        } else if (a == "--motion") {
            const std::string m = value(i);
            const std::size_t eq = m.find('=');
            if (eq == std::string::npos || eq == 0 || eq + 1 == m.size())
                throw UsageError("headmotion-gui: --motion needs NAME=FILE.csv, got '" + m + "'");
            o.motions.emplace_back(m.substr(0, eq), m.substr(eq + 1));
        } else if (a == "--size") {
            const std::string s = value(i);
            if (std::sscanf(s.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 64 || o.height < 64 || o.width > 8192 ||
                o.height > 8192)
                throw UsageError("headmotion-gui: --size needs WIDTHxHEIGHT from 64 to 8192, got '" + s + "'");
        } else {
            throw UsageError("headmotion-gui: unknown option '" + a + "' (see --help)");
        }
    }
    if (!o.screenshot.empty() && o.frames == 0 && o.seconds == 0) throw UsageError("headmotion-gui: --screenshot needs --frames N");
    return o;
}

}  // namespace headmotion::gui
