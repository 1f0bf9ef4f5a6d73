// The output folder of a verb and its re-runs (README "Command line"). A run into an existing
// folder replaces that run's files completely: before it writes anything, the files bbq writes
// there (`names`, and temporaries a killed run left of them) are removed, so no file of an
// earlier run (a stale video.mp4) stays beside the new ones; every other file is left alone.
// Inputs are never outputs: a file to be written or removed that is one of the run's inputs
// (the cases CSV, the --config file) is a UsageError before anything is touched.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace bbq {

// The files an episode folder holds (`bbq sim --out DIR`, each DIR/<id> of `bbq batch`):
// log.csv, summary.json, the plots (trajectory/grf .png and .gp, plan_traj.dat), video.mp4,
// strip.png, and the *.gp.log files of earlier versions.
const std::vector<std::string>& EpisodeFileNames();
// The batch's own files in its folder (`bbq batch`, `bbq merge`): results.csv, summary.json,
// throughput.json, manifest.json, and batch.csv of earlier versions.
const std::vector<std::string>& BatchFileNames();

// Creates `dir` (and its parents) if missing. Throws IoError naming it and the reason.
void EnsureFolder(const std::filesystem::path& dir);

// Throws UsageError if `output` exists and is the same file as an existing one of `inputs`
// ("<output> is the input <input>; refusing to overwrite it").
void RefuseInputAsOutput(const std::filesystem::path& output,
                         const std::vector<std::filesystem::path>& inputs);

// EnsureFolder(dir), the input check on dir/<name> for every name, then removes the files
// dir/<name> (regular files and links) and their temporaries. A folder by such a name is an
// IoError ("is a directory") before anything is removed. Throws IoError, UsageError.
void PrepareRunFolder(const std::filesystem::path& dir, const std::vector<std::string>& names,
                      const std::vector<std::filesystem::path>& inputs);

// A batch folder: PrepareRunFolder(dir, batch_names, inputs), and every subfolder of dir (not
// a link, not named like a batch file) is taken for a case folder of an earlier run: its
// `case_names` files are removed, then the subfolder itself if that leaves it empty. Throws
// IoError, UsageError.
void PrepareBatchFolder(const std::filesystem::path& dir,
                        const std::vector<std::string>& batch_names,
                        const std::vector<std::string>& case_names,
                        const std::vector<std::filesystem::path>& inputs);

}  // namespace bbq
