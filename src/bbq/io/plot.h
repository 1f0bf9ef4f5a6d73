// PNG plots through gnuplot (Debian's gnuplot-nox, pngcairo terminal). A plot is a gnuplot
// script plus named data blocks; Render writes them next to the PNG and runs gnuplot once.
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

// Writes DIR/<stem>.gp and the data files, runs gnuplot in DIR to produce DIR/<stem>.png.
// The script must `set output '<stem>.png'` itself. Throws std::runtime_error on failure.
void RenderPlot(const std::string& dir, const std::string& stem, const std::string& script,
                const std::vector<PlotData>& data);

}  // namespace bbq
