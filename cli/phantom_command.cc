// `hemiface phantom --out DIR`: a validation video made from a real face photo, with known,
// injected asymmetry, its ground-truth landmarks and the asymmetry injected in every frame.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/core/version.hpp>

#include "backends/builtin_trackers.h"
#include "cli/commands.h"
#include "cli/json_file.h"
#include "cli/option_parsing.h"
#include "framework/io/opencv_io.h"
#include "framework/io/pts_io.h"
#include "framework/phantom/phantom_2d.h"
#include "framework/phantom/phantom_3d.h"
#include "framework/pipeline/frames_csv_writer.h"
#include "framework/util/errors.h"
#include "framework/util/file_hash.h"
#include "framework/util/time_format.h"
#include "framework/util/version.h"

namespace hemiface::cli {
namespace fs = std::filesystem;
namespace {

constexpr const char* kDefaultImage = "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg";
constexpr const char* kOutputFiles[] = {"video.avi", "landmarks.csv", "truth.csv", "phantom.json"};

struct Settings {
  std::string script, image, landmarks, out, render = "auto", face3d;
  bool no_symmetrise = false, overwrite = false;
};

po::options_description PhantomOptions(Settings* s) {
  po::options_description options("Options");
  options.add_options()
      ("help,h", "show this help")
      ("script", po::value(&s->script), "expression script (default: the built-in script shown below)")
      ("image", po::value(&s->image)->default_value(kDefaultImage), "photo of a face, neutral and frontal")
      ("landmarks", po::value(&s->landmarks), "the photo's neutral landmarks (.pts, 68 points; default: the dlib tracker's)")
      ("no-symmetrise", po::bool_switch(&s->no_symmetrise), "keep the photo's own asymmetry in the neutral face (default: warp it to its nearest symmetric shape)")
      ("render", po::value(&s->render)->default_value(s->render), "2d: warp the photo; 3d: a 3-D head that turns (without --script: the built-in 3-D script); auto: 3d for scripts with turn or blend")
      ("face3d", po::value(&s->face3d), "3-D: a face3d folder (ICT-FaceKit), for all 57 of its blendshapes (built in: the 11 the pose step fits)")
      ("out,o", po::value(&s->out), "output folder (required): video.avi, landmarks.csv, truth.csv, phantom.json")
      ("overwrite", po::bool_switch(&s->overwrite), "replace a phantom already in the output folder");
  return options;
}

cv::Mat ReadImage(const std::string& path) {
  if (!fs::is_regular_file(path)) throw Error(ErrorKind::kInput, "cannot read image '" + path + "': no such file");
  cv::Mat image = ReadImageFile(path);
  if (image.empty()) throw Error(ErrorKind::kInput, "cannot read image '" + path + "': not an image OpenCV can decode");
  return image;
}

// The photo's landmarks from the dlib tracker, as `hemiface measure` would find them.
Points PhotoLandmarks(const cv::Mat& image, const std::string& image_path, nlohmann::json* source) {
  nlohmann::json settings;
  const TrackResult result = TrackPhoto("dlib", image, &settings);
  if (!result.success)
    throw Error(ErrorKind::kData, "the dlib tracker found no face in '" + image_path + "' (" + result.message +
                                      "); give its landmarks with --landmarks FILE.pts");
  *source = {{"kind", "tracker"}, {"tracker", "dlib"}, {"confidence", result.confidence}, {"settings", settings}};
  return result.landmarks.points;
}

// Lossless FFV1 when FFmpeg can write it; otherwise OpenCV's own MJPEG writer at quality 95.
std::unique_ptr<VideoFileWriter> OpenVideo(const std::string& path, double fps, cv::Size size, nlohmann::json* description) {
  std::unique_ptr<VideoFileWriter> writer = OpenVideoFileWriter(path, kVideoApiFfmpeg, VideoFourcc('F', 'F', 'V', '1'), fps, size);
  if (writer) {
    *description = {{"codec", "FFV1"}, {"lossless", true}};
    return writer;
  }
  writer = OpenVideoFileWriter(path, kVideoApiOpencvMjpeg, VideoFourcc('M', 'J', 'P', 'G'), fps, size, {kVideoWriterQuality, 95});
  if (!writer) throw Error(ErrorKind::kOutput, "cannot write video '" + path + "' (neither FFV1 nor MJPG)");
  *description = {{"codec", "MJPG"}, {"lossless", false}, {"quality", 95}};
  return writer;
}

nlohmann::json PointsToJson(const Points& points) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < points.rows(); ++i) j.push_back({points(i, 0), points(i, 1)});
  return j;
}

