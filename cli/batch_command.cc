// `hemiface batch MANIFEST.csv --out DIR [--jobs N] [measure options]`: a study, one
// manifest row per video, each measured as `measure` does (MeasureVideo, the same code path)
// into DIR/<subject>/<session>_<condition>/, N rows at a time; then DIR/study.csv and
// DIR/study_frames.csv (cli/study_table.h).
//
// The rows run as threads of this process: the dlib model is loaded (mapped) once and shared
// by every worker (backends/dlib/dlib_tracker.cc), and a row costs no process start. A
// rerun of the same batch skips the complete rows, continues the interrupted ones from their
// checkpoint (measure --resume: the row ends as an uninterrupted run would have), and
// measures again the interrupted ones without a usable checkpoint (or, with
// --resume-interrupted, continues them with measure --resume from their last row), the failed
// ones and those whose options changed; each row folder's batch_row.json records the
// arguments it was measured with. Without a checkpoint a resumed row is not the uninterrupted
// run's (measured: after such a resume the dlib tracker's landmarks differed by up to 19 px
// for 100 frames on the demo video, until both runs re-detected the face).

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <future>
#include <iostream>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "cli/batch_manifest.h"
#include "cli/batch_slurm.h"
#include "cli/commands.h"
#include "cli/json_file.h"
#include "cli/measure_options.h"
#include "cli/option_parsing.h"
#include "cli/run_checkpoint.h"
#include "cli/run_console.h"
#include "cli/study_analysis.h"
#include "cli/study_report.h"
#include "cli/study_table.h"
#include "framework/pipeline/pipeline.h"
#include "framework/util/errors.h"
#include "framework/util/time_format.h"

