#pragma once
// What the tools (analyze, sweep, precision) share to write their outputs: CSV fields, numbers,
// files replaced atomically, and gnuplot (found on PATH, its string literals, running a script).
#include <string>

namespace myxo::output {

// One CSV field: as is, unless it holds ',' '"' '\n' or '\r'; then in double quotes with inner
// quotes doubled, and '\n' and '\r' turned into spaces (so that a record stays on one line:
// the readers of these tables split on lines).
std::string csv_field(const std::string& s);

// A number with `significant` digits (printf "%.*g"), "nan" for NaN and infinities.
std::string number(double v, int significant = 10);

// Writes `text` to `path` atomically: into a new temporary file in the same folder, every write
// and the close checked, then renamed over `path`. Readers see the old file or the new one,
// never a part; on failure the temporary file is removed and `path` is left as it was.
// Throws std::runtime_error with one line naming `path` (and the system's reason).
void write_file_atomic(const std::string& path, const std::string& text);

// The gnuplot executable: the first regular, executable `gnuplot` in a folder of $PATH; "" if none.
std::string find_gnuplot();
bool gnuplot_available();

// A double-quoted gnuplot string literal ('"' and '\' escaped).
std::string gnuplot_quote(const std::string& s);

// Runs gnuplot on a script (saved as png_path + ".gp", gnuplot's messages in png_path + ".log";
// the script sets its own terminal and output). Throws std::runtime_error("gnuplot not found ...")
// if gnuplot is not on PATH, or if it fails.
void run_gnuplot(const std::string& script_text, const std::string& png_path);

}  // namespace myxo::output
