#pragma once
// `myxo produce` and `myxo gallery`: their CLI11 setup and actions (tools/produce*.cpp,
// tools/gallery*.cpp do the work).
#include <CLI/CLI.hpp>

namespace myxo::cli {

// Adds the two subcommands to `app`. When argv names one of them, parses the command line and
// runs it, returning its exit code (0 done, 1 a movie failed or an error, 2 bad input, 130/143
// after a signal); otherwise returns -1 and leaves parsing to the caller.
int produce_commands(CLI::App& app, int argc, char** argv);

}  // namespace myxo::cli
