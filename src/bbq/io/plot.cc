#include "bbq/io/plot.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace bbq {

void RenderPlot(const std::string& dir, const std::string& stem, const std::string& script,
                const std::vector<PlotData>& data) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  for (const PlotData& d : data) {
    std::ofstream f(fs::path(dir) / (d.name + ".dat"));
    const char* sep = d.csv ? "," : " ";
    if (!d.csv) f << "# ";
    for (size_t i = 0; i < d.columns.size(); ++i) f << (i ? sep : "") << d.columns[i];
    f << "\n";
    f.precision(9);
    for (const auto& row : d.rows) {
      for (size_t i = 0; i < row.size(); ++i) f << (i ? sep : "") << row[i];
      f << "\n";
    }
  }
  const fs::path gp = fs::path(dir) / (stem + ".gp");
  {
    std::ofstream f(gp);
    f << script;
  }
  const std::string cmd = "cd '" + dir + "' && gnuplot '" + stem + ".gp' 2> '" + stem + ".gp.log'";
  if (std::system(cmd.c_str()) != 0)
    throw std::runtime_error("gnuplot failed on " + gp.string() + " (see " + stem + ".gp.log)");
}

}  // namespace bbq
