#include "options.h"

#include <cstdio>
#include <cstdlib>

#include "headmotion/error.h"

namespace headmotion::gui {

const char* const kUsage =
    "usage: headmotion-gui [--experiment DIR] [--audio A.wav] [--motion NAME=R.csv ...] [--head H.glb] [--lod R]\n"
    "                      [--size WxH] [--play] [--frames N [--screenshot P.png]]\n"
    "  --experiment DIR   a finished `headmotion experiment` folder: ground truth and every prediction of the test split\n"
    "  --audio A.wav      the take's audio when DIR/config.json names none (the jaw follows its energy)\n"
    "  --motion NAME=R.csv  one more head (time,rx,ry,rz at 100 Hz); the first track is the reference\n"
    "  --frames N         run N frames and exit 0; with --screenshot, save the last one as PNG\n"
    "keys: space play/pause, left/right seek 1 s (shift: 5 s); mouse drag orbits, wheel zooms\n";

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
        else if (a == "--play") o.play = true;
        else if (a == "--lod") {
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
    if (!o.screenshot.empty() && o.frames == 0) throw UsageError("headmotion-gui: --screenshot needs --frames N");
    return o;
}

}  // namespace headmotion::gui
