#pragma once
// Scenario text before toml++ sees it: the file read only if it is a regular file of at most
// kMaxScenarioBytes, and a cheap scan that refuses keys or brackets nested deep enough to
// exhaust toml++'s recursion (a line "a.a.a...a = 1" 50,000 deep crashes the parser). Private
// to the scenario library.
#include <cstddef>
#include <string>

namespace myxo::input_text {

constexpr std::size_t kMaxScenarioBytes = 1 << 20;  // 1 MiB: the shipped scenarios are < 4 kB
constexpr int kMaxNesting = 64;  // dots and brackets outside strings on one line; bracket depth

// The file's text. Throws ScenarioError "<path>: <problem>" for a missing file, a directory, a
// device, a FIFO or a file over kMaxScenarioBytes.
std::string read_file(const std::string& path);
// Throws ScenarioError "<origin>:<line>: ..." when a line holds more than kMaxNesting dots and
// brackets outside strings and comments, or brackets open deeper than kMaxNesting.
void check_nesting(const std::string& text, const std::string& origin);

}  // namespace myxo::input_text
