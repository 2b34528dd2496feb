#pragma once
// `isoray score` and `isoray compare`: mesh quality scoring and method
// comparison (engine/quality/score_quality.h, engine/quality/compare_methods.h).
//
//   isoray score MESH [--in VOLUME [raw options]] [--iso V] [--json FILE]
//                     [--no-self-intersections] [--threads N]
//   isoray compare --in VOLUME [raw options] [--iso V]
//                  [--tolerances 0.1,0.25,0.5,1] --report DIR
//                  [--no-self-intersections] [--threads N]
//
// Exit codes (mapped by main from the exceptions the callbacks let through):
//   0  success
//   1  bad data or I/O failure (isoray::InvalidInput, isoray::IoError)
//   2  usage error (isoray::UsageError, CLI11 parse errors)

#include <CLI/CLI.hpp>

namespace isoray::cli {

//! Registers the `score` and `compare` subcommands on `app`. Each runs from
//! its CLI11 callback, after parsing; exceptions propagate out of
//! `app.parse` to main, which maps them to the exit codes above.
void add_score_commands(CLI::App& app);

}  // namespace isoray::cli
