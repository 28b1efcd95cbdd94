#include "backends/replay/replay_tracker.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "framework/io/pts_io.h"
#include "framework/util/csv.h"
#include "framework/util/errors.h"
#include "framework/util/file_hash.h"

namespace hemiface {
namespace fs = std::filesystem;
namespace {

constexpr double kDefaultFps = 25.0;

bool IsDirectory(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec);
}

std::vector<std::string> ListPtsFiles(const std::string& directory) {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(directory))
    if (entry.is_regular_file() && entry.path().extension() == ".pts") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw Error(ErrorKind::kData, "replay folder '" + directory + "' holds no .pts files");
  return files;
}

// Reads rows of a frames.csv / OpenFace CSV in order.
class CsvReplay {
 public:
  CsvReplay(const std::string& path, int num_points) : reader_(path), num_points_(num_points) {
    auto require = [&](const std::string& name) {
      const int c = reader_.Column(name);
      if (c < 0) throw Error(ErrorKind::kData, "replay CSV '" + path + "' lacks column '" + name + "'");
      return c;
    };
    success_column_ = require("success");
    frame_column_ = reader_.Column("frame");
    confidence_column_ = reader_.Column("confidence");
    face_id_column_ = reader_.Column("face_id");
    int x_columns = 0;
    while (reader_.Column("x_" + std::to_string(x_columns)) >= 0) ++x_columns;
    if (x_columns != num_points)
      throw Error(ErrorKind::kData, "replay CSV '" + path + "' has " + std::to_string(x_columns) +
                                        " landmark columns x_0.. but the scheme has " + std::to_string(num_points) +
                                        " points");
    for (int i = 0; i < num_points; ++i) {
      x_columns_.push_back(require("x_" + std::to_string(i)));
      y_columns_.push_back(require("y_" + std::to_string(i)));
    }
    // A pose is read when all six columns are there (OpenFace's; hemiface's frames.csv also
    // has pose_success, 0 or empty where it has no pose).
    for (const char* name : {"pose_Tx", "pose_Ty", "pose_Tz", "pose_Rx", "pose_Ry", "pose_Rz"})
      pose_columns_.push_back(reader_.Column(name));
    if (std::find(pose_columns_.begin(), pose_columns_.end(), -1) != pose_columns_.end()) pose_columns_.clear();
    pose_success_column_ = pose_columns_.empty() ? -1 : reader_.Column("pose_success");
  }

  bool has_pose() const { return !pose_columns_.empty(); }

  // Reads the next row into *result; false at the end of the file.
  bool Next(TrackResult* result) {
    std::vector<std::string>& f = fields_;
    do {
      if (!reader_.Next(&f)) return false;
      if (f.size() != reader_.header().size())
        throw Fail("has " + std::to_string(f.size()) + " fields; the header has " + std::to_string(reader_.header().size()));
    } while (face_id_column_ >= 0 && f[static_cast<size_t>(face_id_column_)] != "0");
    if (frame_column_ >= 0) {
      double frame = 0;
      if (!ParseFiniteDouble(f[static_cast<size_t>(frame_column_)], &frame)) throw Fail("frame is not a number");
      if (have_previous_frame_ && frame != previous_frame_ + 1)
        throw Fail("frame " + f[static_cast<size_t>(frame_column_)] + " follows frame " +
                   std::to_string(static_cast<int64_t>(previous_frame_)) + "; rows must be in order, one per frame");
      previous_frame_ = frame;
      have_previous_frame_ = true;
    }
    double success = 0;
    if (!ParseFiniteDouble(f[static_cast<size_t>(success_column_)], &success) || (success != 0 && success != 1))
      throw Fail("success must be 0 or 1");
    *result = TrackResult();
    if (success == 0) {
      result->message = "replay: success = 0 in the landmark file";
      return true;
    }
    result->confidence = 1.0;
    if (confidence_column_ >= 0 && !ParseFiniteDouble(f[static_cast<size_t>(confidence_column_)], &result->confidence))
      throw Fail("confidence is not a number");
    Points points(num_points_, 2);
    for (int i = 0; i < num_points_; ++i) {
      if (!ParseFiniteDouble(f[static_cast<size_t>(x_columns_[static_cast<size_t>(i)])], &points(i, 0)) ||
          !ParseFiniteDouble(f[static_cast<size_t>(y_columns_[static_cast<size_t>(i)])], &points(i, 1)))
        throw Fail("landmark " + std::to_string(i) + " is not a pair of finite numbers");
    }
    result->landmarks = Landmarks::AllVisible(std::move(points));
    result->success = true;
    ReadPose(f, result);
    return true;
  }

