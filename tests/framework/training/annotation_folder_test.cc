#include "framework/training/annotation_folder.h"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "framework/util/errors.h"
#include "tests/support/test_support.h"

using namespace hemiface;
namespace fs = std::filesystem;

using testing::CountTemporaries;
using testing::ErrorOf;

namespace {

std::string Slurp(const std::string& path) { return testing::ReadTextFile(path); }

// A folder with two images (any bytes: nothing decodes them here) and their .pts.
std::string MakeFolder(const std::string& name) {
  const std::string dir = testing::FreshDir(name);
  for (const char* stem : {"a", "b"}) {
    std::ofstream(dir + "/" + stem + ".png") << "not decoded";
    WritePts(dir + "/" + stem + ".pts", testing::RealFace68());
  }
  std::ofstream(dir + "/c.png") << "no pts";
  return dir;
}


}  // namespace

TEST_CASE("ResolveInside: names inside the folder pass; '..', absolute paths and symlinks out are refused") {
  const std::string dir = testing::FreshDir("resolve_inside");
  const std::string root = fs::canonical(dir).string();
  fs::create_directories(dir + "/sub");
  std::ofstream(dir + "/sub/in.png") << "x";
  CHECK(ResolveInside(root, "a.pts") == root + "/a.pts");
  CHECK(ResolveInside(root, "sub/in.png") == root + "/sub/in.png");
  CHECK(ResolveInside(root, "./a.pts") == root + "/a.pts");
  const std::string outside = testing::FreshDir("resolve_inside_outside");
  fs::create_symlink(outside, dir + "/link_out");
  fs::create_symlink(root + "/sub/in.png", dir + "/link_in.png");
  CHECK(ResolveInside(root, "link_in.png") == root + "/sub/in.png");
  struct Case {
    std::string name, message;
  };
  for (const Case& c : {Case{"../x.pts", "refused: '..' in '../x.pts'"}, Case{"sub/../../x.pts", "refused: '..'"},
                        Case{"/etc/passwd", "refused: absolute path '/etc/passwd'"}, Case{"", "refused: empty file name"},
                        Case{"link_out/x.pts", "refused: 'link_out/x.pts' leads outside the folder"},
                        Case{std::string("a\0b", 3), "refused: a file name with a NUL byte"}, Case{".", "leads outside"}}) {
    CAPTURE(c.name);
    ErrorKind kind = ErrorKind::kUsage;
    CHECK(ErrorOf([&] { ResolveInside(root, c.name); }, &kind).find(c.message) != std::string::npos);
    CHECK(kind == ErrorKind::kInput);
  }
}

TEST_CASE("AnnotationFolder: lists images with .pts; a missing folder and a folder without .pts are refused") {
  const std::string dir = MakeFolder("annotation_folder_list");
  const AnnotationFolder folder(dir);
  CHECK(folder.ImageNames() == std::vector<std::string>{"a.png", "b.png"});
  CHECK(folder.images_without_pts() == 1);
  CHECK(folder.ReadPoints("a.png").isApprox(testing::RealFace68()));
  CHECK(ErrorOf([&] { folder.ImagePath("c.png"); }).find("no annotated image 'c.png'") != std::string::npos);
  CHECK(ErrorOf([&] { folder.ImagePath("../a.png"); }).find("refused") != std::string::npos);

  ErrorKind kind = ErrorKind::kUsage;
  CHECK(ErrorOf([&] { AnnotationFolder missing(dir + "/nope"); }, &kind).find("is not a folder") != std::string::npos);
  CHECK(kind == ErrorKind::kInput);
  const std::string empty = testing::FreshDir("annotation_folder_empty");
  std::ofstream(empty + "/x.png") << "x";
  CHECK(ErrorOf([&] { AnnotationFolder none(empty); }, &kind).find("has no image with a .pts file beside it (1 images without one)") !=
        std::string::npos);
  CHECK(kind == ErrorKind::kData);
}

