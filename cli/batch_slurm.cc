#include "cli/batch_slurm.h"

#include <sys/stat.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "cli/shell_quote.h"
#include "framework/util/errors.h"

namespace hemiface::cli {
namespace fs = std::filesystem;
namespace {

std::string SlurmFolder(const SlurmJob& job) { return (fs::path(job.out) / "slurm").string(); }

// #SBATCH lines shared by both scripts.
std::string Directives(const SlurmSettings& s, const std::string& name) {
  std::string text = "#SBATCH --job-name=" + name + "\n";
  if (!s.partition.empty()) text += "#SBATCH --partition=" + s.partition + "\n";
  if (!s.time.empty()) text += "#SBATCH --time=" + s.time + "\n";
  if (!s.mem.empty()) text += "#SBATCH --mem=" + s.mem + "\n";
  return text;
}

// `hemiface batch MANIFEST --out DIR` and the measure options, as shell words.
std::string BatchCommand(const SlurmJob& job) {
  std::string command = ShellQuoted(job.hemiface) + " batch " + ShellQuoted(job.manifest) + " --out " + ShellQuoted(job.out);
  for (const std::string& word : job.common) command += " " + ShellQuoted(word);
  return command;
}

// Runs `command` (a shell line) and returns its output; *status its exit status.
std::string Capture(const std::string& command, int* status) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen((command + " 2>&1").c_str(), "r"), &pclose);
  if (!pipe) throw Error(ErrorKind::kUsage, "cannot run '" + command + "'");
  std::string output;
  std::array<char, 512> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe.get())) > 0) output.append(buffer.data(), n);
  const int raw = pclose(pipe.release());
  *status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  while (!output.empty() && (output.back() == '\n' || output.back() == '\r')) output.pop_back();
  return output;
}

// Submits `script` with sbatch --parsable (and `extra` options); returns the job id.
std::string Submit(const std::string& script, const std::string& extra) {
  int status = 0;
  const std::string output = Capture("sbatch --parsable " + extra + ShellQuoted(script), &status);
  if (status == 127) throw Error(ErrorKind::kUsage, "--engine slurm: sbatch not found (run on a Slurm login node, or install slurm-client)");
  const std::string id = output.substr(0, output.find(';'));
  if (status != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw Error(ErrorKind::kUsage, "sbatch refused '" + script + "': " + output.substr(0, output.find('\n')));
  return id;
}

void WriteScript(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out || ::chmod(path.c_str(), 0755) != 0) throw Error(ErrorKind::kOutput, "cannot write '" + path + "'");
}

}  // namespace

bool SlurmSettings::Check(std::string* error) const {
  if (array_max < 0) {
    *error = "--array-max must be >= 0 (0: no limit), got " + std::to_string(array_max);
    return false;
  }
  if (rows_per_task < 1) {
    *error = "--rows-per-task must be >= 1, got " + std::to_string(rows_per_task);
    return false;
  }
  for (const auto& [name, value] : {std::pair{"partition", &partition}, {"time", &time}, {"mem", &mem}})
    if (value->find_first_of(" \t\n'\"\\$`;") != std::string::npos) {
      *error = std::string("--") + name + " '" + *value + "' holds a space or a shell character";
      return false;
    }
  return true;
}

std::string SlurmArrayScript(const SlurmJob& job, const SlurmSettings& settings) {
  const size_t per_task = static_cast<size_t>(settings.rows_per_task);
  const size_t tasks = (job.rows + per_task - 1) / per_task;
  std::string text = "#!/bin/bash\n# hemiface batch --engine slurm: manifest rows " + std::to_string(per_task) +
                     " per task; each task measures its rows into the study folder.\n";
  text += Directives(settings, "hemiface-batch");
  text += "#SBATCH --array=0-" + std::to_string(tasks - 1) +
          (settings.array_max > 0 ? "%" + std::to_string(settings.array_max) : "") + "\n";
  text += "#SBATCH --cpus-per-task=" + std::to_string(job.jobs) + "\n";
  text += "#SBATCH --output=" + SlurmFolder(job) + "/logs/task_%A_%a.log\n";
  text += "set -euo pipefail\n";
  text += "first=$(( SLURM_ARRAY_TASK_ID * " + std::to_string(per_task) + " + 1 ))\n";
  text += "last=$(( first + " + std::to_string(per_task - 1) + " ))\n";
  text += "exec " + BatchCommand(job) + " --rows \"$first-$last\" --jobs " + std::to_string(job.jobs) +
          (job.resume_interrupted ? " --resume-interrupted" : "") + "\n";
  return text;
}

std::string SlurmMergeScript(const SlurmJob& job, const SlurmSettings& settings) {
  std::string text =
      "#!/bin/bash\n# hemiface batch --engine slurm: after every task, the study's tables from the row folders.\n";
  text += Directives(settings, "hemiface-batch-merge");
  text += "#SBATCH --output=" + SlurmFolder(job) + "/logs/merge_%j.log\n";
  text += "set -euo pipefail\n";
  text += "exec " + BatchCommand(job) + " --merge-only\n";
  return text;
}

int SubmitToSlurm(const SlurmJob& job, const SlurmSettings& settings, std::ostream& out) {
  const std::string folder = SlurmFolder(job);
  std::error_code ec;
  fs::create_directories(fs::path(folder) / "logs", ec);
  if (ec) throw Error(ErrorKind::kOutput, "cannot create '" + folder + "/logs'");
  const std::string array = (fs::path(folder) / "array.sh").string();
  const std::string merge = (fs::path(folder) / "merge.sh").string();
  WriteScript(array, SlurmArrayScript(job, settings));
  WriteScript(merge, SlurmMergeScript(job, settings));
  const size_t tasks = (job.rows + static_cast<size_t>(settings.rows_per_task) - 1) / static_cast<size_t>(settings.rows_per_task);
  if (settings.dry_run) {
    out << "== " << array << " ==\n" << SlurmArrayScript(job, settings) << "\n== " << merge << " ==\n"
        << SlurmMergeScript(job, settings) << "\n"
        << "would run: sbatch --parsable " << ShellQuoted(array) << "\n"
        << "           sbatch --parsable --dependency=afterany:ARRAY_JOB_ID " << ShellQuoted(merge) << "\n";
    return 0;
  }
  const std::string array_id = Submit(array, "");
  const std::string merge_id = Submit(merge, "--dependency=afterany:" + array_id + " ");
  out << "submitted: array job " << array_id << " (" << tasks << (tasks == 1 ? " task" : " tasks") << ", " << job.rows
      << " rows), merge job " << merge_id << " after it\n"
      << "logs:      " << folder << "/logs/\n"
      << "results:   " << job.out << "/study.csv when job " << merge_id << " has ended (squeue -j " << merge_id << ")\n";
  return 0;
}

}  // namespace hemiface::cli