 private:
  // The row's pose into result->reported_pose, if the file has one for it: pose_success is
  // absent or 1, and the six values are there (all empty: no pose for this row).
  void ReadPose(const std::vector<std::string>& f, TrackResult* result) const {
    if (pose_columns_.empty()) return;
    if (pose_success_column_ >= 0) {
      const std::string& text = f[static_cast<size_t>(pose_success_column_)];
      double pose_success = 0;
      if (text.empty()) return;
      if (!ParseFiniteDouble(text, &pose_success) || (pose_success != 0 && pose_success != 1))
        throw Fail("pose_success must be 0, 1 or empty");
      if (pose_success == 0) return;
    }
    size_t empty = 0;
    for (int c : pose_columns_) empty += f[static_cast<size_t>(c)].empty() ? 1 : 0;
    if (empty == pose_columns_.size()) return;
    ReportedPose pose;
    for (size_t k = 0; k < pose_columns_.size(); ++k) {
      double& value = k < 3 ? pose.translation_mm(static_cast<Eigen::Index>(k)) : pose.euler(static_cast<Eigen::Index>(k - 3));
      if (!ParseFiniteDouble(f[static_cast<size_t>(pose_columns_[k])], &value))
        throw Fail(reader_.header()[static_cast<size_t>(pose_columns_[k])] + " is not a finite number");
    }
    result->reported_pose = pose;
  }

  Error Fail(const std::string& what) const {
    return Error(ErrorKind::kData, "replay CSV '" + reader_.path() + "' line " + std::to_string(reader_.line_number()) + ": " + what);
  }

  CsvReader reader_;
  int num_points_;
  int success_column_ = -1, frame_column_ = -1, confidence_column_ = -1, face_id_column_ = -1;
  std::vector<int> x_columns_, y_columns_;
  std::vector<int> pose_columns_;  // pose_Tx .. pose_Rz, or empty: the file has no pose
  int pose_success_column_ = -1;
  std::vector<std::string> fields_;
  double previous_frame_ = 0;
  bool have_previous_frame_ = false;
};

class ReplayTracker final : public Tracker {
 public:
  explicit ReplayTracker(const ReplayTrackerOptions& options)
      : options_(options), scheme_(ResolveLandmarkScheme(options.scheme)) {
    if (!fs::exists(options.landmarks_path))
      throw Error(ErrorKind::kInput, "replay landmarks '" + options.landmarks_path + "' do not exist");
    if (IsDirectory(options.landmarks_path)) {
      format_ = "pts_folder";
      pts_files_ = ListPtsFiles(options.landmarks_path);
    } else {
      format_ = "csv";
      csv_ = std::make_unique<CsvReplay>(options.landmarks_path, scheme_.num_points);
      sha256_ = Sha256OfFile(options.landmarks_path);
    }
  }

  TrackResult Track(const Frame& frame) override {
    return csv_ ? TrackCsv(frame) : TrackPts(frame);
  }

  const LandmarkScheme& scheme() const override { return scheme_; }

  // Nothing carries from frame to frame: a frame's row is found by its index.
  std::optional<std::string> SaveState() const override { return std::string(); }
  void RestoreState(const std::string& state) override {
    if (!state.empty()) throw Error(ErrorKind::kData, "replay: a saved state of another tracker");
  }