namespace hemiface::cli {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

constexpr const char kRowFile[] = "batch_row.json";

// measure's options that a manifest column or batch's command line may give (kOptionTable's
// batch column; batch sets the others per row), their values going to `s`, `c` (only parsed,
// for their names and checks).
po::options_description RowOptions(MeasureSettings* s, MeasureCommandSettings* c) {
  po::options_description all;
  all.add(MeasureCommandOptions(s, c)).add(RunOptions(s)).add(TrackerAndMeasureOptions(s, true)).add(PoseOptions(&s->pose));
  po::options_description rows("Measure options for every row (or per row, as manifest columns)");
  for (const auto& option : all.options())
    if (const OptionRow* row = FindOption(option->long_name()); !row || row->batch != kNotRowOption) rows.add(option);
  return rows;
}

// The manifest's option columns: whether each is a switch, and whether it names a file (a
// relative name is then relative to the manifest's folder).
std::map<std::string, ManifestOption> ManifestOptions() {
  MeasureSettings s;
  MeasureCommandSettings c;
  std::map<std::string, ManifestOption> options;
  const po::options_description rows = RowOptions(&s, &c);
  for (const auto& option : rows.options()) {
    const OptionRow* row = FindOption(option->long_name());
    options[option->long_name()] = {option->semantic()->max_tokens() == 0, row && row->names_file};
  }
  return options;
}

// The row options whose change does not make a rerun measure a row again (kRowOptionKeepsRow),
// as "--name", each with whether it takes a value.
std::vector<std::pair<std::string, bool>> OptionsKeepingRows() {
  const std::map<std::string, ManifestOption> options = ManifestOptions();
  std::vector<std::pair<std::string, bool>> keeping;
  for (const OptionRow& row : kOptionTable)
    if (row.batch == kRowOptionKeepsRow) keeping.emplace_back("--" + std::string(row.name), !options.at(std::string(row.name)).is_switch);
  return keeping;
}

// The name of an option token ("--measure=all" -> "measure", "-m" -> its long name).
std::string OptionName(const std::string& token, const po::options_description& options) {
  std::string name = token.substr(0, token.find('='));
  if (name.rfind("--", 0) == 0) return name.substr(2);
  if (name.size() >= 2 && name[0] == '-')
    if (const po::option_description* d = options.find_nothrow(name.substr(1, 1), false, false, true)) return d->long_name();
  return name;
}

// Checks a row's measure command line as measure would before it opens anything (options,
// tracker and measure names), so that a bad cell stops the batch before it starts.
void CheckRowArguments(const ManifestRow& row, const std::vector<std::string>& args, const std::string& manifest) {
  try {
    MeasureSettings s;
    MeasureCommandSettings c;
    po::variables_map vm;
    ParseRunCommand("measure", MeasureCommandOptions(&s, &c), &s, /*model_option=*/true, args, &vm);
    TrackerRegistry trackers("tracker");
    RegisterBuiltinTrackers(&trackers);
    MeasureRegistry measures("measure");
    RegisterBuiltinMeasures(&measures);
    trackers.Get(s.tracker);
    CheckOptionConflicts(vm, {s.tracker}, ResolveMeasureNames(s, measures));
  } catch (const Error& e) {
    std::string message = e.what();
    const std::string see = " (see 'hemiface measure --help')";
    if (message.size() > see.size() && message.compare(message.size() - see.size(), see.size(), see) == 0)
      message.resize(message.size() - see.size());
    throw Error(ErrorKind::kUsage, "manifest '" + manifest + "' line " + std::to_string(row.line) + ": " + message);
  }
}

enum class Action { kSkip, kResume, kFresh };

struct RowPlan {
  Action action = Action::kFresh;
  std::string why;  // for the log: "new", "options changed", "interrupted", ...
  bool exact = false;  // kResume: from the row's checkpoint (cli/run_checkpoint.h)
};

// A row's arguments without those that cannot change its results (OptionsKeepingRows, e.g.
// --checkpoint-interval): changing them does not make a rerun measure a row again.
nlohmann::json ResultArguments(const nlohmann::json& arguments) {
  if (!arguments.is_array()) return arguments;
  static const std::vector<std::pair<std::string, bool>> keeping = OptionsKeepingRows();
  nlohmann::json kept = nlohmann::json::array();
  for (size_t k = 0; k < arguments.size(); ++k) {
    const std::string token = arguments[k].is_string() ? arguments[k].get<std::string>() : std::string();
    const auto option = std::find_if(keeping.begin(), keeping.end(), [&token](const auto& o) {
      return token == o.first || token.rfind(o.first + "=", 0) == 0;
    });
    if (option == keeping.end()) kept.push_back(arguments[k]);
    else if (token == option->first && option->second) ++k;  // and its value
  }
  return kept;
}

// What a rerun does with a row, from what its folder holds.
RowPlan PlanRow(const std::string& folder, const nlohmann::json& arguments) {
  const fs::path summary_path = fs::path(folder) / "summary.json";
  if (!fs::exists(summary_path)) return {Action::kFresh, "new"};
  nlohmann::json summary, recorded;
  try {
    summary = ReadJsonFile(summary_path.string());
    recorded = ReadJsonFile((fs::path(folder) / kRowFile).string());
  } catch (const Error&) {
    return {Action::kFresh, "its results are unreadable"};
  }
  if (ResultArguments(recorded.value("arguments", nlohmann::json())) != ResultArguments(arguments))
    return {Action::kFresh, "its options changed"};
  const std::string status = summary.value("status", "");
  if (status == "complete" || status == "truncated") return {Action::kSkip, "done"};
  if (status == "running" || status == "interrupted") {
    // Resumed from its checkpoint, the row ends as an uninterrupted run would have.
    std::string why;
    if (ReadCheckpoint(folder, summary.value("/input/sha256"_json_pointer, std::string()),
                       summary.value("/tracker/scheme"_json_pointer, std::string()), &why))
      return {Action::kResume, "interrupted, resumed from its checkpoint", true};
    return {Action::kResume, "interrupted (" + why + ")"};
  }
  return {Action::kFresh, "it failed"};
}

// A finished row's state from its summary: complete, or failed with the reason (no face).
RowOutcome OutcomeOfSummary(const std::string& folder) {
  nlohmann::json summary;
  try {
    summary = ReadJsonFile((fs::path(folder) / "summary.json").string());
  } catch (const Error& e) {
    return {"failed", e.what()};
  }
  const auto& frames = summary["frames"];
  if (frames.value("total", 0) > 0 && frames.value("success", 0) == 0)
    return {"failed", "no face was found in any of the " + std::to_string(frames.value("total", 0)) + " frames"};
  if (summary.value("status", "") == "truncated") return {"complete", frames.value("note", "the video ended early")};
  return {"complete", ""};
}

// "42 s", "3 min 5 s"
std::string Elapsed(double seconds) {
  const long s = std::lround(seconds);
  return s < 60 ? std::to_string(s) + " s" : std::to_string(s / 60) + " min " + std::to_string(s % 60) + " s";
}

std::string FirstLine(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  if (line.rfind("hemiface: ", 0) == 0) line.erase(0, 10);
  return line;
}

// Progress across the study on stderr: a line per finished row, and the study's frames and
// rows every 5 s (updating one line on a terminal).
class StudyProgress {
 public:
  StudyProgress(bool enabled, size_t rows) : enabled_(enabled), tty_(isatty(2) != 0), rows_(rows), start_(Clock::now()) {}