// One phantom frame, from either renderer.
struct PhantomFrame {
  cv::Mat image;
  Points landmarks;
  double injected = 0;
  bool has_pose = false;  // 3-D: the pose below is the truth
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero(), euler = Eigen::Vector3d::Zero();
};

nlohmann::json SegmentsToJson(const PhantomScript& script) {
  nlohmann::json j = nlohmann::json::array();
  for (const PhantomSegment& s : script.segments)
  {
    nlohmann::json segment = {{"line", s.line},         {"seconds", s.duration_s}, {"expression", ToString(s.expression)},
                              {"side", ToString(s.side)}, {"amount", s.amount},      {"dx", s.dx},
                              {"dy", s.dy}};
    const char* angles[3] = {"pitch", "yaw", "roll"};
    for (int axis = 0; axis < 3; ++axis)
      if (s.turn_given[static_cast<size_t>(axis)]) segment[angles[axis]] = s.turn_deg(axis);
    for (const auto& [name, weight] : s.blend) segment["blend"][name] = weight;
    j.push_back(segment);
  }
  return j;
}

void PrintPhantomHelp(const po::options_description& options) {
  std::cout << "usage: hemiface phantom [--script FILE] [--render auto|2d|3d] [--image FILE] [--landmarks FILE.pts] --out DIR\n"
               "                        [--overwrite]\n\n"
               "Turns a face photo into a video of scripted expressions with known, injected asymmetry: a 2-D\n"
               "warp of the photo, or (--render 3d, or a script with turn or blend) a 3-D head that turns.\n"
               "Writes DIR/video.avi, its ground-truth landmarks DIR/landmarks.csv (frames.csv format, for\n"
               "'hemiface measure DIR/video.avi --tracker replay --landmarks DIR/landmarks.csv'), the injected\n"
               "asymmetry per frame DIR/truth.csv, and the settings DIR/phantom.json.\n"
            << options << "\nThe default script (the format is described in docs/phantom.md, 'Script'):\n\n"
            << kDefaultPhantomScript << "\nThe default 3-D script (--render 3d):\n\n" << kDefault3dPhantomScript;
}

// The script to play, and which renderer plays it.
struct ChosenScript {
  PhantomScript script;
  std::string text;  // as read, for phantom.json
  std::string name;  // in messages: its file, or which built-in one
  bool three_d = false;
};

// --script, or the built-in script of --render, and the renderer it needs; throws
// Error(kUsage) for options that do not go with it.
ChosenScript ChooseScript(const Settings& s) {
  if (s.render != "auto" && s.render != "2d" && s.render != "3d")
    throw Error(ErrorKind::kUsage, "--render: expected auto, 2d or 3d, got '" + s.render + "'");
  ChosenScript chosen;
  chosen.text = s.render == "3d" ? kDefault3dPhantomScript : kDefaultPhantomScript;
  chosen.name = s.script.empty() ? (s.render == "3d" ? "default 3-D script" : "default script") : s.script;
  chosen.script = s.script.empty() ? ParsePhantomScript(chosen.text, chosen.name) : ReadPhantomScript(s.script, &chosen.text);
  chosen.three_d = s.render == "3d" || (s.render == "auto" && chosen.script.Is3d());
  if (s.render == "2d" && chosen.script.Is3d())
    throw Error(ErrorKind::kUsage, "'" + chosen.name + "' turns the head or uses blendshapes, which needs --render 3d");
  if (!chosen.three_d && !s.face3d.empty()) throw Error(ErrorKind::kUsage, "--face3d is for 3-D phantoms (--render 3d)");
  if (chosen.three_d && s.no_symmetrise) throw Error(ErrorKind::kUsage, "--no-symmetrise is for 2-D phantoms");
  return chosen;
}

