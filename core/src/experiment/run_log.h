// The log of a run being written, shared by the experiment and the k-fold runner: each line
// goes to the run's log.txt, flushed at once so a killed run keeps what it did, and to the
// caller's callback.
#pragma once
#include <fstream>
#include <functional>
#include <string>

namespace headmotion {

class RunLog {
public:
    void open(const std::string& path) { file_.open(path); }
    void close() { file_.close(); }
    void line(const std::string& text, const std::function<void(const std::string&)>& callback) {
        if (file_) {
            file_ << text << "\n";
            file_.flush();
        }
        if (callback) callback(text);
    }

private:
    std::ofstream file_;
};

}  // namespace headmotion