  void AddFrames(int64_t n) { frames_ += n; }

  void RowFinished(const std::string& folder, const RowOutcome& outcome, const std::string& detail) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++finished_;
    if (outcome.state != "complete") ++failed_;
    if (!enabled_) return;
    Clear();
    std::cerr << "[" << finished_ << "/" << rows_ << "] " << folder << ": " << outcome.state
              << (outcome.reason.empty() ? "" : " (" + outcome.reason + ")") << (detail.empty() ? "" : ", " + detail) << "\n";
  }

  // Called by the reporter thread every second.
  void Tick(bool final) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!enabled_) return;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    if (!final && !tty_ && elapsed - last_line_s_ < 5.0) return;
    last_line_s_ = elapsed;
    char line[200];
    std::snprintf(line, sizeof(line), "study: %zu/%zu rows done (%zu failed), %lld frames, %.1f fps, %s", finished_, rows_,
                  failed_, static_cast<long long>(frames_.load()), elapsed > 0 ? static_cast<double>(frames_.load()) / elapsed : 0.0,
                  Elapsed(elapsed).c_str());
    std::cerr << (tty_ ? "\r" : "") << line << (tty_ && !final ? "   " : "\n") << std::flush;
    printed_ = tty_ && !final;
  }

 private:
  void Clear() {
    if (printed_) std::cerr << "\r" << std::string(100, ' ') << "\r";
    printed_ = false;
  }

  const bool enabled_, tty_;
  const size_t rows_;
  const Clock::time_point start_;
  std::atomic<int64_t> frames_{0};
  std::mutex mutex_;
  size_t finished_ = 0, failed_ = 0;
  double last_line_s_ = -1e9;
  bool printed_ = false;
};

struct BatchSettings {
  std::string manifest, out;
  int jobs = 0;
  bool quiet = false, resume_interrupted = false;
  std::string rows;         // "A-B": only these manifest rows (1-based), no study tables
  bool merge_only = false;  // run nothing; the study tables from what the row folders hold
  std::string engine = "local";
  SlurmSettings slurm;
};

// What the checks of the command line and the manifest give: the rows and the measure
// arguments of each (its video, the command line's measure options, its columns', --quiet).
struct CheckedStudy {
  Manifest manifest;
  std::vector<std::vector<std::string>> row_arguments;
  std::vector<std::string> common;        // the measure options of the command line, as given
  std::set<std::string> common_names;    // their names
};

// "A-B" (1-based, inclusive, within 1..rows) as [first, last) indices.
std::pair<size_t, size_t> RowRange(const std::string& text, size_t rows) {
  size_t a = 0, b = 0;
  char dash = 0;
  std::istringstream in(text);
  if (!(in >> a >> dash >> b) || dash != '-' || !in.eof() || a < 1 || b < a)
    throw Error(ErrorKind::kUsage, "--rows must be FIRST-LAST (1-based, FIRST <= LAST), got '" + text + "'");
  if (a > rows) throw Error(ErrorKind::kUsage, "--rows " + text + ": the manifest has " + std::to_string(rows) + " rows");
  return {a - 1, std::min(b, rows)};
}

// The outcome batch_row.json records for a row measured with `arguments`, or "not run".
RowOutcome RecordedOutcome(const std::string& folder, const nlohmann::json& arguments) {
  try {
    const nlohmann::json recorded = ReadJsonFile((fs::path(folder) / kRowFile).string());
    const bool same = ResultArguments(recorded.value("arguments", nlohmann::json())) == ResultArguments(arguments);
    if (same && recorded.contains("state"))
      return {recorded["state"].get<std::string>(), recorded.value("reason", "")};
  } catch (const Error&) {
  }
  return {"not run", ""};
}

// What the workers of RunRows share.
struct RowsRun {
  const CheckedStudy& study;
  const BatchSettings& b;
  StudyProgress& progress;
  const std::atomic<bool>* stop;
  std::vector<RowOutcome>& outcomes;
  std::vector<nlohmann::json>& logs;
};

