// `hemiface compare VIDEO --trackers dlib,aam,asm --out DIR`: every tracker on the same
// frames (one decode), each with its own frames.csv and summary.json, and how well each
// pair of trackers agrees (agreement.json, agreement.csv).

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli/commands.h"
#include "cli/compare_trackers.h"
#include "cli/compare_trackers.h"
#include "cli/json_file.h"
#include "cli/measure_run.h"
#include "cli/option_parsing.h"
#include "cli/report.h"
#include "cli/run_console.h"
#include "framework/util/errors.h"
#include "framework/util/file_hash.h"
#include "framework/util/time_format.h"
#include "framework/util/version.h"

namespace hemiface::cli {
namespace fs = std::filesystem;
namespace {

std::string Field(const nlohmann::json& value) {
  if (value.is_null()) return "";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.9g", value.get<double>());
  return buffer;
}

// agreement.csv: one row per pair of trackers and quantity. Landmark rows ("landmarks",
// "landmarks_<region>") fill frames and mean_nme; measure rows fill the rest.
void WriteAgreementCsv(const nlohmann::json& pairs, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw Error(ErrorKind::kOutput, "cannot write '" + path + "'");
  out << "tracker_a,tracker_b,quantity,frames,mean_nme,pearson,spearman,icc_2_1,icc_3_1,bias,sd,lower,upper\n";
  for (const auto& pair : pairs) {
    const std::string prefix = pair["tracker_a"].get<std::string>() + "," + pair["tracker_b"].get<std::string>() + ",";
    const auto& lm = pair["landmarks"];
    out << prefix << "landmarks," << lm["frames"] << "," << Field(lm["mean_nme"]) << ",,,,,,,,\n";
    for (const auto& [region, value] : lm["regions"].items())
      out << prefix << "landmarks_" << region << "," << lm["frames"] << "," << Field(value) << ",,,,,,,,\n";
    for (const auto& [column, a] : pair["measures"].items()) {
      const auto& ba = a["bland_altman"];
      out << prefix << column << "," << a["pairs"] << ",," << Field(a["pearson"]) << "," << Field(a["spearman"]) << ","
          << Field(a["icc_2_1"]) << "," << Field(a["icc_3_1"]) << "," << Field(ba["bias"]) << "," << Field(ba["sd"]) << ","
          << Field(ba["lower"]) << "," << Field(ba["upper"]) << "\n";
    }
  }
  if (!out.flush()) throw Error(ErrorKind::kOutput, "cannot write '" + path + "'");
}

// The options of `compare` beside those it shares with `measure`.
struct CompareSettings {
  std::vector<std::string> tracker_list;
  std::string model_dlib, model_aam, model_asm;
  bool no_report = false;
};

po::options_description CompareOptions(MeasureSettings* s, CompareSettings* c) {
  po::options_description general("General");
  general.add_options()
      ("help,h", "show this help")
      ("input", po::value(&s->input), "video file or image folder")
      ("out,o", po::value(&s->out), "output folder (required): one folder per tracker, agreement.json, agreement.csv")
      ("trackers,t", po::value(&c->tracker_list)->composing(), "trackers to compare, comma-separated (at least 2; see 'hemiface list')")
      ("model-dlib", po::value(&c->model_dlib), "dlib shape predictor (default: the packaged one)")
      ("model-aam", po::value(&c->model_aam), "AAM model (required with aam)")
      ("model-asm", po::value(&c->model_asm), "ASM model (required with asm)")
      ("no-report", po::bool_switch(&c->no_report), "no plots or report.html (the compare report and each tracker's)");
  return general;
}

void PrintCompareHelp(const po::options_description& options) {
  std::cout << "usage: hemiface compare INPUT --trackers dlib,aam,asm [--model-aam M] [--model-asm M] --out DIR\n\n"
               "Decodes INPUT once and runs every tracker on each frame (in parallel), with the same measures.\n"
               "Writes DIR/TRACKER/frames.csv and summary.json as 'measure' does, and DIR/agreement.json and\n"
               "agreement.csv: per pair of trackers, landmark disagreement (NME, overall and per region) and, per\n"
               "measure value, Pearson, Spearman, ICC(2,1), ICC(3,1) and Bland-Altman limits, on the frames\n"
               "both trackers tracked. 'replay' is a tracker too (--landmarks FILE): compare against OpenFace\n"
               "or hand annotation. With the movement measure and no neutral given, the neutral frame is\n"
               "chosen with the first tracker and used by all.\n"
            << options << "\n";
}

// The trackers of --trackers: at least 2, none twice.
std::vector<std::string> TrackerNames(const std::vector<std::string>& tracker_list) {
  const std::vector<std::string> names = SplitList(tracker_list);
  if (names.size() < 2) throw Error(ErrorKind::kUsage, "--trackers needs at least 2 trackers, e.g. --trackers dlib,aam");
  for (size_t i = 0; i < names.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (names[i] == names[j]) throw Error(ErrorKind::kUsage, "--trackers names '" + names[i] + "' twice");
  return names;
}

// The --model-* options into the trackers' configuration, each only with its tracker among
// `names`, and replay's --landmarks required.
void ConfigureTrackers(const po::variables_map& vm, const std::vector<std::string>& names, const CompareSettings& c,
                       MeasureSettings* s) {
  auto uses = [&](const std::string& name) { return std::find(names.begin(), names.end(), name) != names.end(); };
  for (const auto& [option, tracker] : {std::pair<std::string, std::string>{"model-dlib", "dlib"}, {"model-aam", "aam"},
                                        {"model-asm", "asm"}})
    if (vm.count(option) && !uses(tracker))
      throw Error(ErrorKind::kUsage, "--" + option + " given but '" + tracker + "' is not among --trackers");
  ShareDetectionOptions(s);
  if (!c.model_dlib.empty()) s->tracker_config.dlib.model_path = c.model_dlib;
  s->tracker_config.aam.model_path = c.model_aam;
  s->tracker_config.asm_.model_path = c.model_asm;
  if (uses("replay") && s->tracker_config.replay.landmarks_path.empty())
    throw Error(ErrorKind::kUsage, "tracker 'replay' needs --landmarks FILE (the landmarks to compare against)");
}

// Every tracker's run, validated (models loaded, output folders free) before any is written.
// *neutral: the movement measure's neutral face, chosen with the first tracker (null without
// one); when it was chosen automatically, every other tracker uses the same frame.
std::vector<std::unique_ptr<MeasureRun>> CreateRuns(MeasureSettings* s, const std::vector<std::string>& names,
                                                    const std::vector<std::string>& measure_names, const TrackerRegistry& trackers,
                                                    const MeasureRegistry& measures, const MeasureRun::SourceFactory& open_source,
                                                    const VideoInfo& info, const nlohmann::json& options_json, nlohmann::json* neutral) {
  const bool automatic_neutral = s->neutral_frame < 0 && s->neutral_time < 0 && s->neutral_landmarks.empty();
  std::vector<std::unique_ptr<MeasureRun>> runs;
  for (const std::string& name : names) {
    runs.push_back(std::make_unique<MeasureRun>(*s, name, measure_names, (fs::path(s->out) / name).string(), trackers, measures,
                                                open_source, info, "compare", options_json));
    if (runs.size() == 1 && !runs[0]->NeutralOrigin().is_null()) {
      *neutral = runs[0]->NeutralOrigin();
      (*neutral)["chosen_with"] = name;
      // One neutral frame for all: each tracker's own landmarks of that frame.
      if (automatic_neutral) s->neutral_frame = (*neutral)["frame"].get<int>();
    }
  }
  return runs;
}

// Starts every run and runs all their lanes on the one decoded `source`; unless `no_report`,
// each lane has a keeper of its report's thumbnails (*keepers). A failure fails every run.
std::vector<PipelineStats> RunTrackers(VideoSource& source, const std::vector<std::unique_ptr<MeasureRun>>& runs, bool no_report,
                                       bool quiet, std::vector<std::unique_ptr<ThumbnailKeeper>>* keepers) {
  for (const auto& run : runs) run->CheckOutput();
  std::vector<PipelineLane> lanes;
  for (const auto& run : runs) {
    run->Start();
    lanes.push_back(run->Lane());
    if (no_report) continue;
    std::vector<std::vector<std::string>> columns;
    for (const Measure* m : lanes.back().measures) columns.push_back(m->ColumnNames());
    keepers->push_back(std::make_unique<ThumbnailKeeper>(columns, PeakGap(source.info().fps)));
    lanes.back().sinks.push_back(keepers->back().get());
  }
  ProgressPrinter progress(!quiet);
  PipelineCallbacks callbacks;
  callbacks.progress = [&](const PipelineProgress& p) { progress(p); };
  std::vector<PipelineStats> stats;
  try {
    const StopOnInterrupt stop;
    callbacks.stop_requested = stop.flag();
    stats = RunPipelines(source, lanes, callbacks);
  } catch (const Error& e) {
    progress.Finish();
    for (const auto& run : runs) run->Fail(e.what());
    throw;
  }
  progress.Finish();
  return stats;
}

// Finishes every run and returns agreement.json's content: the input, each tracker's counts
// and each pair's agreement. *tables: the trackers' frames.csv; *first_summary: the first
// tracker's summary.json.
nlohmann::json FinishAndCompare(const MeasureSettings& s, const std::vector<std::string>& names, const nlohmann::json& neutral,
                                const VideoInfo& info, const std::vector<std::unique_ptr<MeasureRun>>& runs,
                                const std::vector<PipelineStats>& stats, std::vector<FramesTable>* tables,
                                nlohmann::json* first_summary) {
  nlohmann::json report;
  report["hemiface_version"] = kVersion;
  report["command"] = "compare";
  report["created"] = NowIso8601();
  report["input"] = {{"path", s.input}, {"frames", stats.front().frames}, {"fps", info.fps}};
  if (fs::is_regular_file(s.input)) report["input"]["sha256"] = Sha256OfFile(s.input);
  report["wall_time_s"] = stats.front().wall_s;
  if (!neutral.is_null()) report["neutral"] = neutral;
  report["tracker_order"] = names;
  report["trackers"] = nlohmann::json::object();
  for (size_t k = 0; k < runs.size(); ++k) {
    const nlohmann::json summary = runs[k]->Finish(stats[k]);
    if (k == 0) *first_summary = summary;
    const PipelineStats& st = stats[k];
    report["trackers"][names[k]] = {
        {"folder", names[k]},
        {"frames", st.frames},
        {"success", st.frames_success},
        {"busy_time_s", st.busy_s},
        {"fps", st.busy_s > 0 ? static_cast<double>(st.frames) / st.busy_s : 0.0},
        {"fps_note", "frames / the time this tracker's thread spent tracking, measuring and writing"}};
    tables->push_back(ReadFramesCsv((fs::path(runs[k]->out()) / "frames.csv").string()));
  }
  report["status"] = (*first_summary)["status"];  // every tracker saw the same frames
  report["pairs"] = nlohmann::json::array();
  for (size_t i = 0; i < names.size(); ++i)
    for (size_t j = i + 1; j < names.size(); ++j) {
      nlohmann::json pair = CompareTrackers((*tables)[i], (*tables)[j], runs[i]->tracker().scheme());
      pair["tracker_a"] = names[i];
      pair["tracker_b"] = names[j];
      report["pairs"].push_back(pair);
    }
  return report;
}

// Each tracker's frames tracked and speed, and each pair's agreement, on stdout.
void PrintAgreement(const nlohmann::json& report, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    const auto& t = report["trackers"][name];
    std::printf("%-8s %lld of %lld frames tracked, %.1f fps\n", name.c_str(), static_cast<long long>(t["success"].get<int64_t>()),
                static_cast<long long>(t["frames"].get<int64_t>()), t["fps"].get<double>());
  }
  for (const auto& pair : report["pairs"]) {
    const auto& lm = pair["landmarks"];
    std::printf("%s vs %s: %lld frames both tracked, landmark NME %s", pair["tracker_a"].get<std::string>().c_str(),
                pair["tracker_b"].get<std::string>().c_str(), static_cast<long long>(pair["frames"]["both"].get<int64_t>()),
                lm["mean_nme"].is_null() ? "-" : Field(lm["mean_nme"]).c_str());
    if (pair["measures"].contains("procrustes_asym")) {
      const auto& a = pair["measures"]["procrustes_asym"];
      std::printf(", procrustes_asym ICC(2,1) %s, Pearson %s", a["icc_2_1"].is_null() ? "-" : Field(a["icc_2_1"]).c_str(),
                  a["pearson"].is_null() ? "-" : Field(a["pearson"]).c_str());
    }
    std::printf("\n");
  }
}

}  // namespace

int RunCompare(const std::vector<std::string>& args) {
  MeasureSettings s;
  CompareSettings c;
  po::variables_map vm;
  const po::options_description options = ParseRunCommand("compare", CompareOptions(&s, &c), &s, /*model_option=*/false, args, &vm);
  if (vm.count("help")) {
    PrintCompareHelp(options);
    return 0;
  }
  if (s.input.empty()) throw Error(ErrorKind::kUsage, "missing INPUT (see 'hemiface compare --help')");
  if (s.out.empty()) throw Error(ErrorKind::kUsage, "missing --out DIR (see 'hemiface compare --help')");
  const std::vector<std::string> names = TrackerNames(c.tracker_list);

  TrackerRegistry trackers("tracker");
  RegisterBuiltinTrackers(&trackers);
  MeasureRegistry measures("measure");
  RegisterBuiltinMeasures(&measures);
  for (const std::string& name : names) trackers.Get(name);
  const std::vector<std::string> measure_names = ResolveMeasureNames(s, measures);
  CheckOptionConflicts(vm, names, measure_names);
  ConfigureTrackers(vm, names, c, &s);

  VideoSourceOptions source_options;
  source_options.stills = s.stills;
  source_options.folder_fps = s.folder_fps;
  std::string error;
  if (!source_options.Check(&error)) throw Error(ErrorKind::kUsage, "--fps: " + error);
  auto open_source = [&]() -> std::unique_ptr<VideoSource> { return OpenVideoSource(s.input, source_options); };
  std::unique_ptr<VideoSource> source = CreatePrefetchingSource(open_source());
  const std::string agreement_json = (fs::path(s.out) / "agreement.json").string();
  const std::string agreement_csv = (fs::path(s.out) / "agreement.csv").string();
  if (!s.overwrite && (fs::exists(agreement_json) || fs::exists(agreement_csv)))
    throw Error(ErrorKind::kOutput, "output folder '" + s.out + "' already holds results; pass --overwrite to replace them");

  nlohmann::json neutral;
  const std::vector<std::unique_ptr<MeasureRun>> runs = CreateRuns(&s, names, measure_names, trackers, measures, open_source,
                                                                   source->info(), OptionsToJson(options, vm), &neutral);
  std::vector<std::unique_ptr<ThumbnailKeeper>> keepers;  // each tracker's report's thumbnails
  const std::vector<PipelineStats> stats = RunTrackers(*source, runs, c.no_report, s.quiet, &keepers);
  std::vector<FramesTable> tables;
  nlohmann::json first_summary;
  const nlohmann::json report = FinishAndCompare(s, names, neutral, source->info(), runs, stats, &tables, &first_summary);
  WriteJsonFile(report, agreement_json);
  WriteAgreementCsv(report["pairs"], agreement_csv);
  PrintAgreement(report, names);
  std::cout << "results: " << agreement_json << "\n         " << agreement_csv << "\n";
  const int outcome = RunOutcome(first_summary, s.out);
  if (!c.no_report && (outcome == 0 || outcome == kExitTruncated)) {
    std::vector<const ThumbnailKeeper*> kept;
    for (const auto& k : keepers) kept.push_back(k.get());
    const ReportResult compared = WriteCompareReport(s.out, report, names, tables, kept);
    PrintReport(compared, std::to_string(compared.plots.size()) + " plots; each tracker's report in its folder");
  }
  return outcome;
}

}  // namespace hemiface::cli
