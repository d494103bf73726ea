#pragma once
// Checks of scenario values: one key's value against its range (read time, user units), and
// the constraints between keys (after all keys are read, SI). Private to the scenario library.
#include <string>
#include <string_view>

#include "schema.hpp"

namespace myxo::check {

// Throws ScenarioError "<origin>: <key>: <problem>; allowed: <allowed>" on one line.
[[noreturn]] void fail(const std::string& origin, std::string_view key, const std::string& problem,
                       std::string_view allowed_text);
// A key's value in user units (numbers) against its range and choices.
void value(const schema::SKey& k, const KeyValue& user_value, const std::string& origin);
// Every key's stored SI value against its range (for a Scenario edited in code), then the
// constraints between keys.
void all(const Scenario& s, const std::string& origin);
// The constraints between keys, SI.
void cross_keys(const Scenario& s, const std::string& origin);

}  // namespace myxo::check