// The photo's neutral landmarks: --landmarks, else the dlib tracker's; *source says which.
Points NeutralLandmarks(const Settings& s, const cv::Mat& image, nlohmann::json* source) {
  if (s.landmarks.empty()) return PhotoLandmarks(image, s.image, source);
  Points points = ReadPts(s.landmarks, 68);
  *source = {{"kind", "pts"}, {"path", s.landmarks}, {"sha256", Sha256OfFile(s.landmarks)}};
  return points;
}

// Either renderer behind one Render: the 3-D head, or the 2-D warp of the photo (checked on
// construction not to fold the image at any frame of the script).
class FrameRenderer {
 public:
  FrameRenderer(const ChosenScript& chosen, const cv::Mat& image, const Points& photo_landmarks, const FaceMesh3d& mesh,
                bool symmetrise)
      : mesh_(mesh) {
    options_.symmetrise = symmetrise;
    if (chosen.three_d) {
      solid_ = std::make_unique<Phantom3dRenderer>(image, photo_landmarks, mesh, BuiltinFaceModel3d());
    } else {
      flat_ = std::make_unique<PhantomRenderer>(image, photo_landmarks, options_);
      for (int64_t k = 0; k < chosen.script.FrameCount(); ++k) flat_->CheckUnfolded(PhantomStateAt(chosen.script, k));
    }
  }

  PhantomFrame Render(const PhantomState& state) const {
    PhantomFrame frame;
    if (solid_) {
      Phantom3dFrame f = RenderPhantom3dState(*solid_, mesh_, state);
      frame.image = std::move(f.image);
      frame.landmarks = std::move(f.landmarks);
      frame.injected = f.injected_asymmetry;
      frame.has_pose = true;
      frame.translation_mm = f.translation_mm;
      frame.euler = f.euler;
    } else {
      frame.image = flat_->Render(state);
      frame.landmarks = flat_->Landmarks(state);
      frame.injected = flat_->InjectedAsymmetry(state);
    }
    return frame;
  }

  // phantom.json's description of the renderer and of its injected_asym.
  void Describe(const std::string& face3d, nlohmann::json* settings) const {
    if (solid_) {
      (*settings)["renderer"] = solid_->Describe();
      (*settings)["blendshapes"] = {{"smile", "mouthSmile_L/_R"}, {"brow", "browInnerUp_L/_R + browOuterUp_L/_R"},
                                    {"eye_close", "eyeBlink_L/_R"}, {"mouth_pull", "mouthStretch_L/_R"},
                                    {"available", mesh_.expressions.size()}, {"face3d", face3d}};
      (*settings)["injected_asym"] =
          "RMS over the iBUG 68 mirror pairs (l, r) and midline points (m, m) of |d_l - Reflect(d_r)| / 2, divided by the "
          "neutral inter-ocular distance |p45 - p36|; d = the blendshapes' displacement of the landmark vertices in the "
          "head frame seen from the front (x, y), pose excluded; Reflect negates x";
    } else {
      (*settings)["neutral"] = {{"symmetrised", options_.symmetrise}, {"points", PointsToJson(flat_->neutral())}};
      (*settings)["model"] = options_.model.ToJson();
      (*settings)["injected_asym"] =
          "RMS over the iBUG 68 mirror pairs (l, r) and midline points (m, m) of |d_l - Reflect(d_r)| / 2, divided by the "
          "neutral inter-ocular distance |p45 - p36|; d = displacement from neutral excluding the pan, Reflect negates the "
          "component along the eye line";
    }
  }

 private:
  const FaceMesh3d& mesh_;
  PhantomRendererOptions options_;
  std::unique_ptr<PhantomRenderer> flat_;
  std::unique_ptr<Phantom3dRenderer> solid_;
};

