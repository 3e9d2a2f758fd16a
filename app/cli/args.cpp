#include "args.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "headmotion/error.h"

namespace headmotion::cli {

Args::Args(const CommandSpec& spec, const std::vector<std::string>& argv) : spec_(spec) {
    for (size_t i = 0; i < argv.size(); ++i) {
        const std::string& a = argv[i];
        if (a == "--help" || a == "-h") {
            help_ = true;
            continue;
        }
        if (a.rfind("--", 0) != 0)
            throw UsageError("headmotion " + spec.name + ": unexpected argument '" + a + "' (see --help)");
        std::string name = a.substr(2), value;
        bool inlineValue = false;
        if (size_t eq = name.find('='); eq != std::string::npos) {
            value = name.substr(eq + 1);
            name = name.substr(0, eq);
            inlineValue = true;
        }
        const OptionSpec* opt = nullptr;
        for (const auto& o : spec.options)
            if (o.name == name) opt = &o;
        if (!opt) throw UsageError("headmotion " + spec.name + ": unknown option --" + name + " (see --help)");
        if (opt->valueName.empty()) {
            if (inlineValue) throw UsageError("headmotion " + spec.name + ": --" + name + " takes no value");
            value = "1";
        } else if (!inlineValue) {
            if (i + 1 >= argv.size()) throw UsageError("headmotion " + spec.name + ": --" + name + " needs a value " + opt->valueName);
            value = argv[++i];
        }
        auto& slot = values_[name];
        if (!slot.empty() && !opt->repeatable)
            throw UsageError("headmotion " + spec.name + ": --" + name + " given twice");
        slot.push_back(value);
    }
}

std::string Args::get(const std::string& name) const {
    auto it = values_.find(name);
    if (it == values_.end()) throw UsageError("headmotion " + spec_.name + ": missing --" + name + " (see --help)");
    return it->second.back();
}

std::string Args::get(const std::string& name, const std::string& fallback) const {
    auto it = values_.find(name);
    return it == values_.end() ? fallback : it->second.back();
}

std::vector<std::string> Args::all(const std::string& name) const {
    auto it = values_.find(name);
    return it == values_.end() ? std::vector<std::string>{} : it->second;
}

double Args::number(const std::string& name, double fallback) const {
    if (!has(name)) return fallback;
    const std::string s = get(name);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
        throw UsageError("headmotion " + spec_.name + ": --" + name + " needs a number, got '" + s + "'");
    return v;
}

long Args::integer(const std::string& name, long fallback) const {
    if (!has(name)) return fallback;
    const std::string s = get(name);
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || errno == ERANGE)
        throw UsageError("headmotion " + spec_.name + ": --" + name + " needs a whole number, got '" + s + "'");
    return v;
}

std::string usageText(const CommandSpec& spec) {
    std::ostringstream o;
    o << "usage: headmotion " << spec.name << " [options]\n\n" << spec.summary << "\n\noptions:\n";
    for (const auto& opt : spec.options) {
        std::string left = "  --" + opt.name + (opt.valueName.empty() ? "" : " " + opt.valueName);
        if (left.size() < 30) left.append(30 - left.size(), ' ');
        else left += "  ";
        o << left << opt.help << (opt.repeatable ? " (repeatable)" : "") << "\n";
    }
    o << "  --help                      this text\n";
    return o.str();
}

void parseFrameSize(const std::string& command, const std::string& text, int minSide, bool even, int& width, int& height) {
    char tail = 0;
    int w = 0, h = 0;
    const bool ok = std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) == 2 && w >= minSide && h >= minSide && w <= 8192 &&
                    h <= 8192 && (!even || (w % 2 == 0 && h % 2 == 0));
    if (!ok)
        throw UsageError("headmotion " + command + ": --size needs WIDTHxHEIGHT, " + (even ? "even numbers" : "numbers") + " from " +
                         std::to_string(minSide) + " to 8192, got '" + text + "'");
    width = w;
    height = h;
}

std::vector<std::string> splitList(const std::string& text) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t comma = std::min(text.find(',', start), text.size());
        if (comma > start) out.push_back(text.substr(start, comma - start));
        start = comma + 1;
    }
    return out;
}

std::string joinList(const std::vector<std::string>& items, const std::string& separator) {
    std::string s;
    for (const std::string& x : items) s += (s.empty() ? "" : separator) + x;
    return s;
}

}  // namespace headmotion::cli