// A measured row's last step: its report, if deferred, and its record.
struct MeasuredRow {
  std::function<void()> finish;  // null for a row skipped
  bool deferred = false;         // finish writes a report: run it beside the next row's tracking
};

// The row's `measure` with `context` into `folder` (its record written first): --resume when
// `action` says so (--overwrite when that is refused, e.g. a run killed before its first
// frame, noted in `log`), else --overwrite. Returns its outcome; `*report` is dropped when
// there is none to write.
RowOutcome MeasureRowVideo(const std::vector<std::string>& row_arguments, const std::string& folder,
                           const nlohmann::json& record, Action action, const MeasureVideoContext& context,
                           const std::ostringstream& err, std::function<void()>* report, nlohmann::json* log) {
  auto run = [&](const std::string& mode) {
    std::vector<std::string> args = row_arguments;
    args.insert(args.end(), {"--out", folder, mode});
    return MeasureVideo(args, context);
  };
  try {
    fs::create_directories(folder);
    WriteJsonFile(record, (fs::path(folder) / kRowFile).string());
    int code = 0;
    if (action == Action::kResume) {
      try {
        code = run("--resume");
      } catch (const Error& e) {
        if (e.kind() != ErrorKind::kUsage) throw;
        (*log)["resume_refused"] = e.what();  // e.g. killed before its first frame: run afresh
        *report = nullptr;
        code = run("--overwrite");
      }
    } else {
      code = run("--overwrite");
    }
    return code == kExitInterrupted ? RowOutcome{"interrupted", FirstLine(err.str())}
           : code == 0 || code == kExitTruncated || code == kExitNoFace ? OutcomeOfSummary(folder)
                                                                       : RowOutcome{"failed", FirstLine(err.str())};
  } catch (const std::exception& e) {
    *report = nullptr;
    return {"failed", FirstLine(e.what())};
  }
}