std::string OutputFile(const std::string& out, const char* name) { return (fs::path(out) / name).string(); }

// Creates the output folder; without --overwrite, refuses one that holds a phantom.
void PrepareOutputFolder(const Settings& s) {
  std::error_code ec;
  fs::create_directories(s.out, ec);
  if (ec || !fs::is_directory(s.out)) throw Error(ErrorKind::kOutput, "cannot create output folder '" + s.out + "'");
  if (!s.overwrite)
    for (const char* name : kOutputFiles)
      if (fs::exists(OutputFile(s.out, name)))
        throw Error(ErrorKind::kOutput, "output folder '" + s.out + "' already holds a phantom; pass --overwrite to replace it");
  // phantom.json is written last, so a folder with it holds a complete phantom.
  fs::remove(OutputFile(s.out, "phantom.json"), ec);
}

// truth.csv's row of frame k.
std::string TruthRow(int64_t k, const PhantomState& state, bool three_d, double injected) {
  char row[320];
  int n = std::snprintf(row, sizeof(row), "%lld,%.6f,%d,%s,%s,%.6f,%.6f,%.4f,%.4f,", static_cast<long long>(k),
                        state.timestamp_s, state.segment, ToString(state.expression), ToString(state.side),
                        state.amount_left, state.amount_right, state.pan.x(), state.pan.y());
  if (three_d)
    n += std::snprintf(row + n, sizeof(row) - static_cast<size_t>(n), "%.4f,%.4f,%.4f,", state.euler_deg.x(),
                       state.euler_deg.y(), state.euler_deg.z());
  std::snprintf(row + n, sizeof(row) - static_cast<size_t>(n), "%.9g\n", injected);
  return row;
}

// landmarks.csv's row of frame k: its true landmarks, as a tracker that found them would
// give them, and in 3-D its true pose.
void WriteLandmarksRow(int64_t k, const PhantomState& state, const PhantomFrame& rendered, bool three_d, FramesCsvWriter* csv) {
  Frame frame;
  frame.index = k;
  frame.timestamp_s = state.timestamp_s;
  TrackResult track;
  track.success = true;
  track.confidence = 1.0;
  track.landmarks = Landmarks::AllVisible(rendered.landmarks);
  std::vector<MeasureResult> pose(three_d ? 1 : 0);
  if (three_d) {
    pose[0].valid = true;
    pose[0].values = {1, rendered.translation_mm.x(), rendered.translation_mm.y(), rendered.translation_mm.z(),
                      rendered.euler.x(), rendered.euler.y(), rendered.euler.z()};
  }
  csv->Consume(frame, track, pose);
}

// Renders every frame of the script into OUT/video.avi, landmarks.csv and truth.csv; returns
// the video's description for phantom.json.
nlohmann::json WriteFrames(const std::string& out, const ChosenScript& chosen, const FrameRenderer& renderer, const cv::Mat& image) {
  const bool three_d = chosen.three_d;
  nlohmann::json video;
  const std::unique_ptr<VideoFileWriter> writer = OpenVideo(OutputFile(out, "video.avi"), chosen.script.fps, image.size(), &video);
  // 3-D: the true pose in landmarks.csv, with OpenFace's names (so a replay compares it).
  const std::vector<std::string> pose_columns = {"pose_success", "pose_Tx", "pose_Ty", "pose_Tz", "pose_Rx", "pose_Ry", "pose_Rz"};
  FramesCsvWriter landmarks_csv(OutputFile(out, "landmarks.csv"), 68,
                                three_d ? std::vector<std::vector<std::string>>{pose_columns} : std::vector<std::vector<std::string>>{});
  std::ofstream truth(OutputFile(out, "truth.csv"));
  if (!truth) throw Error(ErrorKind::kOutput, "cannot create '" + OutputFile(out, "truth.csv") + "'");
  truth << "frame,timestamp,segment,expression,side,amount_left,amount_right,pan_x,pan_y,"
        << (three_d ? "pitch_deg,yaw_deg,roll_deg," : "") << "injected_asym\n";
  for (int64_t k = 0; k < chosen.script.FrameCount(); ++k) {
    const PhantomState state = PhantomStateAt(chosen.script, k);
    const PhantomFrame rendered = renderer.Render(state);
    writer->Write(rendered.image);
    WriteLandmarksRow(k, state, rendered, three_d, &landmarks_csv);
    truth << TruthRow(k, state, three_d, rendered.injected);
  }
  writer->Close();
  landmarks_csv.Close();
  truth.close();
  if (!truth) throw Error(ErrorKind::kOutput, "write error on '" + OutputFile(out, "truth.csv") + "'");
  if (!fs::is_regular_file(OutputFile(out, "video.avi")) || fs::file_size(OutputFile(out, "video.avi")) == 0)
    throw Error(ErrorKind::kOutput, "write error on '" + OutputFile(out, "video.avi") + "'");
  video["file"] = "video.avi";
  video["width"] = image.cols;
  video["height"] = image.rows;
  return video;
}

}  // namespace

