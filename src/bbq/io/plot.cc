#include "bbq/io/plot.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "bbq/io/atomic_file.h"
#include "bbq/io/errors.h"
#include "bbq/io/process.h"
#include "bbq/io/run_folder.h"

namespace bbq {

void RenderPlot(const std::string& dir, const std::string& stem, const std::string& script,
                const std::vector<PlotData>& data, const std::string& ext) {
  namespace fs = std::filesystem;
  if (ext != "png" && ext != "svg") throw std::logic_error("RenderPlot(" + stem + "): ext " + ext);
  const std::string set_output = "set output '" + stem + "." + ext + "'\n";
  const size_t at = script.find(set_output);
  if (at == std::string::npos || script.find(set_output, at + 1) != std::string::npos)
    throw std::logic_error("RenderPlot(" + stem + "): the script must contain \"" +
                           set_output.substr(0, set_output.size() - 1) + "\" once");
  EnsureFolder(dir);
  for (const PlotData& d : data) {
    AtomicFile f(fs::path(dir) / (d.name + ".dat"));
    std::ostream& o = f.stream();
    const char* sep = d.csv ? "," : " ";
    if (!d.csv) o << "# ";
    for (size_t i = 0; i < d.columns.size(); ++i) o << (i ? sep : "") << d.columns[i];
    o << "\n";
    o.precision(9);
    for (const auto& row : d.rows) {
      for (size_t i = 0; i < row.size(); ++i) o << (i ? sep : "") << row[i];
      o << "\n";
    }
    f.Commit();
  }
  const fs::path gp = fs::path(dir) / (stem + ".gp");
  WriteFileAtomic(gp, script);
  // gnuplot runs in `dir` (the script and its data are named relative to it) and reads the
  // script from stdin with the output redirected to a temporary PNG, renamed when complete.
  AtomicOutput png(fs::path(dir) / (stem + "." + ext));
  AtomicOutput log(fs::path(dir) / (stem + ".gp.log"));
  std::string run = script;
  run.replace(at, set_output.size(), "set output '" + png.temp().filename().string() + "'\n");
  ProcessOptions options;
  options.cwd = dir;
  options.stdin_pipe = true;
  options.err = Redirect::File(log.temp().string());
  Process gnuplot({"gnuplot"}, options);
  const bool fed = gnuplot.Write(run.data(), run.size());
  const int status = gnuplot.Wait();
  if (status != 0 || !fed)
    throw std::runtime_error("gnuplot failed on " + gp.string() + " (exit status " +
                             std::to_string(status) + "): " + LogHead(log.temp()));
  png.Commit();
}

}  // namespace bbq