  nlohmann::json Describe() const override {
    nlohmann::json j = {{"landmarks_path", options_.landmarks_path}, {"format", format_}, {"scheme", scheme_.name}};
    if (!sha256_.empty()) j["landmarks_sha256"] = sha256_;
    if (!pts_files_.empty()) j["pts_files"] = pts_files_.size();
    if (csv_) j["pose_columns"] = csv_->has_pose();
    return j;
  }

 private:
  TrackResult TrackCsv(const Frame& frame) {
    if (frame.index < next_row_)
      throw Error(ErrorKind::kUsage, "replay: frames must arrive in order");
    TrackResult result;
    while (next_row_ <= frame.index) {
      if (!csv_->Next(&result)) {
        TrackResult missing;
        missing.message = "replay: no landmarks for this frame (the file has " + std::to_string(next_row_) + " rows)";
        return missing;
      }
      ++next_row_;
    }
    return result;
  }

  TrackResult TrackPts(const Frame& frame) {
    std::string file;
    if (!frame.source_name.empty()) {
      file = (fs::path(options_.landmarks_path) / fs::path(frame.source_name).stem()).string() + ".pts";
      if (!fs::exists(file)) {
        TrackResult missing;
        missing.message = "replay: no " + fs::path(file).filename().string() + " for this image";
        return missing;
      }
    } else if (frame.index < static_cast<int64_t>(pts_files_.size())) {
      file = pts_files_[static_cast<size_t>(frame.index)];
    } else {
      TrackResult missing;
      missing.message = "replay: no .pts file for this frame";
      return missing;
    }
    TrackResult result;
    result.landmarks = Landmarks::AllVisible(ReadPts(file, scheme_.num_points));
    result.confidence = 1.0;
    result.success = true;
    return result;
  }

  ReplayTrackerOptions options_;
  LandmarkScheme scheme_;
  std::string format_;
  std::string sha256_;
  std::unique_ptr<CsvReplay> csv_;
  std::vector<std::string> pts_files_;
  int64_t next_row_ = 0;
};

}  // namespace

bool ReplayTrackerOptions::Check(std::string* error) const {
  if (landmarks_path.empty()) {
    if (error) *error = "replay: --landmarks is required (a frames.csv, an OpenFace CSV or a folder of .pts files)";
    return false;
  }
  if (scheme.empty()) {
    if (error) *error = "replay: --scheme must not be empty";
    return false;
  }
  return true;
}

std::unique_ptr<Tracker> CreateReplayTracker(const ReplayTrackerOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  return std::make_unique<ReplayTracker>(options);
}

std::vector<double> ReadReplayTimestamps(const std::string& landmarks_path) {
  std::vector<double> timestamps;
  if (IsDirectory(landmarks_path)) {
    const size_t n = ListPtsFiles(landmarks_path).size();
    for (size_t k = 0; k < n; ++k) timestamps.push_back(static_cast<double>(k) / kDefaultFps);
    return timestamps;
  }
  CsvReader reader(landmarks_path);
  const int t = reader.Column("timestamp");
  const int face_id = reader.Column("face_id");
  std::vector<std::string> fields;
  while (reader.Next(&fields)) {
    if (face_id >= 0 && static_cast<size_t>(face_id) < fields.size() && fields[static_cast<size_t>(face_id)] != "0") continue;
    double value = static_cast<double>(timestamps.size()) / kDefaultFps;
    if (t >= 0 && (static_cast<size_t>(t) >= fields.size() || !ParseFiniteDouble(fields[static_cast<size_t>(t)], &value)))
      throw Error(ErrorKind::kData, "replay CSV '" + landmarks_path + "' line " + std::to_string(reader.line_number()) +
                                        ": timestamp is not a number");
    timestamps.push_back(value);
  }
  if (timestamps.empty()) throw Error(ErrorKind::kData, "replay CSV '" + landmarks_path + "' has no rows");
  return timestamps;
}

}  // namespace hemiface
