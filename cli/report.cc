#include "cli/report.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "cli/json_file.h"
#include "cli/report_thumbnails.h"
#include "cli/shell_quote.h"
#include "framework/geometry/landmark_scheme.h"
#include "framework/io/frames_table.h"
#include "framework/io/opencv_io.h"
#include "framework/io/video_source.h"
#include "framework/util/errors.h"

namespace hemiface::cli {
namespace fs = std::filesystem;
std::string HtmlEscaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

std::string FormatNumber(double v, const char* format) {
  if (!std::isfinite(v)) return "";
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), format, v);
  return buffer;
}

std::string JsonText(const nlohmann::json& v) {
  if (v.is_number_float()) return FormatNumber(v.get<double>());
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

std::string GnuplotQuoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

namespace {

// "procrustes, texture, ..." from summary.json's measures.
std::string MeasureNames(const nlohmann::json& summary) {
  std::string names;
  if (summary.contains("measures") && summary["measures"].is_array())
    for (const auto& m : summary["measures"]) names += (names.empty() ? "" : ", ") + m.value("name", std::string("?"));
  return names;
}

struct Series {
  std::map<std::string, int> column;  // name -> 1-based column in series.tsv
  std::map<std::string, int64_t> count;

  // Whether series.tsv has the column and it has values.
  bool Has(const std::string& name) const { return column.count(name) > 0 && count.count(name) > 0; }
  // The column's number, as gnuplot's `using` takes it.
  std::string Using(const std::string& name) const { return std::to_string(column.at(name)); }
};

// plots/series.tsv: time then the plotted columns, NaN where a frame has no value.
Series WriteSeries(const FramesTable& table, double fps, const std::string& path) {
  const std::vector<std::string> wanted = {"procrustes_asym", "texture_asym_mean", "movement_left", "movement_right",
                                           "movement", "procrustes_asym_image", "pose_Rx", "pose_Ry", "pose_Rz"};
  std::vector<int> source;
  Series series;
  std::ofstream out(path);
  if (!out) throw Error(ErrorKind::kOutput, "cannot write '" + path + "'");
  out << "# time_s";
  for (const std::string& name : wanted) {
    const auto it = std::find(table.value_columns.begin(), table.value_columns.end(), name);
    if (it == table.value_columns.end()) continue;
    source.push_back(static_cast<int>(it - table.value_columns.begin()));
    series.column[name] = static_cast<int>(source.size()) + 1;
    out << "\t" << name;
  }
  out << "\n";
  for (size_t r = 0; r < table.frame.size(); ++r) {
    out << FormatNumber(fps > 0 ? static_cast<double>(table.frame[r]) / fps : static_cast<double>(table.frame[r]), "%.6f");
    for (size_t k = 0; k < source.size(); ++k) {
      const double v = table.values[static_cast<size_t>(source[k])][r];
      out << "\t" << (std::isfinite(v) ? FormatNumber(v, "%.9g") : "NaN");
      if (std::isfinite(v)) ++series.count[table.value_columns[static_cast<size_t>(source[k])]];
    }
    out << "\n";
  }
  if (!out.flush()) throw Error(ErrorKind::kOutput, "cannot write '" + path + "'");
  return series;
}

// Runs gnuplot on `body` once for PNG and once for SVG output; true if both files exist.
// Writes NAME.gp: `body` drawn once to NAME.png and once to NAME.svg.
void WritePlotScript(const std::string& dir, const std::string& name, const std::string& body) {
  const std::string script = (fs::path(dir) / (name + ".gp")).string();
  std::ofstream out(script);
  // reset: the report runs every script in one gnuplot process, where a setting of one plot
  // (a y2 axis, a square aspect ratio) would otherwise carry over into the next.
  out << "reset\nset datafile separator '\\t'\nset datafile missing 'NaN'\nset key top left\nset grid\n";
  out << "set terminal png size 960,480\nset output " << GnuplotQuoted(name + ".png") << "\n" << body << "\n";
  out << "set terminal svg size 960,480\nset output " << GnuplotQuoted(name + ".svg") << "\n" << body << "\nset output\n";
  if (!out.flush()) throw Error(ErrorKind::kOutput, "cannot write '" + script + "'");
}

bool PlotDrawn(const std::string& dir, const std::string& name) {
  return fs::exists(fs::path(dir) / (name + ".png")) && fs::exists(fs::path(dir) / (name + ".svg"));
}

// Starts gnuplot in `dir` on the scripts NAME.gp of `names`, in one process (gnuplot runs
// its file arguments in turn), output to `log`, through /bin/sh; its pid, or -1.
pid_t SpawnGnuplot(const std::string& gnuplot, const std::string& dir, const std::vector<std::string>& names,
                   const std::string& log) {
  std::string command = "cd " + ShellQuoted(fs::absolute(dir).string()) + " && exec " + ShellQuoted(gnuplot);
  for (const std::string& name : names) command += " " + ShellQuoted(name + ".gp");
  command += " > " + ShellQuoted(log) + " 2>&1 < /dev/null";
  const char* argv[] = {"sh", "-c", command.c_str(), nullptr};
  pid_t pid = -1;
  if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char* const*>(argv), environ) != 0) return -1;
  return pid;
}

