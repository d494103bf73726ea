// The tools' shared output module (myxo/output.hpp): CSV fields, numbers, atomic writes, gnuplot.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "myxo/output.hpp"
#include "support/test_support.hpp"

using namespace myxo;
namespace fs = std::filesystem;

namespace {

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream b;
  b << in.rdbuf();
  return b.str();
}

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  return out;
}

}  // namespace

TEST_CASE("csv_field: quoted only when needed, inner quotes doubled, line breaks made spaces") {
  CHECK(output::csv_field("") == "");
  CHECK(output::csv_field("complete") == "complete");
  CHECK(output::csv_field("a,b") == "\"a,b\"");
  CHECK(output::csv_field("say \"hi\"") == "\"say \"\"hi\"\"\"");
  CHECK(output::csv_field("two\nlines") == "\"two lines\"");
  CHECK(output::csv_field("carriage\rreturn") == "\"carriage return\"");
  CHECK(output::csv_field("crlf\r\n") == "\"crlf  \"");
}

TEST_CASE("number: significant digits, nan for non-finite values") {
  CHECK(output::number(0.1) == "0.1");
  CHECK(output::number(1.0 / 3) == "0.3333333333");
  CHECK(output::number(1.0 / 3, 6) == "0.333333");
  CHECK(output::number(2.5e-13, 6) == "2.5e-13");
  CHECK(output::number(std::numeric_limits<double>::quiet_NaN()) == "nan");
  CHECK(output::number(std::numeric_limits<double>::infinity()) == "nan");
  CHECK(output::number(-std::numeric_limits<double>::infinity(), 6) == "nan");
}

TEST_CASE("write_file_atomic: writes, replaces the old file, leaves no temporary file") {
  const test::Scratch tmp("myxo_test_output_");
  const std::string path = tmp("table.csv");
  output::write_file_atomic(path, "old\n");
  CHECK(read(path) == "old\n");
  output::write_file_atomic(path, "new,longer\r\ntext\n");
  CHECK(read(path) == "new,longer\r\ntext\n");
  CHECK(names_in(tmp.dir) == std::vector<std::string>{"table.csv"});
  output::write_file_atomic(path, "");  // an empty file is a file
  CHECK(fs::exists(path));
  CHECK(fs::file_size(path) == 0);
  CHECK(names_in(tmp.dir) == std::vector<std::string>{"table.csv"});
}

TEST_CASE("write_file_atomic: a missing folder throws one line naming the file") {
  const test::Scratch tmp("myxo_test_output_");
  const std::string path = tmp("no/such/folder/table.csv");
  std::string msg;
  try {
    output::write_file_atomic(path, "text\n");
  } catch (const std::runtime_error& e) {
    msg = e.what();
  }
  REQUIRE(!msg.empty());
  CHECK(msg.rfind(path + ": cannot write", 0) == 0);
  CHECK(msg.find('\n') == std::string::npos);
  CHECK(!fs::exists(path));
  CHECK(names_in(tmp.dir).empty());
}

TEST_CASE("write_file_atomic: a failed rename keeps the old target and removes the temporary file") {
  const test::Scratch tmp("myxo_test_output_");
  const std::string path = tmp("a_folder");
  fs::create_directories(fs::path(path) / "inside");  // a non-empty folder cannot be replaced by a file
  const std::string want = path + ": cannot write";
  CHECK_THROWS_WITH_AS(output::write_file_atomic(path, "text\n"), doctest::Contains(want.c_str()),
                       std::runtime_error);
  CHECK(fs::is_directory(fs::path(path) / "inside"));
  CHECK(names_in(tmp.dir) == std::vector<std::string>{"a_folder"});
}

TEST_CASE("gnuplot_quote: a double-quoted literal with quotes and backslashes escaped") {
  CHECK(output::gnuplot_quote("plain") == "\"plain\"");
  CHECK(output::gnuplot_quote("a \"b\" c\\d") == "\"a \\\"b\\\" c\\\\d\"");
}

TEST_CASE("find_gnuplot: searched on PATH only") {
  const test::Scratch tmp("myxo_test_output_");
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  ::setenv("PATH", tmp.dir.c_str(), 1);
  CHECK(output::find_gnuplot().empty());
  CHECK(!output::gnuplot_available());
  CHECK_THROWS_WITH_AS(output::run_gnuplot("", tmp("x.png")), doctest::Contains("gnuplot not found"),
                       std::runtime_error);
  const std::string fake = tmp("gnuplot");
  std::ofstream(fake) << "#!/bin/sh\nexit 0\n";
  fs::permissions(fake, fs::perms::owner_all);
  CHECK(output::find_gnuplot() == fake);
  ::setenv("PATH", saved.c_str(), 1);
}

// A fake gnuplot's first lines (shell builtins only: PATH is the scratch folder): $out is the
// file the script's "set output" names.
const char* const kReadOutput =
    "#!/bin/sh\nwhile IFS= read -r line; do case \"$line\" in \"set output \"*) out=${line#set output \\\"}; "
    "out=${out%\\\"};; esac; done < \"$1\"\n";

TEST_CASE("run_gnuplot: a PNG that gnuplot leaves incomplete with exit 0 (a full disk) is an error, and removed") {
  const test::Scratch tmp("myxo_test_output_");
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  const std::string fake = tmp("gnuplot");
  // Writes the first 20 bytes of a PNG (signature, IHDR, no IEND) to the file the script names, exits 0.
  std::ofstream(fake) << kReadOutput <<
                         "printf '\\211PNG\\r\\n\\032\\n\\000\\000\\000\\015IHDR\\000\\000\\001\\000' > \"$out\"\nexit 0\n";
  fs::permissions(fake, fs::perms::owner_all);
  ::setenv("PATH", tmp.dir.c_str(), 1);
  const std::string png = tmp("plot.png");
  const std::string script = "set terminal png\nset output " + output::gnuplot_quote(png) + "\nplot x\n";
  std::string what;
  try {
    output::run_gnuplot(script, png);
  } catch (const std::runtime_error& e) {
    what = e.what();
  }
  CHECK(what.rfind(png + ": gnuplot exited 0 but wrote no complete PNG (20 bytes)", 0) == 0);
  CHECK_FALSE(fs::exists(png));
  // The same fake, writing a whole (1x1) PNG: accepted.
  std::ofstream(fake) << kReadOutput <<
                         "printf '\\211PNG\\r\\n\\032\\n' > \"$out\"\n"
                         "printf '\\000\\000\\000\\000IEND\\256\\102\\140\\202' >> \"$out\"\nexit 0\n";
  CHECK_NOTHROW(output::run_gnuplot(script, png));
  CHECK(fs::file_size(png) == 20);
  ::setenv("PATH", saved.c_str(), 1);
}
