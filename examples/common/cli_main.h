#pragma once
// The example apps' main: parse with CLI11, run, and turn errors into
// messages and exit codes (2: bad usage, 1: bad data or a failure).

#include <CLI/CLI.hpp>
#include <exception>
#include <functional>
#include <iostream>
#include <string>

#include "engine/exceptions.h"

namespace examples {

inline int cli_main(const std::string& program, CLI::App& app, int argc, char** argv,
                    const std::function<int()>& run) {
    try {
        try {
            app.parse(argc, argv);
        } catch (const CLI::ParseError& e) {
            if (e.get_exit_code() == 0) return app.exit(e);
            std::cerr << program << ": " << e.what() << " (see --help)\n";
            return 2;
        }
        return run();
    } catch (const isoray::UsageError& e) {
        std::cerr << program << ": " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << program << ": " << e.what() << "\n";
        return 1;
    }
}

}  // namespace examples