// Waits for `pid`; true if it exited with 0.
bool WaitFor(pid_t pid) {
  if (pid <= 0) return false;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// SpawnGnuplot and WaitFor.
bool RunGnuplotOn(const std::string& gnuplot, const std::string& dir, const std::vector<std::string>& names,
                  const std::string& log) {
  return WaitFor(SpawnGnuplot(gnuplot, dir, names, log));
}

}  // namespace

std::string FindGnuplot() {
  if (const char* forced = std::getenv("HEMIFACE_GNUPLOT")) return access(forced, X_OK) == 0 ? std::string(forced) : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = (fs::path(dir.empty() ? "." : dir) / "gnuplot").string();
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

namespace {

const std::vector<double>* Column(const FramesTable& table, const std::string& name) {
  const auto it = std::find(table.value_columns.begin(), table.value_columns.end(), name);
  return it == table.value_columns.end() ? nullptr : &table.values[static_cast<size_t>(it - table.value_columns.begin())];
}

// What the pose step did, in a sentence and its counts; empty without it.
std::string PoseHtml(const nlohmann::json& summary) {
  const nlohmann::json pose = summary.value("pose", nlohmann::json());
  if (!pose.is_object() || !pose.contains("run_counts")) {
    return "<h2>Head pose</h2>\n<p>No pose step (<code>--pose-correction none</code>): the measures are of the image "
           "plane, where a turned head looks asymmetric.</p>\n";
  }
  const nlohmann::json& counts = pose["run_counts"];
  std::ostringstream html;
  html << "<h2>Head pose</h2>\n<p>After the tracker, the head's 3-D pose was fitted to each frame's landmarks (a 3-D model "
          "of the 68 points, perspective camera), and <code>procrustes_asym</code> measures the face as seen from the front: "
          "each landmark put back into the head's own frame, so that turning the head changes it far less than it changes "
          "the image (<code>procrustes_asym_image</code>). The jaw contour is the exception: its points slide along the "
          "outline as the head turns, and still raise the value on turned frames, less so where the tracker's own "
          "placement under a turn is known and removed (below). Movement is measured in the head's "
          "frame (turning is not movement); texture compares only the parts of the face that face the camera "
          "(<code>texture_pairs_used</code>).</p>\n<table>\n";
  const nlohmann::json bias = pose.value("tracker_bias", nlohmann::json("none"));
  html << "<tr><td>the tracker's own placement under a turn, removed (<code>--tracker-bias</code>)</td><td>"
       << (bias.is_object() ? HtmlEscaped(bias.value("name", std::string("?"))) + " (measured on " +
                                  std::to_string(bias.value("faces", 0)) + " 3-D phantom faces)"
                            : std::string("none"))
       << "</td></tr>\n";
  const bool exact = pose.contains("fit") && pose["fit"].value("symmetric_identity", false);
  html << "<tr><td>the landmarks, for the fit of the face's shape (<code>--pose-landmarks</code>)</td><td>"
       << (exact ? "exact: the 3-D model's own points (a weak prior, the shape kept mirror-symmetric)"
                 : "a tracker's (a strong prior holds the shape near the mean face)")
       << "</td></tr>\n";
  html << "<tr><td>frames fitted</td><td>" << JsonText(counts["fitted"]) << "</td></tr>\n"
       << "<tr><td>frames without values: " << HtmlEscaped(counts.value("excluded_reason", std::string("excluded"))) << "</td><td>"
       << JsonText(counts["excluded"]) << "</td></tr>\n"
       << "<tr><td>frames whose fit failed</td><td>" << JsonText(counts["failed"]) << "</td></tr>\n";
  for (const auto& [reason, n] : counts["failure_reasons"].items())
    html << "<tr><td>&nbsp;&nbsp;" << HtmlEscaped(reason) << "</td><td>" << JsonText(n) << "</td></tr>\n";
  html << "</table>\n";
  return html.str();
}

}  // namespace

void WriteHtmlFile(const std::string& path, const std::string& html) {
  std::ofstream out(path);
  out << html;
  if (!out.flush()) throw Error(ErrorKind::kOutput, "cannot write '" + path + "'");
}

fs::path CreatePlotsDir(const std::string& folder) {
  const fs::path dir = fs::path(folder) / "plots";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(ErrorKind::kOutput, "cannot create '" + dir.string() + "'");
  return dir;
}

std::string PlotsHtml(const std::vector<std::string>& plots) {
  std::string html;
  for (const std::string& png : plots) {
    const std::string name = fs::path(png).stem().string();
    html += "<p><img src=\"plots/" + name + ".png\" alt=\"" + name + "\"><br><a href=\"plots/" + name + ".svg\">" + name +
            ".svg</a></p>\n";
  }
  return html;
}

ReportResult WriteCompareReport(const std::string& folder, const nlohmann::json& agreement,
                                const std::vector<std::string>& trackers, const std::vector<FramesTable>& tables,
                                const std::vector<const ThumbnailKeeper*>& kept) {
  ReportResult result;
  std::vector<std::string> notes;
  for (size_t k = 0; k < trackers.size(); ++k) {
    const ReportResult own = WriteReport((fs::path(folder) / trackers[k]).string(), k < kept.size() ? kept[k] : nullptr);
    if (!own.note.empty() && std::find(notes.begin(), notes.end(), own.note) == notes.end()) notes.push_back(own.note);
  }
  const fs::path plots_dir = CreatePlotsDir(folder);
  const double fps = agreement.value("/input/fps"_json_pointer, 0.0);
  std::vector<std::pair<std::string, std::string>> plots;
  // procrustes_asym of every tracker by frame index (rows of the first table).
  {
    std::map<int64_t, std::vector<double>> by_frame;
    for (size_t k = 0; k < tables.size(); ++k) {
      const std::vector<double>* v = Column(tables[k], "procrustes_asym");
      for (size_t r = 0; r < tables[k].frame.size(); ++r) {
        std::vector<double>& row = by_frame[tables[k].frame[r]];
        row.resize(tables.size(), std::nan(""));
        if (v) row[k] = (*v)[r];
      }
    }
    std::ofstream out(plots_dir / "trackers.tsv");
    out << "# time_s";
    for (const std::string& t : trackers) out << "\t" << t;
    out << "\n";
    for (const auto& [frame, row] : by_frame) {
      out << FormatNumber(fps > 0 ? static_cast<double>(frame) / fps : static_cast<double>(frame), "%.6f");
      for (double v : row) out << "\t" << (std::isfinite(v) ? FormatNumber(v, "%.9g") : "NaN");
      out << "\n";
    }
    if (!out.flush()) throw Error(ErrorKind::kOutput, "cannot write trackers.tsv");
    std::string body = "set title 'Shape asymmetry by frame, per tracker'\nset xlabel '" +
                       std::string(fps > 0 ? "time (s)" : "frame") + "'\nset ylabel 'procrustes asym (/ IOD)'\nplot ";
    for (size_t k = 0; k < trackers.size(); ++k)
      body += (k ? ", " : "") + std::string("'trackers.tsv' using 1:") + std::to_string(k + 2) + " with lines lw 1.2 title " +
              GnuplotQuoted(trackers[k]);
    plots.emplace_back("asymmetry_by_tracker", body);
  }
  for (const auto& pair : agreement["pairs"]) {
    const std::string a = pair["tracker_a"].get<std::string>(), b = pair["tracker_b"].get<std::string>();
    const size_t ia = static_cast<size_t>(std::find(trackers.begin(), trackers.end(), a) - trackers.begin());
    const size_t ib = static_cast<size_t>(std::find(trackers.begin(), trackers.end(), b) - trackers.begin());
    const std::vector<double>* va = Column(tables[ia], "procrustes_asym");
    const std::vector<double>* vb = Column(tables[ib], "procrustes_asym");
    if (!va || !vb || !pair["measures"].contains("procrustes_asym")) continue;
    std::map<int64_t, double> b_of_frame;
    for (size_t r = 0; r < tables[ib].frame.size(); ++r) b_of_frame[tables[ib].frame[r]] = (*vb)[r];
    const std::string name = "bland_altman_" + a + "_" + b;
    std::ofstream out(plots_dir / (name + ".tsv"));
    out << "# mean\tdifference (" << a << " - " << b << ")\n";
    for (size_t r = 0; r < tables[ia].frame.size(); ++r) {
      const auto it = b_of_frame.find(tables[ia].frame[r]);
      if (it == b_of_frame.end() || !std::isfinite((*va)[r]) || !std::isfinite(it->second)) continue;
      out << FormatNumber(0.5 * ((*va)[r] + it->second), "%.9g") << "\t" << FormatNumber((*va)[r] - it->second, "%.9g") << "\n";
    }
    if (!out.flush()) throw Error(ErrorKind::kOutput, "cannot write " + name + ".tsv");
    const nlohmann::json& ba = pair["measures"]["procrustes_asym"]["bland_altman"];
    if (!ba["bias"].is_number()) continue;
    const std::string bias = FormatNumber(ba["bias"].get<double>(), "%.6g"), lower = FormatNumber(ba["lower"].get<double>(), "%.6g"),
                      upper = FormatNumber(ba["upper"].get<double>(), "%.6g");
    plots.emplace_back(name, "set title " + GnuplotQuoted("Bland-Altman: procrustes asym, " + a + " - " + b) +
                                 "\nset xlabel 'mean of the two (/ IOD)'\nset ylabel 'difference (/ IOD)'\nplot " +
                                 GnuplotQuoted(name + ".tsv") + " using 1:2 with points pt 7 ps 0.4 lc rgb '#404040' title 'frames', " +
                                 bias + " with lines lc rgb 'blue' title 'bias " + bias + "', " + lower +
                                 " with lines dt 2 lc rgb 'red' title '95% limits', " + upper +
                                 " with lines dt 2 lc rgb 'red' notitle");
  }
  RunGnuplot(plots, plots_dir.string(), &result, &notes);
  // One note for a missing gnuplot, not one per report.
  std::vector<std::string> unique_notes;
  for (const std::string& n : notes)
    if (std::find(unique_notes.begin(), unique_notes.end(), n) == unique_notes.end()) unique_notes.push_back(n);
  notes = unique_notes;
  std::ostringstream html;
  const std::string title = "hemiface compare: " + fs::path(agreement.value("/input/path"_json_pointer, std::string("?"))).filename().string();
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << HtmlEscaped(title) << "</title>\n" << kReportStyle
       << "</head><body>\n<h1>" << HtmlEscaped(title) << "</h1>\n<p>Input " << HtmlEscaped(agreement.value("/input/path"_json_pointer, std::string()))
       << ", " << JsonText(agreement["input"]["frames"]) << " frames; all values in <a href=\"agreement.json\">agreement.json</a> and "
       << "<a href=\"agreement.csv\">agreement.csv</a>.</p>\n<h2>Trackers</h2>\n<table>\n<tr><th>tracker</th><th>frames tracked</th>"
          "<th>fps</th><th>own report</th></tr>\n";
  for (const std::string& t : trackers) {
    const nlohmann::json& info = agreement["trackers"][t];
    html << "<tr><td>" << HtmlEscaped(t) << "</td><td>" << JsonText(info["success"]) << " of " << JsonText(info["frames"]) << "</td><td>"
         << FormatNumber(info["fps"].get<double>(), "%.1f") << "</td><td><a href=\"" << HtmlEscaped(t) << "/report.html\">" << HtmlEscaped(t)
         << "/report.html</a></td></tr>\n";
  }
  html << "</table>\n<h2>Agreement on the frames both tracked</h2>\n<table>\n<tr><th>pair</th><th>frames</th><th>landmark NME</th>"
          "<th>procrustes_asym Pearson</th><th>ICC(2,1)</th><th>ICC(3,1)</th><th>bias</th><th>95% limits</th></tr>\n";
  for (const auto& pair : agreement["pairs"]) {
    html << "<tr><td>" << HtmlEscaped(pair["tracker_a"].get<std::string>() + " - " + pair["tracker_b"].get<std::string>()) << "</td><td>"
         << JsonText(pair["frames"]["both"]) << "</td><td>" << JsonText(pair["landmarks"]["mean_nme"]) << "</td>";
    if (pair["measures"].contains("procrustes_asym")) {
      const nlohmann::json& m = pair["measures"]["procrustes_asym"];
      html << "<td>" << JsonText(m["pearson"]) << "</td><td>" << JsonText(m["icc_2_1"]) << "</td><td>" << JsonText(m["icc_3_1"])
           << "</td><td>" << JsonText(m["bland_altman"]["bias"]) << "</td><td>" << JsonText(m["bland_altman"]["lower"]) << " to "
           << JsonText(m["bland_altman"]["upper"]) << "</td>";
    }
    html << "</tr>\n";
  }
  html << "</table>\n<h2>Plots</h2>\n" << PlotsHtml(result.plots);
  for (const std::string& note : notes) html << "<p><em>" << HtmlEscaped(note) << "</em></p>\n";
  html << "</body></html>\n";
  result.html = (fs::path(folder) / "report.html").string();
  WriteHtmlFile(result.html, html.str());
  for (size_t i = 0; i < notes.size(); ++i) result.note += (i ? "; " : "") + notes[i];
  return result;
}

namespace {

// The plots of a measure folder, each (name, gnuplot body drawing from series.tsv) whose
// columns have values.
std::vector<std::pair<std::string, std::string>> MeasurePlots(const nlohmann::json& summary, const Series& series, double fps) {
  const std::string x_label = fps > 0 ? "time (s)" : "frame";
  std::vector<std::pair<std::string, std::string>> plots;
  if (series.Has("procrustes_asym")) {
    std::string body = "set title 'Shape asymmetry by frame'\nset xlabel '" + x_label + "'\nset ylabel 'procrustes asym (/ IOD)'\n";
    const bool image = series.Has("procrustes_asym_image");
    std::string plot = "plot 'series.tsv' using 1:" + series.Using("procrustes_asym") + " with lines lw 1.5 title 'procrustes\\_asym" +
                       (image ? " (seen from the front)'" : "'");
    if (image)
      plot += ", '' using 1:" + series.Using("procrustes_asym_image") + " with lines lw 1 lc rgb '#a0a0a0' title 'in the image plane'";
    if (series.Has("texture_asym_mean")) {
      body += "set y2label 'texture asym (grey levels)'\nset y2tics\n";
      plot += ", '' using 1:" + series.Using("texture_asym_mean") + " axes x1y2 with lines lw 1 title 'texture\\_asym\\_mean (right)'";
    }
    plots.emplace_back("asymmetry_by_frame", body + plot);
  }
  if (series.Has("movement_left") && series.Has("movement_right")) {
    plots.emplace_back("movement_by_frame", "set title 'Movement from the neutral face: left and right halves'\nset xlabel '" +
                                                x_label + "'\nset ylabel 'movement (/ IOD)'\nplot 'series.tsv' using 1:" +
                                                series.Using("movement_left") + " with lines lw 1.5 lc rgb '#0078ff' title 'left', '' using 1:" +
                                                series.Using("movement_right") + " with lines lw 1.5 lc rgb '#ff8c00' title 'right'");
    plots.emplace_back("movement_left_right",
                       "set title 'Left against right movement'\nset xlabel 'right half (/ IOD)'\nset ylabel 'left half (/ IOD)'\n"
                       "set size ratio -1\nplot 'series.tsv' using " +
                           series.Using("movement_right") + ":" + series.Using("movement_left") +
                           " with points pt 7 ps 0.4 lc rgb '#404040' title 'frames', x with lines lc rgb 'red' title 'y = x'");
  }
  if (series.Has("procrustes_asym") && series.Has("movement")) {
    const nlohmann::json& r = summary["relations"]["pearson_asymmetry_movement"];
    const std::string pearson = r.contains("value") && r["value"].is_number() ? FormatNumber(r["value"].get<double>(), "%.3f") : "undefined";
    plots.emplace_back("asymmetry_vs_movement", "set title 'Asymmetry against overall movement (Pearson r = " + pearson +
                                                    ")'\nset xlabel 'movement (/ IOD)'\nset ylabel 'procrustes asym (/ IOD)'\n"
                                                    "plot 'series.tsv' using " +
                                                    series.Using("movement") + ":" + series.Using("procrustes_asym") +
                                                    " with points pt 7 ps 0.4 lc rgb '#404040' title 'frames'");
  }
  if (series.Has("pose_Ry")) {
    auto degrees = [&](const std::string& c) { return "($" + series.Using(c) + "*57.29578)"; };
    plots.emplace_back("head_pose_by_frame", "set title 'Head pose by frame (relative to the camera ray)'\nset xlabel '" + x_label +
                                                 "'\nset ylabel 'degrees'\nplot 'series.tsv' using 1:" + degrees("pose_Ry") +
                                                 " with lines lw 1.5 title 'yaw (pose\\_Ry; > 0: to their own right)', '' using 1:" +
                                                 degrees("pose_Rx") + " with lines lw 1 title 'pitch (pose\\_Rx)', '' using 1:" +
                                                 degrees("pose_Rz") + " with lines lw 1 title 'roll (pose\\_Rz)'");
  }
  return plots;
}

// The thumbnails written to FOLDER/thumbnails: each the table's row it shows and its file name.
using PeakThumbnails = std::vector<std::pair<size_t, std::string>>;

// Writes FOLDER/thumbnails/frame_N.jpg of the table's `row` from `pixels`, the frame's pixels
// of `box` (ThumbnailPixels), and adds it to *thumbs.
void WriteThumbnail(const std::string& folder, const FramesTable& table, const LandmarkScheme& scheme, size_t row,
                    const cv::Mat& pixels, const cv::Rect& box, PeakThumbnails* thumbs) {
  const std::string name = "frame_" + std::to_string(table.frame[row]) + ".jpg";
  const std::string path = (fs::path(folder) / "thumbnails" / name).string();
  if (!WriteImageFile(path, Thumbnail(pixels, box, table.landmarks[row], scheme)))
    throw Error(ErrorKind::kOutput, "cannot write '" + path + "'");
  thumbs->emplace_back(row, name);
}

// The thumbnails of `wanted` (frame -> row) from the input of summary.json decoded again.
// Throws Error(kInput) or Error(kData) when the input cannot be read, Error(kOutput) when a
// thumbnail cannot be written.
void DecodeThumbnails(const std::string& folder, const nlohmann::json& summary, const FramesTable& table, double fps,
                      const LandmarkScheme& scheme, const std::map<int64_t, size_t>& wanted, PeakThumbnails* thumbs) {
  const std::string input = summary.value("/input/path"_json_pointer, std::string());
  const std::string kind = summary.value("/input/kind"_json_pointer, std::string());
  if (kind == "landmarks") throw Error(ErrorKind::kInput, "the input has no images");
  VideoSourceOptions options;
  options.stills = kind == "stills";
  if (fps > 0) options.folder_fps = fps;
  std::unique_ptr<VideoSource> source = OpenVideoSource(input, options);
  // The frames between the peaks are passed over (decoded, not converted).
  Frame frame;
  int64_t next = 0;  // the index of the source's next frame
  for (auto it = wanted.begin(); it != wanted.end(); ++it) {
    while (next < it->first && source->Skip()) ++next;
    if (next < it->first || !source->Next(&frame)) break;
    next = frame.index + 1;
    if (frame.index != it->first || frame.image.empty()) continue;
    const cv::Rect box = ThumbnailBox(table.landmarks[it->second], frame.image.cols, frame.image.rows);
    WriteThumbnail(folder, table, scheme, it->second, ThumbnailPixels(frame.image, box), box, thumbs);
  }
}

// Thumbnails of the asymmetry peaks, in the order of the frames: from what `kept` holds
// (counted in *from_kept), else from the input decoded again; why that failed goes to *notes.
PeakThumbnails WritePeakThumbnails(const std::string& folder, const nlohmann::json& summary, const FramesTable& table,
                                   double fps, const ThumbnailKeeper* kept, int* from_kept, std::vector<std::string>* notes) {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  PeakThumbnails thumbs;
  std::map<int64_t, size_t> wanted;  // frame, row: those still to decode
  const std::vector<size_t> peaks = PeakRows(table, PeakGap(fps));
  std::error_code ec;
  if (!peaks.empty()) fs::create_directories(fs::path(folder) / "thumbnails", ec);
  for (size_t r : peaks) {
    cv::Mat pixels;
    cv::Rect box;
    if (kept && kept->Find(table.frame[r], table.landmarks[r], &pixels, &box)) {
      WriteThumbnail(folder, table, scheme, r, pixels, box, &thumbs);
      ++*from_kept;
    } else {
      wanted[table.frame[r]] = r;
    }
  }
  if (!wanted.empty()) {
    try {
      DecodeThumbnails(folder, summary, table, fps, scheme, wanted, &thumbs);
    } catch (const Error& e) {
      if (e.kind() == ErrorKind::kOutput) throw;
      notes->push_back(std::string("no thumbnails: ") + e.what());
    }
  }
  std::sort(thumbs.begin(), thumbs.end(), [&](const auto& a, const auto& b) { return table.frame[a.first] < table.frame[b.first]; });
  return thumbs;
}

// report.html's table of the input, the tracker and the settings.
std::string InputHtml(const nlohmann::json& summary) {
  std::ostringstream html;
  html << "<h2>Input and settings</h2>\n<table>\n";
  const nlohmann::json& frames = summary["frames"];
  for (const auto& [key, value] : {std::pair<std::string, std::string>{"input", summary.value("/input/path"_json_pointer, std::string())},
                                   {"frames", frames.is_object() ? JsonText(frames["total"]) : "?"},
                                   {"tracked", frames.is_object() ? JsonText(frames["success"]) : "?"},
                                   {"fps of the input", JsonText(summary["input"]["fps"])},
                                   {"tracker", JsonText(summary["tracker"]["name"])},
                                   {"model", summary.value("/tracker/settings/model_path"_json_pointer, std::string("-"))},
                                   {"measures", MeasureNames(summary)},
                                   {"status", JsonText(summary["status"])},
                                   {"hemiface", JsonText(summary["hemiface_version"])},
                                   {"started", JsonText(summary["started"])}})
    html << "<tr><td>" << HtmlEscaped(key) << "</td><td>" << HtmlEscaped(value) << "</td></tr>\n";
  html << "</table>\n<p>Every option, model hash and library version: <a href=\"summary.json\">summary.json</a>; "
          "per-frame values: <a href=\"frames.csv\">frames.csv</a>.</p>\n";
  return html.str();
}

// report.html's tables of summary.json's statistics and relations.
std::string ColumnStatisticsHtml(const nlohmann::json& summary) {
  std::ostringstream html;
  html << "<h2>Statistics over the tracked frames</h2>\n<table>\n<tr><th>column</th><th>frames</th><th>mean</th><th>median</th>"
          "<th>p95</th><th>max</th><th>frame of max</th></tr>\n";
  for (const auto& [column, s] : summary["statistics"].items()) {
    if (!s.is_object() || !s.contains("mean")) continue;
    html << "<tr><td>" << HtmlEscaped(column) << "</td><td>" << JsonText(s["count"]) << "</td><td>" << JsonText(s["mean"]) << "</td><td>"
         << JsonText(s["median"]) << "</td><td>" << JsonText(s["p95"]) << "</td><td>" << JsonText(s["max"]) << "</td><td>"
         << JsonText(s["frame_of_max"]) << "</td></tr>\n";
  }
  html << "</table>\n";
  if (summary["relations"].is_object() && !summary["relations"].empty()) {
    html << "<h2>Relations</h2>\n<table>\n<tr><th>relation</th><th>value</th><th>frames</th></tr>\n";
    for (const auto& [name, r] : summary["relations"].items())
      html << "<tr><td>" << HtmlEscaped(name) << "</td><td>" << (r["value"].is_null() ? "undefined" : JsonText(r["value"])) << "</td><td>"
           << JsonText(r["frames"]) << "</td></tr>\n";
    html << "</table>\n";
  }
  return html.str();
}

// report.html's figures of the peaks' thumbnails; empty without thumbnails.
std::string PeaksHtml(const FramesTable& table, const PeakThumbnails& thumbs) {
  if (thumbs.empty()) return "";
  std::ostringstream html;
  html << "<h2>Frames at the highest asymmetry peaks</h2>\n<p>Subject's left side blue, right side orange, midline green.</p>"
          "\n<div class=\"thumbs\">\n";
  const auto it = std::find(table.value_columns.begin(), table.value_columns.end(), "procrustes_asym");
  const std::vector<double>& v = table.values[static_cast<size_t>(it - table.value_columns.begin())];
  for (const auto& [row, name] : thumbs)
    html << "<figure style=\"display:inline-block\"><img src=\"thumbnails/" << name << "\" alt=\"" << name << "\"><figcaption>frame "
         << table.frame[row] << ": procrustes_asym " << FormatNumber(v[row]) << "</figcaption></figure>\n";
  html << "</div>\n";
  return html.str();
}

// report.html of a measure folder.
std::string ReportHtml(const nlohmann::json& summary, const FramesTable& table, const std::vector<std::string>& plots,
                       const std::vector<std::string>& notes, const PeakThumbnails& thumbs) {
  std::ostringstream html;
  const std::string title = "hemiface: " + fs::path(summary.value("/input/path"_json_pointer, std::string("?"))).filename().string();
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << HtmlEscaped(title) << "</title>\n"
       << kReportStyle << "</head><body>\n";
  html << "<h1>" << HtmlEscaped(title) << "</h1>\n" << InputHtml(summary) << ColumnStatisticsHtml(summary) << PoseHtml(summary);
  html << "<h2>Plots</h2>\n" << PlotsHtml(plots);
  for (const std::string& note : notes) html << "<p><em>" << HtmlEscaped(note) << "</em></p>\n";
  html << PeaksHtml(table, thumbs);
  html << "</body></html>\n";
  return html.str();
}

}  // namespace

ReportResult WriteReport(const std::string& folder, const ThumbnailKeeper* kept) {
  const std::string summary_path = (fs::path(folder) / "summary.json").string();
  if (!fs::exists(summary_path))
    throw Error(ErrorKind::kInput, "no summary.json in '" + folder + "' (not a hemiface measure folder)");
  const nlohmann::json summary = ReadJsonFile(summary_path);
  const FramesTable table = ReadFramesCsv((fs::path(folder) / "frames.csv").string());
  const double fps = summary.value("/input/fps"_json_pointer, 0.0);

  ReportResult result;
  std::vector<std::string> notes;
  const fs::path plots_dir = CreatePlotsDir(folder);
  const Series series = WriteSeries(table, fps, (plots_dir / "series.tsv").string());
  const std::vector<std::pair<std::string, std::string>> plots = MeasurePlots(summary, series, fps);
  // gnuplot draws while the thumbnails are cut.
  GnuplotRun gnuplot(plots, plots_dir.string());
  std::vector<std::string> thumbnail_notes;
  const PeakThumbnails thumbs = WritePeakThumbnails(folder, summary, table, fps, kept, &result.thumbnails_kept, &thumbnail_notes);
  for (const auto& t : thumbs) result.thumbnails.push_back((fs::path(folder) / "thumbnails" / t.second).string());
  gnuplot.Finish(&result, &notes);
  if (plots.empty()) notes.push_back("no plotted column has values (no tracked frame?)");
  notes.insert(notes.end(), thumbnail_notes.begin(), thumbnail_notes.end());

  result.html = (fs::path(folder) / "report.html").string();
  WriteHtmlFile(result.html, ReportHtml(summary, table, result.plots, notes, thumbs));
  for (size_t i = 0; i < notes.size(); ++i) result.note += (i ? "; " : "") + notes[i];
  return result;
}

void RunGnuplot(const std::vector<std::pair<std::string, std::string>>& plots, const std::string& dir, ReportResult* result,
                std::vector<std::string>* notes) {
  GnuplotRun(plots, dir).Finish(result, notes);
}

GnuplotRun::GnuplotRun(const std::vector<std::pair<std::string, std::string>>& plots, const std::string& dir)
    : dir_(dir), gnuplot_(FindGnuplot()) {
  if (gnuplot_.empty()) return;
  // One gnuplot process for all the plots (each start costs tens of milliseconds); only if it
  // fails is each plot run on its own, to tell which failed.
  for (const auto& [name, body] : plots) {
    WritePlotScript(dir, name, body);
    names_.push_back(name);
  }
  if (!names_.empty()) pid_ = SpawnGnuplot(gnuplot_, dir_, names_, (fs::absolute(dir_) / "gnuplot.log").string());
}

GnuplotRun::~GnuplotRun() {
  if (pid_ > 0) Wait();
}

bool GnuplotRun::Wait() {
  const bool ok = WaitFor(pid_);
  pid_ = -1;
  return ok;
}

void GnuplotRun::Finish(ReportResult* result, std::vector<std::string>* notes) {
  if (finished_) return;
  finished_ = true;
  if (gnuplot_.empty()) {
    notes->push_back("gnuplot not found (install gnuplot-nox, or set HEMIFACE_GNUPLOT): no plots");
    return;
  }
  const bool all_ok = pid_ > 0 && Wait();
  for (const std::string& name : names_) {
    const std::string log = (fs::absolute(dir_) / (name + ".log")).string();
    if ((all_ok && PlotDrawn(dir_, name)) || (RunGnuplotOn(gnuplot_, dir_, {name}, log) && PlotDrawn(dir_, name))) {
      result->plots.push_back((fs::path(dir_) / (name + ".png")).string());
      fs::remove(log);
    } else {
      notes->push_back("gnuplot failed on " + name + ".gp (see " + log + ")");
    }
  }
  std::error_code ec;
  fs::remove(fs::path(dir_) / "gnuplot.log", ec);
}

void PrintReport(const ReportResult& report, const std::string& detail, std::ostream& os, std::ostream& err) {
  os << "report:  " << report.html << " (" << detail << ")\n";
  if (!report.note.empty()) err << "hemiface: report: " << report.note << "\n";
}

}  // namespace hemiface::cli