TEST_CASE("AnnotationFolder::Save: writes the .pts, keeps the first original, records the review") {
  const std::string dir = MakeFolder("annotation_folder_save");
  const std::string original_text = Slurp(dir + "/a.pts");
  AnnotationFolder folder(dir);
  Points moved = testing::RealFace68();
  moved(48, 0) += 5.25;
  moved(48, 1) -= 3.5;
  SaveResult first = folder.Save("a.png", PtsText(moved));
  CHECK(first.original_kept);
  CHECK(first.moved_points == 1);
  CHECK(first.moved_last_save == 1);
  CHECK(Slurp(dir + "/a.pts.orig") == original_text);
  CHECK(ReadPts(dir + "/a.pts", 68).isApprox(moved));
  // The .pts is 300-W (1-based) on disk: point 48 of RealFace68 is (231, 277) 0-based.
  CHECK(Slurp(dir + "/a.pts").find("\n237.25 274.5\n") != std::string::npos);

  moved(54, 0) += 1;
  const SaveResult second = folder.Save("a.png", PtsText(moved));
  CHECK(!second.original_kept);
  CHECK(second.moved_points == 2);
  CHECK(second.moved_last_save == 1);
  CHECK(Slurp(dir + "/a.pts.orig") == original_text);

  const auto records = ReadReviewRecords(dir);
  REQUIRE(records.count("a.png") == 1);
  CHECK(records.at("a.png").pts == "a.pts");
  CHECK(records.at("a.png").saves == 2);
  CHECK(records.at("a.png").moved_points == 2);
  CHECK(records.at("a.png").moved_last_save == 1);
  CHECK(!records.at("a.png").first_saved.empty());
  CHECK(records.count("b.png") == 0);
  CHECK(folder.Record("a.png").saves == 2);

  // Saved unchanged: reviewed, nothing moved.
  folder.Save("b.png", PtsText(testing::RealFace68()));
  CHECK(ReadReviewRecords(dir).at("b.png").moved_points == 0);
  CHECK(CountTemporaries(dir) == 0);
}

TEST_CASE("AnnotationFolder::Save: a malformed upload is refused and nothing is written") {
  const std::string dir = MakeFolder("annotation_folder_malformed");
  const std::string before = Slurp(dir + "/a.pts");
  AnnotationFolder folder(dir);
  Points few = testing::RealFace68().topRows(67);
  for (const std::string& bad : {std::string("version: 1\nn_points: 68\n{\n1 2\n"), std::string("hello"), PtsText(few),
                                 std::string("{\n1 nan\n}\n"), std::string()}) {
    CAPTURE(bad);
    ErrorKind kind = ErrorKind::kUsage;
    CHECK(ErrorOf([&] { folder.Save("a.png", bad); }, &kind).find("the uploaded a.pts") != std::string::npos);
    CHECK(kind == ErrorKind::kData);
  }
  CHECK(Slurp(dir + "/a.pts") == before);
  CHECK(!fs::exists(dir + "/a.pts.orig"));
  CHECK(!fs::exists(dir + "/annotations.json"));
  CHECK(ErrorOf([&] { folder.Save("../a.png", before); }).find("refused") != std::string::npos);
}

TEST_CASE("ReadReviewRecords: absent is empty, a broken record is a data error naming the file") {
  const std::string dir = MakeFolder("annotation_records_bad");
  CHECK(ReadReviewRecords(dir).empty());
  std::ofstream(dir + "/annotations.json") << "{\"format\": \"something else\", \"version\": 1, \"images\": {}}";
  ErrorKind kind = ErrorKind::kUsage;
  CHECK(ErrorOf([&] { ReadReviewRecords(dir); }, &kind).find("annotations.json' is not a hemiface annotations record") !=
        std::string::npos);
  CHECK(kind == ErrorKind::kData);
  std::ofstream(dir + "/annotations.json") << "{\"format\": \"hemiface-annotations\", \"version\": 1, \"images\": {\"a.png\": {}}}";
  CHECK(ErrorOf([&] { ReadReviewRecords(dir); }).find("is not a valid annotations record") != std::string::npos);
  CHECK(ErrorOf([&] { AnnotationFolder folder(dir); }).find("is not a valid annotations record") != std::string::npos);
}