// Measures row r as PlanRow says (or skips it, done before).
MeasuredRow MeasureRow(RowsRun& rows, size_t r) {
  const ManifestRow& row = rows.study.manifest.rows[r];
  const std::string folder = (fs::path(rows.b.out) / row.folder()).string();
  const nlohmann::json arguments = rows.study.row_arguments[r];
  RowPlan plan = PlanRow(folder, arguments);
  if (plan.action == Action::kResume && !plan.exact && !rows.b.resume_interrupted) plan.action = Action::kFresh;
  rows.logs[r] = {{"line", row.line}, {"folder", row.folder()}, {"action", plan.why}};
  if (plan.action == Action::kSkip) {
    rows.outcomes[r] = OutcomeOfSummary(folder);
    rows.progress.RowFinished(row.folder(), rows.outcomes[r], "done before");
    return {};
  }
  const Clock::time_point start = Clock::now();
  // Shared with the deferred report, which prints its lines into them.
  const auto out = std::make_shared<std::ostringstream>(), err = std::make_shared<std::ostringstream>();
  MeasureVideoContext context;
  context.out = out.get();
  context.err = err.get();
  context.stop = rows.stop;
  std::function<void()> report;
  context.defer_report = [&report](std::function<void()> task) { report = std::move(task); };
  int64_t last_done = 0;
  context.progress = [&](const PipelineProgress& p) {
    rows.progress.AddFrames(p.frames_done - last_done);
    last_done = p.frames_done;
  };
  nlohmann::json record = {{"manifest", fs::absolute(rows.b.manifest).string()}, {"line", row.line}, {"arguments", arguments}};
  RowOutcome outcome = MeasureRowVideo(rows.study.row_arguments[r], folder, record, plan.action, context, *err, &report,
                                       &rows.logs[r]);
  // The row is recorded as finished only once its report is written: a batch stopped
  // before then measures it again.
  MeasuredRow measured;
  measured.deferred = static_cast<bool>(report);
  measured.finish = [&rows, r, folder, record, outcome, start, out, err, report = std::move(report),
                     resumed = plan.action == Action::kResume]() mutable {
    if (report) {
      try {
        report();
      } catch (const std::exception& e) {
        outcome = {"failed", FirstLine(e.what())};
      }
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    rows.logs[r]["seconds"] = seconds;
    rows.outcomes[r] = outcome;
    // The outcome stays with the row, for the merge step of a cluster run (--merge-only).
    record["state"] = outcome.state;
    record["reason"] = outcome.reason;
    record["seconds"] = seconds;
    try {
      WriteJsonFile(record, (fs::path(folder) / kRowFile).string());
    } catch (const Error&) {
      // The folder could not be written (the row failed for that reason): nothing to record.
    }
    char detail[64];
    std::snprintf(detail, sizeof(detail), "%.1f s", seconds);
    rows.progress.RowFinished(rows.study.manifest.rows[r].folder(), outcome, resumed ? std::string(detail) + ", resumed" : detail);
  };
  return measured;
}

// One worker: the rows from `next` on, until `last` or a stop. The previous row's report
// (gnuplot's plots, its thumbnails, report.html) and its record are written while this worker
// tracks its next row; one at a time.
void MeasureRows(RowsRun& rows, std::atomic<size_t>& next, size_t last) {
  std::future<void> pending;
  auto wait_pending = [&pending] {
    if (pending.valid()) pending.get();
  };
  for (size_t r = next++; r < last; r = next++) {
    if (rows.stop->load()) break;
    MeasuredRow measured = MeasureRow(rows, r);
    if (!measured.finish) continue;
    wait_pending();
    if (measured.deferred) pending = std::async(std::launch::async, std::move(measured.finish));
    else measured.finish();
  }
  wait_pending();
}

// Measures rows [first, last) with `jobs` workers; returns every row's outcome (those outside
// the range "not run") and fills `logs`.
std::vector<RowOutcome> RunRows(const CheckedStudy& study, const BatchSettings& b, int jobs, size_t first, size_t last,
                                std::vector<nlohmann::json>* logs) {
  std::vector<RowOutcome> outcomes(study.manifest.rows.size(), RowOutcome{"not run", ""});
  StudyProgress progress(!b.quiet, last - first);
  if (!b.quiet)
    std::cerr << "study: " << last - first << " rows from '" << b.manifest << "', " << jobs << (jobs == 1 ? " job" : " jobs")
              << "\n";
  const StopOnInterrupt stop;
  RowsRun rows{study, b, progress, stop.flag(), outcomes, *logs};
  std::atomic<size_t> next{first};

  std::mutex done_mutex;
  std::condition_variable done_signal;
  bool all_done = false;
  std::thread reporter([&]() {
    std::unique_lock<std::mutex> lock(done_mutex);
    while (!done_signal.wait_for(lock, std::chrono::seconds(1), [&] { return all_done; })) progress.Tick(false);
  });
  std::vector<std::thread> workers;
  for (int j = 0; j < std::min<int>(jobs, static_cast<int>(last - first)); ++j)
    workers.emplace_back([&rows, &next, last] { MeasureRows(rows, next, last); });
  for (std::thread& worker : workers) worker.join();
  {
    std::lock_guard<std::mutex> lock(done_mutex);
    all_done = true;
  }
  done_signal.notify_all();
  reporter.join();
  progress.Tick(true);
  return outcomes;
}

struct Tally {
  size_t complete = 0, failed = 0, unfinished = 0;
};

Tally Count(const std::vector<RowOutcome>& outcomes) {
  Tally t;
  for (const RowOutcome& o : outcomes) {
    t.complete += o.state == "complete";
    t.failed += o.state == "failed";
    t.unfinished += o.state == "interrupted" || o.state == "not run";
  }
  return t;
}

// The exit code of a batch whose rows ended as `outcomes`, each failed row named on stderr.
int BatchOutcome(const Manifest& manifest, const std::vector<RowOutcome>& outcomes, const Tally& tally) {
  if (tally.unfinished > 0) {
    std::cerr << "hemiface: batch interrupted with " << tally.unfinished << " of " << outcomes.size()
              << " rows not finished; run the same command again to finish it\n";
    return kExitInterrupted;
  }
  if (tally.failed == 0) return 0;
  for (size_t r = 0; r < outcomes.size(); ++r)
    if (outcomes[r].state == "failed")
      std::cerr << "hemiface: " << manifest.rows[r].folder() << " (manifest line " << manifest.rows[r].line
                << ") failed: " << outcomes[r].reason << "\n";
  return kExitRowsFailed;
}

// study.csv, study_frames.csv, study.json and batch.json; prints where they are.
void WriteStudyOutputs(const CheckedStudy& study, const BatchSettings& b, int jobs, const std::string& started,
                       const std::vector<RowOutcome>& outcomes, std::vector<nlohmann::json> logs) {
  const Manifest& manifest = study.manifest;
  WriteStudyTable(manifest, outcomes, b.out);
  const int64_t frames = WriteStudyFrames(manifest, outcomes, b.out);
  std::string statistics_line;
  try {
    const nlohmann::json statistics = AnalyseStudy(manifest, outcomes, b.out);
    statistics_line = (fs::path(b.out) / "study.json").string();
    if (const auto& anova = statistics["procrustes_anova"]; !anova.is_null()) {
      char line[200];
      const auto& table = anova["table"];
      auto p = [](const nlohmann::json& row) { return row["p"].is_number() ? row["p"].get<double>() : NAN; };
      std::snprintf(line, sizeof(line), " (Procrustes ANOVA, %zu subjects x %d frames: side p = %.3g, individual x side p = %.3g)",
                    anova["subjects"].size(), anova["replicates_per_subject"].get<int>(), p(table[1]), p(table[2]));
      statistics_line += line;
    }
  } catch (const Error& e) {
    std::cerr << "hemiface: study statistics: " << e.what() << "\n";
  }
  const ReportResult report =
      study.common_names.count("no-report") ? ReportResult() : WriteStudyReport(manifest, outcomes, b.out);
  const Tally tally = Count(outcomes);
  nlohmann::json rows = nlohmann::json::array();
  for (size_t r = 0; r < outcomes.size(); ++r) {
    if (logs[r].is_null()) logs[r] = {{"line", manifest.rows[r].line}, {"folder", manifest.rows[r].folder()}};
    logs[r]["state"] = outcomes[r].state;
    logs[r]["reason"] = outcomes[r].reason;
    rows.push_back(logs[r]);
  }
  WriteJsonFile({{"manifest", fs::absolute(b.manifest).string()},
                 {"engine", b.merge_only ? "merge of a cluster run" : "local"},
                 {"jobs", jobs},
                 {"started", started},
                 {"finished", NowIso8601()},
                 {"rows", rows},
                 {"complete", tally.complete},
                 {"failed", tally.failed},
                 {"not_finished", tally.unfinished}},
                (fs::path(b.out) / "batch.json").string());
  std::cout << "study:   " << outcomes.size() << " rows: " << tally.complete << " complete, " << tally.failed << " failed, "
            << tally.unfinished << " not finished\n"
            << "tables:  " << (fs::path(b.out) / "study.csv").string() << "\n"
            << "         " << (fs::path(b.out) / "study_frames.csv").string() << " (" << frames << " frames)\n";
  if (!statistics_line.empty()) std::cout << "         " << statistics_line << "\n";
  if (!report.html.empty()) PrintReport(report, std::to_string(report.plots.size()) + " plots");
}

// batch's own options ("Batch", "Cluster") and the measure options of its rows: the command's.
po::options_description BatchOptions(BatchSettings* b, const po::options_description& row_options) {
  po::options_description general("Batch");
  general.add_options()
      ("help,h", "show this help")
      ("manifest", po::value(&b->manifest), "the study's manifest (CSV: subject, session, condition, video, option columns)")
      ("out,o", po::value(&b->out), "study folder (required): DIR/<subject>/<session>_<condition>/, study.csv, study_frames.csv")
      ("jobs,j", po::value(&b->jobs)->default_value(0), "rows measured at a time (0: one per core; with slurm: per task, default 1)")
      ("resume-interrupted", po::bool_switch(&b->resume_interrupted),
       "continue interrupted rows that have no usable checkpoint.bin where they stopped (measure --resume) instead of "
       "measuring them again from their first frame: faster on long videos, but the tracker restarts from a detection, "
       "so the rest of such a row is not the uninterrupted run's to the last digit (rows with a checkpoint are resumed "
       "exactly in any case)")
      ("rows", po::value(&b->rows), "only manifest rows FIRST-LAST (1-based); no study tables (a cluster task's slice)")
      ("merge-only", po::bool_switch(&b->merge_only), "measure nothing: the study tables from what the row folders hold (a cluster run's last step)")
      ("quiet,q", po::bool_switch(&b->quiet), "no progress on stderr");
  po::options_description cluster("Cluster");
  cluster.add_options()
      ("engine", po::value(&b->engine)->default_value(b->engine), "local (this machine) or slurm (sbatch array + merge job)")
      ("partition", po::value(&b->slurm.partition), "slurm: partition (default: the cluster's)")
      ("time", po::value(&b->slurm.time), "slurm: time limit per task, e.g. 1:00:00")
      ("mem", po::value(&b->slurm.mem), "slurm: memory per task, e.g. 2G")
      ("array-max", po::value(&b->slurm.array_max)->default_value(0), "slurm: tasks running at once at most (0: no limit)")
      ("rows-per-task", po::value(&b->slurm.rows_per_task)->default_value(b->slurm.rows_per_task), "slurm: manifest rows per array task")
      ("dry-run", po::bool_switch(&b->slurm.dry_run), "slurm: write and print the job scripts, submit nothing");
  po::options_description options;
  options.add(general).add(cluster).add(row_options);
  return options;
}

void PrintBatchHelp(const po::options_description& options) {
  std::cout << "usage: hemiface batch MANIFEST.csv --out DIR [--jobs N] [measure options]\n"
               "       hemiface batch MANIFEST.csv --out DIR --engine slurm [--partition P --time T --mem M] [measure options]\n\n"
               "Measures every video of a study's manifest as 'hemiface measure' does, N at a time, into\n"
               "DIR/<subject>/<session>_<condition>/, then writes DIR/study.csv (one row per video),\n"
               "DIR/study_frames.csv (every frame) and DIR/study.json (the study's statistics). Run it again\n"
               "to finish an interrupted study: complete rows are skipped, the others measured again.\n"
               "With --engine slurm it submits an sbatch array (one task per --rows-per-task rows, each a\n"
               "'hemiface batch --rows') and a merge job after it ('hemiface batch --merge-only').\n"
               "Manifest columns: subject, session, condition, video (relative to the manifest's folder),\n"
               "and any measure option below without its '--' ('-' or '_'); an empty cell keeps the default.\n"
            << options << "\n";
}

// batch's own options checked; returns the rows measured at a time.
int CheckBatchSettings(const BatchSettings& b, const po::variables_map& vm) {
  if (b.manifest.empty()) throw Error(ErrorKind::kUsage, "missing MANIFEST (see 'hemiface batch --help')");
  if (b.out.empty()) throw Error(ErrorKind::kUsage, "missing --out DIR (see 'hemiface batch --help')");
  if (b.jobs < 0) throw Error(ErrorKind::kUsage, "--jobs must be >= 0 (0: one per core), got " + std::to_string(b.jobs));
  if (b.engine != "local" && b.engine != "slurm")
    throw Error(ErrorKind::kUsage, "unknown --engine '" + b.engine + "'; known: local, slurm");
  for (const char* name : {"partition", "time", "mem", "array-max", "rows-per-task", "dry-run"})
    if (b.engine != "slurm" && Given(vm, name))
      throw Error(ErrorKind::kUsage, std::string("--") + name + " applies to --engine slurm");
  if (b.engine == "slurm" && (!b.rows.empty() || b.merge_only))
    throw Error(ErrorKind::kUsage, "--rows and --merge-only are the steps --engine slurm submits; not with it");
  if (!b.rows.empty() && b.merge_only) throw Error(ErrorKind::kUsage, "--rows and --merge-only exclude each other");
  std::string error;
  if (!b.slurm.Check(&error)) throw Error(ErrorKind::kUsage, error);
  return b.jobs > 0                ? b.jobs
         : b.engine == "slurm"     ? 1
                                   : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

// The study as the command line and the manifest give it, every row's measure arguments checked
// (CheckRowArguments): a bad cell, or an option given both on the command line and in a
// column, stops the batch before it starts.
CheckedStudy CheckStudy(const std::vector<std::string>& args, const po::options_description& options,
                        const po::positional_options_description& positional, const po::options_description& row_options,
                        const BatchSettings& b) {
  CheckedStudy study;
  const int style = po::command_line_style::default_style & ~po::command_line_style::allow_guessing;
  const po::parsed_options parsed = po::command_line_parser(args).options(options).positional(positional).style(style).run();
  for (const auto& option : parsed.options) {
    if (option.position_key >= 0 || row_options.find_nothrow(option.string_key, false) == nullptr) continue;
    study.common.insert(study.common.end(), option.original_tokens.begin(), option.original_tokens.end());
    study.common_names.insert(option.string_key);
  }
  study.manifest = ReadManifest(b.manifest, ManifestOptions());
  for (const ManifestRow& row : study.manifest.rows) {
    for (const std::string& token : row.option_args) {
      if (token.rfind("--", 0) != 0) continue;
      const std::string name = OptionName(token, row_options);
      if (study.common_names.count(name))
        throw Error(ErrorKind::kUsage, "manifest '" + b.manifest + "' line " + std::to_string(row.line) + " sets " + name +
                                           ", which the command line gives too: give it in one place");
    }
    std::vector<std::string> arguments = {fs::absolute(row.video).string()};
    arguments.insert(arguments.end(), study.common.begin(), study.common.end());
    arguments.insert(arguments.end(), row.option_args.begin(), row.option_args.end());
    arguments.push_back("--quiet");
    std::vector<std::string> checked = arguments;
    checked.insert(checked.end(), {"--out", (fs::path(b.out) / row.folder()).string()});
    CheckRowArguments(row, checked, b.manifest);
    study.row_arguments.push_back(std::move(arguments));
  }
  return study;
}

int SubmitStudy(const CheckedStudy& study, const BatchSettings& b, int jobs) {
  SlurmJob job;
  job.hemiface = fs::read_symlink("/proc/self/exe").string();
  job.manifest = fs::absolute(b.manifest).string();
  job.out = fs::absolute(b.out).string();
  job.common = study.common;
  job.rows = study.manifest.rows.size();
  job.jobs = jobs;
  job.resume_interrupted = b.resume_interrupted;
  return SubmitToSlurm(job, b.slurm, std::cout);
}

// --merge-only: every row's outcome from what its folder holds.
std::vector<RowOutcome> OutcomesOfFolders(const CheckedStudy& study, const BatchSettings& b) {
  std::vector<RowOutcome> outcomes;
  for (size_t r = 0; r < study.manifest.rows.size(); ++r) {
    const std::string folder = (fs::path(b.out) / study.manifest.rows[r].folder()).string();
    const nlohmann::json arguments = study.row_arguments[r];
    outcomes.push_back(PlanRow(folder, arguments).action == Action::kSkip ? OutcomeOfSummary(folder)
                                                                          : RecordedOutcome(folder, arguments));
  }
  return outcomes;
}

// --rows: the slice's outcome; its rows' outcomes are in their batch_row.json, and the merge
// step writes the tables.
int SliceOutcome(const Manifest& manifest, const std::vector<RowOutcome>& outcomes, size_t first, size_t last) {
  const std::vector<RowOutcome> slice(outcomes.begin() + static_cast<std::ptrdiff_t>(first),
                                      outcomes.begin() + static_cast<std::ptrdiff_t>(last));
  const Tally tally = Count(slice);
  std::cout << "rows " << first + 1 << "-" << last << ": " << tally.complete << " complete, " << tally.failed << " failed, "
            << tally.unfinished << " not finished\n";
  Manifest part = manifest;
  part.rows.assign(manifest.rows.begin() + static_cast<std::ptrdiff_t>(first),
                   manifest.rows.begin() + static_cast<std::ptrdiff_t>(last));
  return BatchOutcome(part, slice, tally);
}

}  // namespace

int RunBatch(const std::vector<std::string>& args) {
  BatchSettings b;
  MeasureSettings row_settings;
  MeasureCommandSettings row_command;
  const po::options_description row_options = RowOptions(&row_settings, &row_command);
  const po::options_description options = BatchOptions(&b, row_options);
  po::positional_options_description positional;
  positional.add("manifest", 1);
  po::variables_map vm;
  ParseStrict("batch", args, options, positional, &vm);
  if (vm.count("help")) {
    PrintBatchHelp(options);
    return 0;
  }
  const int jobs = CheckBatchSettings(b, vm);

  const CheckedStudy study = CheckStudy(args, options, positional, row_options, b);
  const size_t n = study.manifest.rows.size();
  const auto [first, last] = b.rows.empty() ? std::pair<size_t, size_t>{0, n} : RowRange(b.rows, n);

  std::error_code ec;
  fs::create_directories(b.out, ec);
  if (ec || !fs::is_directory(b.out)) throw Error(ErrorKind::kOutput, "cannot create study folder '" + b.out + "'");
  if (b.engine == "slurm") return SubmitStudy(study, b, jobs);

  const std::string started = NowIso8601();
  std::vector<nlohmann::json> logs(n);
  const std::vector<RowOutcome> outcomes = b.merge_only ? OutcomesOfFolders(study, b) : RunRows(study, b, jobs, first, last, &logs);
  if (!b.rows.empty()) return SliceOutcome(study.manifest, outcomes, first, last);
  WriteStudyOutputs(study, b, jobs, started, outcomes, logs);
  return BatchOutcome(study.manifest, outcomes, Count(outcomes));
}

}  // namespace hemiface::cli
