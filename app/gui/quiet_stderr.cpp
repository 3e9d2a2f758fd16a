#include "quiet_stderr.h"

#include <cstdio>

#include <fcntl.h>
#include <unistd.h>

#include "headmotion/error.h"

namespace headmotion::gui {

QuietStderr::QuietStderr() {
    if (libraryDiagnosticsWanted()) return;
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ < 0 || null < 0 || ::dup2(null, 2) < 0) {
        if (null >= 0) ::close(null);
        if (saved_ >= 0) ::close(saved_);
        saved_ = -1;
        return;
    }
    ::close(null);
}

QuietStderr::~QuietStderr() {
    if (saved_ < 0) return;
    std::fflush(stderr);
    ::dup2(saved_, 2);
    ::close(saved_);
}

}  // namespace headmotion::gui
