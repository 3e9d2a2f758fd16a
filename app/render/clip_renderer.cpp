#include "clip_renderer.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "compose.h"
#include "fxaa.h"
#include "gl.h"
#include "headmotion/table.h"
#include "renderer.h"

namespace headmotion::render {

long clipFrames(double t0, double t1, int fps) { return std::max(1L, long(std::llround((t1 - t0) * double(fps)))); }

bool isVideoFile(const std::string& out) {
    std::string ext = std::filesystem::path(out).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".mp4";
}

Signal audioPart(const Signal& audio, double t0, double t1) {
    Signal part;
    part.rate = audio.rate;
    part.channels = audio.channels;
    const std::size_t channels = std::size_t(std::max(0, audio.channels));
    const long from = std::llround(t0 * audio.rate);
    const long count = std::max(0L, long(std::llround((t1 - t0) * audio.rate)));
    part.samples.assign(std::size_t(count) * channels, 0.0f);
    for (long k = std::max(0L, -from); k < count && std::size_t(from + k) < audio.frames(); ++k)
        std::copy_n(&audio.samples[std::size_t(from + k) * channels], channels, &part.samples[std::size_t(k) * channels]);
    return part;
}

double gridLodRatio(const HeadModel& model, int heads, int width, int height) {
    const Viewport cell = gridLayout(std::max(1, heads), width, height).front();
    return lodRatioForHeight(headPixelHeight(model, frameHead(model.headBounds, float(cell.width) / float(cell.height)), cell.height));
}

struct ClipRenderer::Gl {
    HeadRenderer renderer;
    OffscreenTarget target;
    Gl(const HeadModel& model, const ClipSettings& s)
        : renderer(model, shaderDirectory()), target(s.width, s.height, s.aa == AntiAliasing::kMsaa ? s.msaa : 0) {}
};

namespace {

// settings with aa resolved for the current GL context, and the log line saying so.
ClipSettings resolved(ClipSettings s, std::string& line) {
    const std::string gl = glRenderer();
    const AntiAliasing asked = s.aa;
    s.aa = resolveAntiAliasing(asked, gl);
    line = antiAliasingLine(asked, s.aa, s.msaa, gl);
    return s;
}

}  // namespace

ClipRenderer::ClipRenderer(HeadModel model, const ClipSettings& settings)
    : model_(std::move(model)), settings_(resolved(settings, aaLine_)), gl_(std::make_unique<Gl>(model_, settings_)) {}

ClipRenderer::~ClipRenderer() = default;

ClipStats ClipRenderer::render(const Clip& clip, const std::string& out, const std::function<void(const ClipProgress&)>& progress) {
    const int width = settings_.width, height = settings_.height, fps = settings_.fps;
    const long frames = clipFrames(clip.t0, clip.t1, fps);
    const std::vector<Viewport> cells = gridLayout(int(clip.heads.size()), width, height);
    std::vector<HeadInstance> heads(clip.heads.size());
    for (std::size_t h = 0; h < heads.size(); ++h) {
        heads[h].viewport = cells[h];
        heads[h].camera = frameHead(model_.headBounds, float(cells[h].width) / float(cells[h].height));
        heads[h].clear = false;  // the target is cleared whole
        heads[h].cullBackFaces = settings_.cullBackFaces;
    }

    ClipStats stats;
    std::unique_ptr<VideoWriter> video;
    if (isVideoFile(out)) {
        const Signal sound = clip.audio ? audioPart(*clip.audio, clip.t0, clip.t1) : Signal{};
        VideoSettings vs;
        vs.width = width;
        vs.height = height;
        vs.fps = fps;
        vs.preset = settings_.preset;
        video = std::make_unique<VideoWriter>(out, vs, clip.audio ? &sound : nullptr);
        stats.video = true;
    } else {
        ensureDirectory(out);
    }

    using Clock = std::chrono::steady_clock;
    auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    const auto start = Clock::now();
    const long firstJawFrame = std::llround(clip.t0 * double(fps));
    const int labelScale = cells.empty() ? 2 : std::max(2, std::min(4, cells.front().height / 110));
    std::vector<uint8_t> rgba;
    std::vector<Viewport> regions(heads.size()), previousRegions, headBoxes(heads.size());
    const BlinkSchedule blinks(settings_.blinks, clip.t1 + 1.0);
    auto drawLabels = [&](std::vector<uint8_t>& image) {
        if (settings_.labels)
            for (std::size_t h = 0; h < heads.size(); ++h)
                drawLabel(image, width, height, cells[h].x + 4 * labelScale, cells[h].y + 4 * labelScale, clip.heads[h].name, labelScale);
    };
    // With resolveBoxes everything outside the heads' boxes is the same in every frame: the
    // background with its separators and labels, made once. Each frame puts it back where the
    // previous frame's boxes were, reads back only this frame's boxes and draws the labels again
    // (they may overlap a box); the encoder converts only those boxes to yuv420p. That saves
    // the full clear, read-back, flip and conversion of a mostly unchanged 720p frame.
    std::vector<uint8_t> background;
    if (settings_.resolveBoxes) {
        gl_->target.begin(heads.empty() ? HeadInstance{}.background : heads.front().background);
        gl_->target.finish(background, {});
        drawSeparators(background, width, height, cells);
        drawLabels(background);
        rgba = background;
    }
    std::vector<PixelRect> changed;
    for (long k = 0; k < frames; ++k) {
        const double t = clip.t0 + double(k) / double(fps);
        float jaw = 0.0f;
        if (clip.jaw && !clip.jaw->empty())
            jaw = (*clip.jaw)[std::size_t(std::clamp(firstJawFrame + k, 0L, long(clip.jaw->size()) - 1))];
        // On the take's frame grid, like the jaw: clips of one segment blink at the same frames.
        const float blink = blinks.closure(double(firstJawFrame + k) / double(fps));
        for (std::size_t h = 0; h < heads.size(); ++h) {
            heads[h].pose.rotvec = clip.heads[h].sample(t) * settings_.gain;
            heads[h].pose.jawOpen = jaw;
            heads[h].pose.blink = blink;
            headBoxes[h] = headScreenRect(model_, heads[h].camera, heads[h].pose.rotvec, cells[h]);
            regions[h] = settings_.resolveBoxes ? headBoxes[h] : cells[h];
        }
        const auto t0 = Clock::now();
        gl_->target.begin(heads.empty() ? HeadInstance{}.background : heads.front().background);
        gl_->renderer.draw(heads, height);
        glFinish();
        const auto t1 = Clock::now();
        if (settings_.resolveBoxes) {
            for (const Viewport& r : previousRegions)
                for (int y = std::max(0, r.y); y < std::min(height, r.y + r.height); ++y) {
                    const std::size_t at = (std::size_t(y) * width + std::size_t(std::max(0, r.x))) * 4;
                    const int w = std::min(width, r.x + r.width) - std::max(0, r.x);
                    if (w > 0) std::copy_n(&background[at], std::size_t(w) * 4, &rgba[at]);
                }
            gl_->target.finishRegions(rgba, regions);
        } else {
            gl_->target.finish(rgba);
        }
        const auto tRead = Clock::now();
        // The filter runs on the heads' boxes whichever regions were read back, so reading back
        // boxes or whole frames gives the same pictures; two threads, as llvmpipe's wait now.
        if (settings_.aa == AntiAliasing::kFxaa) {
            std::vector<FxaaBox> boxes;
            for (const Viewport& r : headBoxes) boxes.push_back({r.x, r.y, r.width, r.height});
            FxaaOptions options;
            options.threads = 2;
            fxaa(rgba, width, height, boxes, options);
        }
        const auto t2 = Clock::now();
        if (!settings_.resolveBoxes) drawSeparators(rgba, width, height, cells);
        drawLabels(rgba);
        const auto t3 = Clock::now();
        if (video) {
            if (settings_.resolveBoxes) {
                // This frame's boxes; the encoder adds the previous frame's itself.
                changed.clear();
                for (const Viewport& r : regions) changed.push_back({r.x, r.y, r.width, r.height});
                video->addFrame(rgba, changed);
            } else {
                video->addFrame(rgba);
            }
        } else {
            char name[32];
            std::snprintf(name, sizeof name, "/frame_%05ld.png", k);
            writePng(out + name, width, height, rgba);
        }
        const auto t4 = Clock::now();
        previousRegions = regions;
        stats.drawSeconds += seconds(t0, t1);
        stats.readSeconds += seconds(t1, tRead);
        stats.filterSeconds += seconds(tRead, t2);
        stats.labelSeconds += seconds(t2, t3);
        stats.writeSeconds += seconds(t3, t4);
        stats.frames = k + 1;
        if (progress && ((k + 1) % std::max(1L, settings_.progressEvery) == 0 || k + 1 == frames))
            progress({k + 1, frames, seconds(start, Clock::now())});
    }
    if (video) {
        video->finish();
        stats.encoder = video->stats();
    }
    stats.seconds = seconds(start, Clock::now());
    return stats;
}

}  // namespace headmotion::render
