// kOptionTable (cli/measure_options.h), the one table of which option belongs to which part of
// a run, against what the parsers declare: every option of the run's option groups has one
// row, in its group's part; the owners the table gives are the option groups' (as --help
// shows them) and the registries' trackers and measures; and the lists derived from it.

#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli/measure_options.h"
#include "tests/support/test_support.h"

namespace hemiface::cli {
namespace {

std::vector<std::string> Names(const po::options_description& options) {
  std::vector<std::string> names;
  for (const auto& option : options.options()) names.push_back(option->long_name());
  return names;
}

// The owners each group of TrackerAndMeasureOptions' --help names ("Trackers dlib, aam and asm:
// ...", "Measure movement (...)"), by option: option -> (part, owners).
std::map<std::string, std::pair<OptionPart, std::vector<std::string>>> OwnersInHelp() {
  MeasureSettings s;
  std::ostringstream help;
  help << TrackerAndMeasureOptions(&s, /*model_option=*/true);
  std::map<std::string, std::pair<OptionPart, std::vector<std::string>>> owners;
  std::pair<OptionPart, std::vector<std::string>> group;
  std::istringstream lines(help.str());
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty() && line[0] != ' ' && line.back() == ':') {
      std::string caption = line.substr(0, line.find_first_of(":("));
      caption.erase(caption.find_last_not_of(' ') + 1);
      const size_t space = caption.find(' ');
      group.first = caption.rfind("Measure", 0) == 0 ? kMeasurePart : kTrackerPart;
      std::string list = caption.substr(space + 1);
      for (size_t at; (at = list.find(" and ")) != std::string::npos;) list.replace(at, 5, ",");
      for (size_t at; (at = list.find(", ")) != std::string::npos;) list.replace(at, 2, ",");
      group.second = SplitList({list});
    } else if (line.rfind("  --", 0) == 0) {
      owners[line.substr(4, line.find(' ', 4) - 4)] = group;
    }
  }
  return owners;
}

// Every option the run's option groups declare, with the part its group is (for the trackers'
// and measures', as their --help group says), in order.
std::vector<std::pair<std::string, OptionPart>> DeclaredOptions() {
  MeasureSettings s;
  MeasureCommandSettings c;
  std::vector<std::pair<std::string, OptionPart>> declared;
  for (const std::string& name : Names(MeasureCommandOptions(&s, &c))) declared.emplace_back(name, kCommandPart);
  for (const std::string& name : Names(RunOptions(&s))) declared.emplace_back(name, kRunPart);
  const auto in_help = OwnersInHelp();
  for (const std::string& name : Names(TrackerAndMeasureOptions(&s, /*model_option=*/true)))
    declared.emplace_back(name, in_help.count(name) ? in_help.at(name).first : kRunPart);
  for (const std::string& name : Names(PoseOptions(&s.pose))) declared.emplace_back(name, kPosePart);
  return declared;
}

TEST_CASE("every option of a run's option groups has one row in kOptionTable, in its group's part") {
  const std::vector<std::pair<std::string, OptionPart>> declared = DeclaredOptions();
  std::set<std::string> names;
  for (const auto& [name, part] : declared) {
    CAPTURE(name);
    CHECK(names.insert(name).second);  // declared once
    const OptionRow* row = FindOption(name);
    REQUIRE(row != nullptr);
    CHECK(row->part == part);
    CHECK(std::count_if(std::begin(kOptionTable), std::end(kOptionTable), [&](const OptionRow& r) { return r.name == name; }) == 1);
  }
  for (const OptionRow& row : kOptionTable) {
    CAPTURE(row.name);
    CHECK(names.count(std::string(row.name)) == 1);  // the table names only declared options
  }
  CHECK(names.size() == std::size(kOptionTable));
  // In the order the groups declare them, so that the table reads as --help does.
  for (size_t k = 0; k < declared.size(); ++k) CHECK(kOptionTable[k].name == declared[k].first);
}

