#include "key_events.h"

#include <algorithm>

#include "app_state.h"

namespace headmotion::gui {

void KeyEvents::push(const KeyEvent& e) {
    if (queue_.size() >= kMax) queue_.erase(queue_.begin());
    queue_.push_back(e);
}

void HeldReleases::pressed(int key) { pressedThisFrame_.push_back(key); }

bool HeldReleases::hold(const Release& r) {
    if (std::find(pressedThisFrame_.begin(), pressedThisFrame_.end(), r.key) == pressedThisFrame_.end()) return false;
    held_.push_back(r);
    return true;
}

std::vector<HeldReleases::Release> HeldReleases::frameDone() {
    pressedThisFrame_.clear();
    std::vector<Release> out;
    out.swap(held_);
    return out;
}

const std::vector<InputHelp>& inputHelp() {
    static const std::vector<InputHelp> help = {
        {"Space", "play / pause"},
        {"Left / Right", "seek 1 s back / ahead (Shift: 5 s); held down, they repeat"},
        {"L", "loop the timeline's selection (on / off)"},
        {"F1, ?, H", "this help (Esc closes it)"},
        {"click on the timeline", "seek there"},
        {"drag on the timeline", "select a stretch to loop"},
        {"drag on the heads", "orbit the view"},
        {"right- or middle-drag, Shift+drag", "pan"},
        {"wheel over the heads", "zoom"},
        {"\"frame head\"", "the head framed from the front again"},
        {"drop a .wav and a .bvh", "run the experiment on them (one of the two fills its field)"},
        {"drop a folder", "open the experiment (or run the take pair it holds)"},
        {"drop a motion CSV", "one more head"},
    };
    return help;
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
        if (app.live && e.key != Key::Help && e.key != Key::Escape) continue;  // live: nothing to play or seek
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
        case Key::Help:
            if (press) app.showHelp = !app.showHelp;
            break;
        case Key::Escape:
            app.showHelp = false;
            break;
        }
    }
}

}  // namespace headmotion::gui
