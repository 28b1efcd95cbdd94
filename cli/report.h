#pragma once
// Plots (gnuplot, PNG and SVG) and report.html of a `measure` output folder, from its
// frames.csv and summary.json, so `hemiface report DIR` can rebuild them at any time.
//
// Plots, each written when its columns exist and have values:
//   asymmetry_by_frame      procrustes_asym (and texture_asym_mean, right axis) over time
//   movement_by_frame       movement_left and movement_right over time
//   movement_left_right     scatter of left against right movement, with the line y = x
//   asymmetry_vs_movement   scatter of procrustes_asym against movement, Pearson r in the title
// report.html: input, tracker and settings, statistics and relations tables, the plots, and
// thumbnails of the frames at the highest asymmetry peaks (at most 4, at least 1 s apart)
// with the landmarks drawn: the subject's left side blue, right side orange, midline green.

#include <sys/types.h>

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "cli/report_thumbnails.h"
#include "framework/io/frames_table.h"

namespace hemiface::cli {

struct ReportResult {
  std::string html;                  // path of report.html
  std::vector<std::string> plots;    // PNG files written (an SVG beside each)
  std::vector<std::string> thumbnails;
  int thumbnails_kept = 0;           // of those, cut from a ThumbnailKeeper's pixels (not decoded again)
  std::string note;                  // why plots or thumbnails are missing, or ""
};

// The gnuplot executable: $HEMIFACE_GNUPLOT if set, else "gnuplot" found on $PATH; "" if
// there is none.
std::string FindGnuplot();

// Writes DIR/plots/*.png|svg|tsv|gp, DIR/thumbnails/*.jpg and DIR/report.html. Without
// gnuplot the report is written without plots and `note` says why. Throws Error(kInput)
// or Error(kData) for a folder without a readable frames.csv and summary.json,
// Error(kOutput) when it cannot write. The thumbnails' pixels come from `kept` (the
// keeper that watched the run which wrote the folder) where it holds them, else from the
// input decoded again: the same thumbnails either way.
ReportResult WriteReport(const std::string& folder, const ThumbnailKeeper* kept = nullptr);

// The report of a `compare` folder: first every tracker's own report (WriteReport of
// DIR/TRACKER; their notes join this one's), then DIR/plots/asymmetry_by_tracker (procrustes_asym of every
// tracker over time) and bland_altman_A_B (per pair: difference against mean of the two
// trackers' procrustes_asym, with the bias and the 95% limits), and DIR/report.html with the
// trackers' and pairs' tables, the plots, and links to each tracker's own report.
// `agreement` is agreement.json's content; tables[k] is trackers[k]'s frames.csv; kept[k],
// if given, the keeper that watched trackers[k]'s run (WriteReport).
ReportResult WriteCompareReport(const std::string& folder, const nlohmann::json& agreement,
                                const std::vector<std::string>& trackers, const std::vector<FramesTable>& tables,
                                const std::vector<const ThumbnailKeeper*>& kept = {});

// Each (name, gnuplot script body) through gnuplot in `dir`, writing NAME.png and NAME.svg
// there (the script reads its data files from `dir`); the PNGs made are added to
// report->plots, failures and a missing gnuplot to *notes.
void RunGnuplot(const std::vector<std::pair<std::string, std::string>>& plots, const std::string& dir, ReportResult* report,
                std::vector<std::string>* notes);

// RunGnuplot in two halves, so that the caller can go on while gnuplot draws: the constructor
// writes the scripts and starts one gnuplot process on all of them (posix_spawn: no signal of
// this process is ignored meanwhile, as std::system would); Finish waits for it, redraws each
// plot alone if that process failed, and adds the PNGs and notes as RunGnuplot does. The
// destructor waits if Finish was not called.
class GnuplotRun {
 public:
  GnuplotRun(const std::vector<std::pair<std::string, std::string>>& plots, const std::string& dir);
  ~GnuplotRun();
  GnuplotRun(const GnuplotRun&) = delete;
  GnuplotRun& operator=(const GnuplotRun&) = delete;
  void Finish(ReportResult* report, std::vector<std::string>* notes);

 private:
  bool Wait();
  std::string dir_, gnuplot_;
  std::vector<std::string> names_;
  pid_t pid_ = -1;
  bool finished_ = false;
};

// "report:  PATH (DETAIL)" on stdout, and the note, if any, as "hemiface: report: ..." on stderr.
void PrintReport(const ReportResult& report, const std::string& detail, std::ostream& os = std::cout,
                 std::ostream& err = std::cerr);

// Pieces the reports share (this file's reports and cli/study_report.h's).

// `text` with < > & " as entities, for an HTML text or attribute value.
std::string HtmlEscaped(const std::string& text);
// `v` through printf's `format`; "" when it is not finite.
std::string FormatNumber(double v, const char* format = "%.4g");
// A JSON value as a table cell: numbers with 4 significant digits, strings as they are.
std::string JsonText(const nlohmann::json& v);
// A gnuplot string literal (single quotes; a quote is doubled).
std::string GnuplotQuoted(const std::string& text);

// The style sheet in every report's <head>.
inline constexpr const char* kReportStyle =
    "<style>body{font-family:sans-serif;margin:2em;max-width:1100px}table{border-collapse:collapse;margin:1em 0}"
    "td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#f2f2f2}td:first-child{text-align:left}"
    "img{max-width:100%}.thumbs img{margin:4px;border:1px solid #999}</style>";

// Writes `html` to `path`; throws Error(kOutput).
void WriteHtmlFile(const std::string& path, const std::string& html);
// Creates FOLDER/plots (throws Error(kOutput)) and returns it.
std::filesystem::path CreatePlotsDir(const std::string& folder);
// Each PNG (a path from RunGnuplot) as <img src="plots/NAME.png"> with a link to its SVG.
std::string PlotsHtml(const std::vector<std::string>& plots);

}  // namespace hemiface::cli
