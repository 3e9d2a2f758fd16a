#include "screenshot.h"

#include <cstdio>
#include <cstring>
#include <exception>

#include "gl.h"
#include "video_writer.h"

namespace headmotion::gui {

bool saveScreenshot(const std::string& path, int width, int height, const std::vector<LabelledViewport>& heads,
                    unsigned framebuffer, std::FILE* layout) {
    std::vector<uint8_t> bottomUp(std::size_t(width) * height * 4), rgba(bottomUp.size());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer);
    glReadBuffer(framebuffer ? GL_COLOR_ATTACHMENT0 : GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, bottomUp.data());
    const std::size_t row = std::size_t(width) * 4;
    for (int y = 0; y < height; ++y) std::memcpy(&rgba[std::size_t(y) * row], &bottomUp[std::size_t(height - 1 - y) * row], row);
    for (std::size_t i = 3; i < rgba.size(); i += 4) rgba[i] = 255;  // the window's alpha is not a picture's
    try {
        render::writePng(path, width, height, rgba);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "headmotion-gui: %s\n", e.what());
        return false;
    }
    for (const LabelledViewport& h : heads)
        std::fprintf(layout, "viewport %s %d %d %d %d\n", h.id.c_str(), h.viewport.x, h.viewport.y, h.viewport.width, h.viewport.height);
    std::fprintf(layout, "%s: %dx%d\n", path.c_str(), width, height);
    return true;
}

}  // namespace headmotion::gui