TEST_CASE("the owners of tracker and measure options are those their --help group names, all registered") {
  TrackerRegistry trackers("tracker");
  RegisterBuiltinTrackers(&trackers);
  MeasureRegistry measures("measure");
  RegisterBuiltinMeasures(&measures);
  const auto in_help = OwnersInHelp();
  for (const OptionRow& row : kOptionTable) {
    CAPTURE(row.name);
    const std::vector<std::string> owners = SplitList({std::string(row.owners)});
    if (row.part != kTrackerPart && row.part != kMeasurePart) {
      CHECK(owners.empty());
      continue;
    }
    REQUIRE(in_help.count(std::string(row.name)) == 1);
    CHECK(in_help.at(std::string(row.name)).first == row.part);
    CHECK(in_help.at(std::string(row.name)).second == owners);
    REQUIRE_FALSE(owners.empty());
    for (const std::string& owner : owners) {
      CAPTURE(owner);
      if (row.part == kTrackerPart) CHECK_NOTHROW(trackers.Get(owner));
      else CHECK_NOTHROW(measures.Get(owner));
    }
  }
}

TEST_CASE("the lists derived from kOptionTable") {
  std::set<std::string> resume, not_row, keeps_row, files, pose;
  for (const OptionRow& row : kOptionTable) {
    const std::string name(row.name);
    if (MayDifferOnResume(name)) resume.insert(name);
    if (row.batch == kNotRowOption) not_row.insert(name);
    if (row.batch == kRowOptionKeepsRow) keeps_row.insert(name);
    if (row.names_file) files.insert(name);
    if (row.needs_pose_step) pose.insert(name);
  }
  // The lists as they were before the table (cli/measure_run.cc, batch_command.cc, pose_step.cc).
  CHECK(resume == std::set<std::string>{"help", "input", "out", "resume", "checkpoint-interval", "no-report", "overlay",
                                           "overwrite", "quiet"});
  CHECK(not_row == std::set<std::string>{"help", "input", "out", "resume", "overlay", "overwrite", "quiet"});
  CHECK(keeps_row == std::set<std::string>{"checkpoint-interval"});
  CHECK(files == std::set<std::string>{"model", "landmarks", "neutral-landmarks"});
  CHECK(pose == std::set<std::string>{"texture-max-angle", "max-yaw", "focal-length", "image-size", "write-3d", "tracker-bias",
                                         "turn-calibration", "pose-landmarks"});
  CHECK_FALSE(MayDifferOnResume("trackers"));  // not in the table: compare's own
  CHECK(FindOption("trackers") == nullptr);

  // A file is named by an option's value.
  MeasureSettings s;
  MeasureCommandSettings c;
  po::options_description all;
  all.add(MeasureCommandOptions(&s, &c)).add(RunOptions(&s)).add(TrackerAndMeasureOptions(&s, true)).add(PoseOptions(&s.pose));
  for (const std::string& name : files) CHECK(all.find(name, false).semantic()->max_tokens() == 1);
}

TEST_CASE("the kind of input: what kOptionTable's inputs are checked against") {
  const std::string dir = testing::FreshDir("measure_options_input_kind");
  std::filesystem::create_directories(dir + "/folder");
  std::ofstream(dir + "/video.mp4") << "not looked into";
  std::ofstream(dir + "/landmarks.csv") << "frame\n";
  CHECK(InputKindOf(dir + "/video.mp4", false, false) == kVideoInput);
  CHECK(InputKindOf(dir + "/folder", false, false) == kImageSequenceInput);
  CHECK(InputKindOf(dir + "/folder", true, false) == kStillsInput);
  CHECK(InputKindOf(dir + "/landmarks.csv", false, true) == kLandmarkInput);
  CHECK(InputKindOf(dir + "/folder", false, true) == kLandmarkInput);  // a .pts folder
  // Not told: none, one that does not exist (opening it says so), a video to replay as landmarks
  // (measure says what replay needs).
  CHECK(InputKindOf("", false, false) == 0);
  CHECK(InputKindOf(dir + "/absent.mp4", false, false) == 0);
  CHECK(InputKindOf(dir + "/video.mp4", false, true) == 0);
  // Every option does something for some input; only the image folder's, the tracking's and
  // the timestamps' options are restricted.
  for (const OptionRow& row : kOptionTable) {
    CAPTURE(row.name);
    CHECK((row.inputs & kAnyInput) != 0);
    CHECK((row.inputs == kAnyInput || row.name == "stills" || row.name == "fps" || row.name == "verify-interval" ||
           row.name == "detect-every-frame" || row.name == "neutral-window"));
  }
}

}  // namespace
}  // namespace hemiface::cli
