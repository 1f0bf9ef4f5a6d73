// Plots through gnuplot (Debian's gnuplot-nox): PNG (pngcairo terminal) or SVG (svg terminal,
// for pages that inline them). A plot is a gnuplot script plus named data blocks; Render
// writes them next to the image and runs gnuplot once
// (io/process.h: an argument vector, no shell). Every file is written atomically
// (io/atomic_file.h).
#pragma once

#include <string>
#include <vector>

namespace bbq {

struct PlotData {
  std::string name;                       // file stem, referenced in the script as '<name>.dat'
  std::vector<std::string> columns;       // header (written as a comment)
  std::vector<std::vector<double>> rows;  // one vector per row
  bool csv = false;  // comma-separated with a plain header row (for `set datafile columnheaders`)
};

// Writes DIR/<stem>.gp and the data files, runs gnuplot in DIR to produce DIR/<stem>.<ext>
// (`ext` "png" or "svg", matching the script's terminal). The script must contain the line
// `set output '<stem>.<ext>'` exactly once (gnuplot renders to
// a temporary name put in its place, renamed when complete) and name its data files relative
// to DIR; `stem` and the data names come from code, never from a user. Throws IoError if a
// file cannot be written or gnuplot cannot be started, std::runtime_error if gnuplot fails
// (with its first lines of stderr; no log file is left).
void RenderPlot(const std::string& dir, const std::string& stem, const std::string& script,
                const std::vector<PlotData>& data, const std::string& ext = "png");

}  // namespace bbq
