#pragma once
// A program run as a user would from a shell: its exit status and what it
// printed (stdout and stderr together).

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace isoray::test {

struct CommandRun {
    int status = -1;  // the exit status, or 128 + the signal
    std::string out;
};

// Runs `program` (quoted) with `args` (as the shell splits them), in the
// folder `cwd` when given.
inline CommandRun run_command(const std::string& program, const std::string& args,
                              const std::string& cwd = "") {
    const std::string cmd =
        (cwd.empty() ? "" : "cd '" + cwd + "' && ") + "'" + program + "' " + args + " 2>&1";
    CommandRun r;
    FILE* p = ::popen(cmd.c_str(), "r");
    if (p == nullptr) return r;
    std::array<char, 4096> buf{};
    std::size_t n = 0;
    while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
    const int w = ::pclose(p);
    r.status = WIFEXITED(w) ? WEXITSTATUS(w) : 128 + WTERMSIG(w);
    return r;
}

}  // namespace isoray::test