int RunPhantom(const std::vector<std::string>& args) {
  Settings s;
  const po::options_description options = PhantomOptions(&s);
  po::variables_map vm;
  ParseStrict("phantom", args, options, po::positional_options_description(), &vm);
  if (vm.count("help")) {
    PrintPhantomHelp(options);
    return 0;
  }
  if (s.out.empty()) throw Error(ErrorKind::kUsage, "missing --out DIR (see 'hemiface phantom --help')");

  // Validate and read everything before touching the output folder.
  const ChosenScript chosen = ChooseScript(s);
  FaceMesh3d mesh = BuiltinFaceMesh3d();
  if (!s.face3d.empty()) AddFace3dExpressions(s.face3d, &mesh);
  if (chosen.three_d) CheckPhantom3dScript(chosen.script, mesh, chosen.name);
  const cv::Mat image = ReadImage(s.image);
  nlohmann::json photo_source;
  const Points photo_landmarks = NeutralLandmarks(s, image, &photo_source);
  const FrameRenderer renderer(chosen, image, photo_landmarks, mesh, !s.no_symmetrise);

  PrepareOutputFolder(s);
  const nlohmann::json video = WriteFrames(s.out, chosen, renderer, image);

  const int64_t frames = chosen.script.FrameCount();
  nlohmann::json settings;
  settings["hemiface_version"] = kVersion;
  settings["command"] = "phantom";
  settings["created"] = NowIso8601();
  settings["script"] = {{"source", s.script.empty() ? "built-in default" : s.script}, {"text", chosen.text},
                        {"segments", SegmentsToJson(chosen.script)}};
  settings["image"] = {{"path", s.image}, {"sha256", Sha256OfFile(s.image)}, {"width", image.cols}, {"height", image.rows}};
  settings["photo_landmarks"] = photo_source;
  settings["photo_landmarks"]["points"] = PointsToJson(photo_landmarks);
  settings["render"] = chosen.three_d ? "3d" : "2d";
  renderer.Describe(s.face3d, &settings);
  settings["fps"] = chosen.script.fps;
  settings["frames"] = frames;
  settings["duration_s"] = chosen.script.DurationSeconds();
  settings["video"] = video;
  settings["options"] = OptionsToJson(options, vm);
  settings["versions"] = {{"hemiface", kVersion}, {"opencv", CV_VERSION}};
  WriteJsonFile(settings, OutputFile(s.out, "phantom.json"));

  std::cout << "phantom: " << frames << " frames at " << chosen.script.fps << " fps, " << image.cols << "x" << image.rows << ", "
            << video["codec"].get<std::string>() << (video["lossless"].get<bool>() ? " (lossless)" : "") << "\n"
            << "video:     " << OutputFile(s.out, "video.avi") << "\n"
            << "landmarks: " << OutputFile(s.out, "landmarks.csv") << "\n"
            << "truth:     " << OutputFile(s.out, "truth.csv") << "\n"
            << "settings:  " << OutputFile(s.out, "phantom.json") << "\n";
  return 0;
}

}  // namespace hemiface::cli
