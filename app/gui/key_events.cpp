#include "key_events.h"

#include "app_state.h"

namespace headmotion::gui {

void KeyEvents::push(const KeyEvent& e) {
    if (queue_.size() >= kMax) queue_.erase(queue_.begin());
    queue_.push_back(e);
}

std::vector<KeyEvent> KeyEvents::take() {
    std::vector<KeyEvent> events;
    events.swap(queue_);
    return events;
}

void applyKeys(AppState& app, const std::vector<KeyEvent>& events) {
    for (const KeyEvent& e : events) {
        if (e.action == KeyAction::Release) continue;
        const bool press = e.action == KeyAction::Press;
        const double step = e.shift ? 5.0 : 1.0;
        switch (e.key) {
        case Key::Space:
            if (press) app.clock->playing() ? app.clock->pause() : app.clock->play();
            break;
        case Key::Left:  // after a seek time() holds at the sought position, so presses add up
            app.clock->seek(app.clock->time() - step);
            break;
        case Key::Right:
            app.clock->seek(app.clock->time() + step);
            break;
        case Key::L:
            if (press) {
                app.loop = !app.loop;
                app.applyLoop();
            }
            break;
        }
    }
}

}  // namespace headmotion::gui
