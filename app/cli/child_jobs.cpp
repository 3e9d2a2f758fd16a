// Worker processes: fork + execv of /proc/self/exe, poll() over their pipes.
#include "child_jobs.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "commands.h"

namespace headmotion::cli {
namespace {

constexpr const char* kProgressEnv = "HEADMOTION_CHILD_PROGRESS";

struct Running {
    std::size_t job = 0;
    pid_t pid = -1;
    int out = -1, err = -1;        // read ends; -1 once closed
    std::string outBuffer, errBuffer;
};

// The last non-empty line of `text`, lines ending at '\n' or '\r'.
std::string lastLineOf(const std::string& text) {
    std::size_t end = text.size();
    while (end > 0) {
        while (end > 0 && (text[end - 1] == '\n' || text[end - 1] == '\r')) --end;
        const std::size_t start = text.find_last_of("\r\n", end == 0 ? 0 : end - 1);
        const std::size_t from = start == std::string::npos ? 0 : start + 1;
        std::string line = text.substr(from, end - from);
        // A terminal's progress line starts with an erase sequence.
        if (line.rfind("\033[K", 0) == 0) line.erase(0, 3);
        if (!line.empty()) return line;
        end = from;
    }
    return "";
}

std::string jobLine(const std::vector<std::string>& args) {
    std::string s = "headmotion";
    for (const std::string& a : args) s += " " + a;
    return s;
}

pid_t spawn(const std::vector<std::string>& args, const std::vector<std::pair<std::string, std::string>>& env, int& outFd, int& errFd) {
    int out[2], err[2];
    if (::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(err, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    std::vector<std::string> argv = {"headmotion"};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (std::string& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid == 0) {
        ::dup2(out[1], 1);
        ::dup2(err[1], 2);
        for (const auto& [name, value] : env) ::setenv(name.c_str(), value.c_str(), 1);
        ::execv("/proc/self/exe", cargv.data());
        std::fprintf(stderr, "error: cannot run /proc/self/exe: %s\n", std::strerror(errno));
        ::_exit(3);
    }
    ::close(out[1]);
    ::close(err[1]);
    outFd = out[0];
    errFd = err[0];
    return pid;
}

// Reads what is there; false at end of file (the fd is then closed).
bool drain(int& fd, std::string& buffer) {
    char chunk[4096];
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n > 0) {
        buffer.append(chunk, std::size_t(n));
        return true;
    }
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) return true;
    ::close(fd);
    fd = -1;
    return false;
}

void deliverLines(Running& r, const ChildEvents& events, bool all) {
    for (std::size_t nl; (nl = r.outBuffer.find('\n')) != std::string::npos || (all && !r.outBuffer.empty());) {
        const std::string line = r.outBuffer.substr(0, nl);
        r.outBuffer.erase(0, nl == std::string::npos ? std::string::npos : nl + 1);
        long done = 0, total = 0;
        char rest = 0;
        if (std::sscanf(line.c_str(), "progress %ld %ld%c", &done, &total, &rest) == 2) {
            if (events.progress) events.progress(r.job, done, total);
        } else if (events.line) {
            events.line(r.job, line);
        }
    }
}

}  // namespace

std::vector<ChildExit> runChildren(const std::vector<std::vector<std::string>>& jobs, int parallel, bool stopOnFailure, const ChildEvents& events,
                                   const std::vector<std::pair<std::string, std::string>>& env) {
    InterruptGuard interrupt;  // Ctrl-C ends the children; this process waits for them
    std::vector<ChildExit> exits(jobs.size());
    std::vector<Running> running;
    std::size_t next = 0;
    bool stopping = false;
    while (next < jobs.size() || !running.empty()) {
        while (!stopping && next < jobs.size() && int(running.size()) < std::max(1, parallel)) {
            Running r;
            r.job = next;
            r.pid = spawn(jobs[next], env, r.out, r.err);
            running.push_back(std::move(r));
            ++next;
        }
        if (stopping) next = jobs.size();
        std::vector<pollfd> fds;
        for (const Running& r : running) {
            fds.push_back({r.out, POLLIN, 0});
            fds.push_back({r.err, POLLIN, 0});
        }
        if (::poll(fds.data(), nfds_t(fds.size()), 200) < 0 && errno != EINTR) throw std::runtime_error(std::string("poll: ") + std::strerror(errno));
        for (std::size_t i = 0; i < running.size(); ++i) {
            Running& r = running[i];
            if (r.out >= 0 && (fds[2 * i].revents & (POLLIN | POLLHUP | POLLERR))) drain(r.out, r.outBuffer);
            if (r.err >= 0 && (fds[2 * i + 1].revents & (POLLIN | POLLHUP | POLLERR))) drain(r.err, r.errBuffer);
            deliverLines(r, events, r.out < 0);
            // Only the end of the buffered stderr matters (the last line).
            if (r.errBuffer.size() > 65536) r.errBuffer.erase(0, r.errBuffer.size() - 16384);
        }
        for (std::size_t i = 0; i < running.size();) {
            Running& r = running[i];
            if (r.out >= 0 || r.err >= 0) {
                ++i;
                continue;
            }
            int status = 0;
            while (::waitpid(r.pid, &status, 0) < 0 && errno == EINTR) {}
            ChildExit& e = exits[r.job];
            e.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
            e.lastLine = WIFEXITED(status) ? lastLineOf(r.errBuffer)
                                           : "error: worker process '" + jobLine(jobs[r.job]) + "' stopped by signal " + std::to_string(WTERMSIG(status)) +
                                                 " (" + ::strsignal(WTERMSIG(status)) + ")";
            if (events.exited) events.exited(r.job, e);
            if (e.code != 0 && stopOnFailure && !stopping) {
                stopping = true;
                for (const Running& other : running)
                    if (other.pid != r.pid) ::kill(other.pid, SIGTERM);
            }
            running.erase(running.begin() + long(i));
        }
    }
    return exits;
}

bool childProgressWanted() {
    static const bool wanted = std::getenv(kProgressEnv) != nullptr;
    return wanted;
}

void childProgress(long done, long total) {
    std::printf("progress %ld %ld\n", done, total);
    std::fflush(stdout);
}

std::vector<std::pair<std::string, std::string>> workerEnvironment() { return {{kProgressEnv, "1"}}; }

std::vector<std::string> optionsOf(const Args& args, const std::set<std::string>& drop) {
    std::vector<std::string> out;
    for (const OptionSpec& o : args.spec().options) {
        if (drop.count(o.name) || !args.has(o.name)) continue;
        for (const std::string& v : args.all(o.name)) out.push_back(o.valueName.empty() ? "--" + o.name : "--" + o.name + "=" + v);
    }
    return out;
}

int defaultJobs() { return std::max(1, int(std::thread::hardware_concurrency())); }

int jobsOption(const Args& args) { return int(args.integer("jobs", defaultJobs(), 1, 1024)); }

}  // namespace headmotion::cli
