#include "input_text.hpp"

#include <fstream>
#include <sstream>

#include "myxo/input_file.hpp"
#include "myxo/scenario.hpp"

namespace myxo::input_text {

std::string read_file(const std::string& path) {
  const std::string problem = input_file::problem(path, kMaxScenarioBytes);
  if (!problem.empty()) throw ScenarioError(path + ": " + problem);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open file");
  std::string text;
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {  // bounded even if the file grows meanwhile
    text.append(buf, static_cast<size_t>(in.gcount()));
    if (text.size() > kMaxScenarioBytes)
      throw ScenarioError(path + ": more than " + std::to_string(kMaxScenarioBytes) + " bytes; allowed: at most " +
                          std::to_string(kMaxScenarioBytes) + " bytes");
  }
  return text;
}

void check_nesting(const std::string& text, const std::string& origin) {
  enum class In { Code, Basic, Literal, MultiBasic, MultiLiteral, Comment };
  In in = In::Code;
  int line = 1, on_line = 0, depth = 0;
  const std::string limit = std::to_string(kMaxNesting);
  auto fail = [&](const std::string& what) {
    throw ScenarioError(origin + ":" + std::to_string(line) + ": " + what + "; allowed: at most " + limit +
                        " (no scenario key is nested deeper than two)");
  };
  const size_t n = text.size();
  for (size_t i = 0; i < n; ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      on_line = 0;
      if (in == In::Comment || in == In::Basic || in == In::Literal) in = In::Code;
      continue;
    }
    switch (in) {
      case In::Comment:
        break;
      case In::Basic:
        if (c == '\\') ++i;
        else if (c == '"') in = In::Code;
        break;
      case In::Literal:
        if (c == '\'') in = In::Code;
        break;
      case In::MultiBasic:
        if (c == '\\') ++i;
        else if (text.compare(i, 3, "\"\"\"") == 0) in = In::Code, i += 2;
        break;
      case In::MultiLiteral:
        if (text.compare(i, 3, "'''") == 0) in = In::Code, i += 2;
        break;
      case In::Code:
        if (c == '#') {
          in = In::Comment;
        } else if (c == '"') {
          if (text.compare(i, 3, "\"\"\"") == 0) in = In::MultiBasic, i += 2;
          else in = In::Basic;
        } else if (c == '\'') {
          if (text.compare(i, 3, "'''") == 0) in = In::MultiLiteral, i += 2;
          else in = In::Literal;
        } else if (c == '.' || c == '[' || c == '{') {
          if (++on_line > kMaxNesting) fail("more than " + limit + " dots and brackets outside strings on one line");
          if (c != '.' && ++depth > kMaxNesting) fail("brackets nested deeper than " + limit);
        } else if ((c == ']' || c == '}') && depth > 0) {
          --depth;
        }
        break;
    }
  }
}

}  // namespace myxo::input_text
