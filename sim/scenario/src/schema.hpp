#pragma once
// The scenario schema: the core's keys (schema.cpp) and every force law's (force_law.hpp), each
// written once as a Key<Scenario>. Private to the scenario library.
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "myxo/keys.hpp"
#include "myxo/scenario.hpp"

namespace myxo::schema {

using SKey = Key<Scenario>;

// Frames of one run at most (output.duration / output.frame_interval): 1e6 frames of 500 cells
// are ~100 GB of trajectory already.
constexpr double kMaxFrames = 1e6;

// Core keys then the laws' keys, in reading order.
const std::vector<SKey>& keys();
const SKey* find(std::string_view path);
bool is_table_name(std::string_view name);
// The allowed text of a key ("" for an unknown one).
std::string allowed(std::string_view path);
// The Scenario every file starts from (thesis Chapter 2, Table 2.1 and 2.3).
Scenario defaults();
// After every given key is stored: what the core derives from several keys (domain side from
// density, default side, init.file resolved against base_dir), then each force law's
// conversion. Throws KeyError.
void finish(Scenario& s, const std::set<std::string>& given, const std::string& base_dir);

}  // namespace myxo::schema
