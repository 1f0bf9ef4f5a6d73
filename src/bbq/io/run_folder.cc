#include "bbq/io/run_folder.h"

#include <algorithm>
#include <system_error>

#include "bbq/io/atomic_file.h"
#include "bbq/io/errors.h"

namespace bbq {
namespace fs = std::filesystem;
namespace {

// The files of `names` (and their temporaries) that exist in `dir`, as regular files or links.
std::vector<fs::path> Owned(const fs::path& dir, const std::vector<std::string>& names) {
  std::vector<fs::path> found;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string file = it->path().filename().string();
    const fs::file_status st = it->symlink_status(ec);
    if (ec || !(fs::is_regular_file(st) || fs::is_symlink(st))) continue;
    for (const std::string& name : names)
      if (file == name || IsTemporaryOf(file, name)) {
        found.push_back(it->path());
        break;
      }
  }
  if (ec) throw IoError("cannot read folder " + dir.string() + ": " + ec.message());
  return found;
}

void Remove(const std::vector<fs::path>& files) {
  for (const fs::path& f : files) {
    std::error_code ec;
    fs::remove(f, ec);
    if (ec) throw IoError("cannot remove " + f.string() + ": " + ec.message());
  }
}

void RefuseAll(const std::vector<fs::path>& outputs, const std::vector<fs::path>& inputs) {
  for (const fs::path& o : outputs) RefuseInputAsOutput(o, inputs);
}

// A folder where an output file goes fails now, before the run, not when the file is written.
void RefuseFolders(const std::vector<fs::path>& outputs) {
  for (const fs::path& o : outputs) {
    std::error_code ec;
    if (fs::is_directory(fs::status(o, ec)))
      throw IoError("cannot write " + o.string() + ": " +
                    std::make_error_code(std::errc::is_a_directory).message());
  }
}

}  // namespace

const std::vector<std::string>& EpisodeFileNames() {
  static const std::vector<std::string> names = {
      "log.csv",        "summary.json", "trajectory.png",    "trajectory.gp",
      "grf.png",        "grf.gp",       "plan_traj.dat",     "plot_log.dat",
      "video.mp4",      "strip.png",    "trajectory.gp.log", "grf.gp.log",
      "estimate.png",   "estimate.gp",  "estimate_log.dat",  "estimate_meas.dat",
      "estimate.gp.log"};
  return names;
}

const std::vector<std::string>& BatchFileNames() {
  static const std::vector<std::string> names = {"results.csv", "summary.json", "throughput.json",
                                                 "manifest.json", "batch.csv"};
  return names;
}

void EnsureFolder(const fs::path& dir) {
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (fs::is_directory(st)) return;
  if (fs::exists(st))
    throw IoError("cannot create folder " + dir.string() + ": " +
                  std::make_error_code(std::errc::not_a_directory).message() +
                  " (a file of that name exists)");
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create folder " + dir.string() + ": " + ec.message());
}

void RefuseInputAsOutput(const fs::path& output, const std::vector<fs::path>& inputs) {
  for (const fs::path& in : inputs) {
    if (in.empty()) continue;
    std::error_code ec;
    if (fs::exists(output, ec) && fs::exists(in, ec) && fs::equivalent(output, in, ec) && !ec)
      throw UsageError(output.string() + " is the input " + in.string() +
                       "; refusing to overwrite an input (choose another output)");
  }
}

void PrepareRunFolder(const fs::path& dir, const std::vector<std::string>& names,
                      const std::vector<fs::path>& inputs) {
  EnsureFolder(dir);
  std::vector<fs::path> outputs;
  for (const std::string& n : names) outputs.push_back(dir / n);
  RefuseAll(outputs, inputs);
  RefuseFolders(outputs);
  const std::vector<fs::path> stale = Owned(dir, names);
  RefuseAll(stale, inputs);
  Remove(stale);
}

void PrepareBatchFolder(const fs::path& dir, const std::vector<std::string>& batch_names,
                        const std::vector<std::string>& case_names,
                        const std::vector<fs::path>& inputs) {
  EnsureFolder(dir);
  std::vector<fs::path> outputs;
  for (const std::string& n : batch_names) outputs.push_back(dir / n);
  std::vector<fs::path> stale = Owned(dir, batch_names);
  std::vector<fs::path> case_dirs;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::file_status st = it->symlink_status(ec);
    if (ec || !fs::is_directory(st)) continue;
    const std::string name = it->path().filename().string();
    if (std::find(batch_names.begin(), batch_names.end(), name) != batch_names.end()) continue;
    case_dirs.push_back(it->path());
    for (const fs::path& f : Owned(it->path(), case_names)) stale.push_back(f);
  }
  if (ec) throw IoError("cannot read folder " + dir.string() + ": " + ec.message());
  RefuseAll(outputs, inputs);
  RefuseFolders(outputs);
  RefuseAll(stale, inputs);
  Remove(stale);
  for (const fs::path& d : case_dirs)
    if (fs::is_empty(d, ec) && !ec) fs::remove(d, ec);
}

}  // namespace bbq
