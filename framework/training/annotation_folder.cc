#include "framework/training/annotation_folder.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "framework/util/errors.h"
#include "framework/util/time_format.h"

namespace hemiface {
namespace fs = std::filesystem;
namespace {

constexpr const char kRecordFile[] = "annotations.json";

[[noreturn]] void Refuse(const std::string& why) { throw Error(ErrorKind::kInput, "refused: " + why); }

std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::kInput, "cannot read '" + path + "'");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

int CountMoved(const Points& a, const Points& b) {
  int moved = 0;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    if ((a.row(i) - b.row(i)).cwiseAbs().maxCoeff() > kMovedTolerancePx) ++moved;
  return moved;
}

nlohmann::json RecordsToJson(const std::map<std::string, ReviewRecord>& records) {
  nlohmann::json images = nlohmann::json::object();
  for (const auto& [name, r] : records)
    images[name] = {{"pts", r.pts},
                    {"saves", r.saves},
                    {"first_saved", r.first_saved},
                    {"last_saved", r.last_saved},
                    {"moved_points", r.moved_points},
                    {"moved_last_save", r.moved_last_save}};
  return {{"format", "hemiface-annotations"},
          {"version", 1},
          {"note", "images reviewed in 'hemiface annotate'; moved_points: points that differ from NAME.pts.orig, the "
                   "landmarks before the first save"},
          {"images", images}};
}

}  // namespace

std::string ResolveInside(const std::string& root, const std::string& relative) {
  if (relative.empty()) Refuse("empty file name");
  if (relative.find('\0') != std::string::npos) Refuse("a file name with a NUL byte");
  const fs::path path(relative);
  if (path.is_absolute() || path.has_root_name() || path.has_root_directory())
    Refuse("absolute path '" + relative + "'; names are relative to the folder");
  for (const fs::path& part : path)
    if (part == "..") Refuse("'..' in '" + relative + "'");
  std::error_code ec;
  const fs::path resolved = fs::weakly_canonical(fs::path(root) / path, ec);
  if (ec) Refuse("cannot resolve '" + relative + "': " + ec.message());
  const fs::path inside = resolved.lexically_relative(root);
  if (inside.empty() || inside == "." || *inside.begin() == "..")
    Refuse("'" + relative + "' leads outside the folder (a symlink?)");
  return resolved.string();
}

std::map<std::string, ReviewRecord> ReadReviewRecords(const std::string& directory) {
  const std::string path = (fs::path(directory) / kRecordFile).string();
  std::map<std::string, ReviewRecord> records;
  if (!fs::exists(path)) return records;
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::kInput, "cannot read '" + path + "'");
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("format").get<std::string>() != "hemiface-annotations")
      throw Error(ErrorKind::kData, "'" + path + "' is not a hemiface annotations record (format)");
    if (j.at("version").get<int>() != 1)
      throw Error(ErrorKind::kData, "'" + path + "' has version " + j.at("version").dump() + "; this hemiface reads version 1");
    for (const auto& [name, r] : j.at("images").items()) {
      ReviewRecord record;
      record.pts = r.at("pts").get<std::string>();
      record.saves = r.at("saves").get<int>();
      record.first_saved = r.at("first_saved").get<std::string>();
      record.last_saved = r.at("last_saved").get<std::string>();
      record.moved_points = r.at("moved_points").get<int>();
      record.moved_last_save = r.at("moved_last_save").get<int>();
      records[name] = record;
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorKind::kData, "'" + path + "' is not a valid annotations record: " + e.what());
  }
  return records;
}

AnnotationFolder::AnnotationFolder(const std::string& directory, int num_points) : num_points_(num_points) {
  std::error_code ec;
  if (!fs::is_directory(directory, ec)) throw Error(ErrorKind::kInput, "'" + directory + "' is not a folder");
  root_ = fs::canonical(directory, ec).string();
  if (ec) throw Error(ErrorKind::kInput, "cannot resolve folder '" + directory + "': " + ec.message());
  for (const AnnotatedImage& image : ListAnnotatedImages(root_, &without_pts_))
    images_[fs::path(image.image).filename().string()] = image;
  if (images_.empty())
    throw Error(ErrorKind::kData, "'" + directory + "' has no image with a .pts file beside it (" +
                                      std::to_string(without_pts_) +
                                      " images without one); 'hemiface select-frames --annotate dlib' writes them");
  ReadReviewRecords(root_);
}

std::vector<std::string> AnnotationFolder::ImageNames() const {
  std::vector<std::string> names;
  for (const auto& entry : images_) names.push_back(entry.first);
  return names;
}

std::string AnnotationFolder::ImagePath(const std::string& name) const {
  const std::string resolved = ResolveInside(root_, name);
  if (images_.count(name) == 0) throw Error(ErrorKind::kInput, "no annotated image '" + name + "' in the folder");
  return resolved;
}

std::string AnnotationFolder::PtsPath(const std::string& name) const {
  ImagePath(name);
  return ResolveInside(root_, fs::path(images_.at(name).pts).filename().string());
}

Points AnnotationFolder::ReadPoints(const std::string& name) const { return ReadPts(PtsPath(name), num_points_); }

ReviewRecord AnnotationFolder::Record(const std::string& name) const {
  ImagePath(name);
  std::lock_guard<std::mutex> lock(mutex_);
  const auto records = ReadReviewRecords(root_);
  const auto found = records.find(name);
  return found == records.end() ? ReviewRecord() : found->second;
}

SaveResult AnnotationFolder::Save(const std::string& name, const std::string& pts_text) {
  const std::string pts_path = PtsPath(name);
  const std::string pts_name = fs::path(pts_path).filename().string();
  std::istringstream in(pts_text);
  const Points uploaded = ReadPts(in, "the uploaded " + pts_name, num_points_);

  std::lock_guard<std::mutex> lock(mutex_);
  SaveResult result;
  const Points current = ReadPts(pts_path, num_points_);
  const std::string original_path = ResolveInside(root_, pts_name + ".orig");
  if (!fs::exists(original_path)) {
    WriteFileAtomically(original_path, ReadFileBytes(pts_path));
    result.original_kept = true;
  }
  const Points original = ReadPts(original_path, num_points_);
  WriteFileAtomically(pts_path, PtsText(uploaded));
  result.moved_last_save = CountMoved(uploaded, current);
  result.moved_points = CountMoved(uploaded, original);

  std::map<std::string, ReviewRecord> records = ReadReviewRecords(root_);
  ReviewRecord& record = records[name];
  const std::string now = NowIso8601();
  record.pts = pts_name;
  if (record.saves == 0) record.first_saved = now;
  record.saves += 1;
  record.last_saved = now;
  record.moved_points = result.moved_points;
  record.moved_last_save = result.moved_last_save;
  WriteFileAtomically((fs::path(root_) / kRecordFile).string(), RecordsToJson(records).dump(2) + "\n");
  return result;
}

}  // namespace hemiface
