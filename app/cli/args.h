// Command-line parsing for the headmotion subcommands: each command declares its options with a
// one-line help each; anything else is a usage error (exit 1).
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace headmotion::cli {

struct OptionSpec {
    std::string name;        // without the leading "--"
    std::string valueName;   // empty for a flag
    std::string help;
    bool repeatable = false;
};

struct CommandSpec {
    std::string name;
    std::string summary;
    std::vector<OptionSpec> options;
};

class Args {
public:
    // Throws UsageError for unknown options, missing values, repeated single options.
    Args(const CommandSpec& spec, const std::vector<std::string>& argv);

    bool help() const { return help_; }
    bool has(const std::string& name) const { return values_.count(name) > 0; }
    // The value of --name; UsageError "missing --name" when absent and no fallback given.
    std::string get(const std::string& name) const;
    std::string get(const std::string& name, const std::string& fallback) const;
    std::vector<std::string> all(const std::string& name) const;
    double number(const std::string& name, double fallback) const;
    long integer(const std::string& name, long fallback) const;

private:
    const CommandSpec& spec_;
    std::map<std::string, std::vector<std::string>> values_;
    bool help_ = false;
};

std::string usageText(const CommandSpec& spec);

// --size "WIDTHxHEIGHT" of a picture or video: both sides in [minSide, 8192], even when a video
// encoder needs it (yuv420p). UsageError "headmotion <command>: --size needs ..." otherwise.
void parseFrameSize(const std::string& command, const std::string& text, int minSide, bool even, int& width, int& height);

// A comma-separated option value ("mfcc,cccae_pf") as its items, empty items dropped; and back.
std::vector<std::string> splitList(const std::string& text);
std::string joinList(const std::vector<std::string>& items, const std::string& separator = ",");

}  // namespace headmotion::cli
