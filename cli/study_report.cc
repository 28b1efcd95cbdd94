#include "cli/study_report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/json_file.h"
#include "framework/util/csv.h"
#include "framework/util/errors.h"
#include "framework/util/time_format.h"

namespace hemiface::cli {
namespace fs = std::filesystem;
namespace {

// Means shown in the rows table beside procrustes_asym's, when any row has them.
const std::vector<std::string> kOtherMeans = {"movement", "movement_laterality", "texture_asym_mean"};

// A table cell from study.json or a summary: "–" for no value (null: undefined, e.g. p of one subject).
std::string Cell(const nlohmann::json& v) { return v.is_null() ? "&ndash;" : HtmlEscaped(JsonText(v)); }

std::string Value(const nlohmann::json& object, const std::string& key) {
  return object.is_object() && object.contains(key) ? Cell(object[key]) : "&ndash;";
}

std::string TableRow(const std::vector<std::string>& cells, const char* tag = "td") {
  std::string html = "<tr>";
  for (const std::string& c : cells) html += std::string("<") + tag + ">" + c + "</" + tag + ">";
  return html + "</tr>\n";
}

// What the page knows of one manifest row.
struct RowData {
  nlohmann::json summary;  // null when the row has no readable summary.json
  std::string summary_error;
};

// One video's procrustes_asym over time from its frames.csv (NaN where a frame has none).
struct VideoSeries {
  std::string label;  // "session 1, rest"
  std::vector<double> time, value;
  bool has_column = false;
};

VideoSeries ReadSeries(const std::string& frames_csv, std::string label) {
  VideoSeries series;
  series.label = std::move(label);
  CsvReader reader(frames_csv);
  const int time = reader.Column("timestamp"), frame = reader.Column("frame"), value = reader.Column("procrustes_asym");
  series.has_column = value >= 0;
  if (!series.has_column) return series;
  std::vector<std::string> fields;
  while (reader.Next(&fields)) {
    auto number = [&](int column) {
      double v = std::nan("");
      if (column >= 0 && column < static_cast<int>(fields.size()) && !ParseFiniteDouble(fields[column], &v)) v = std::nan("");
      return v;
    };
    const double t = time >= 0 ? number(time) : number(frame);
    if (!std::isfinite(t)) continue;
    series.time.push_back(t);
    series.value.push_back(number(value));
  }
  return series;
}

void WriteTsv(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out.flush()) throw Error(ErrorKind::kOutput, "cannot write '" + path.string() + "'");
}

// The ANOVA, the directional asymmetry and the contrasts of study.json, each with what it
// leaves out.
std::string StatisticsHtml(const nlohmann::json& study) {
  std::ostringstream html;
  const nlohmann::json& anova = study.value("procrustes_anova", nlohmann::json());
  html << "<h3>Procrustes ANOVA of object symmetry</h3>\n";
  if (!anova.is_object()) {
    html << "<p>Not computed (see the notes below).</p>\n";
  } else {
    std::string subjects;
    for (const auto& s : anova.value("subjects", nlohmann::json::array()))
      subjects += (subjects.empty() ? "" : ", ") + HtmlEscaped(s.get<std::string>());
    html << "<p>" << anova.value("subjects", nlohmann::json::array()).size() << " subjects (" << subjects << ") &times; "
         << Value(anova, "replicates_per_subject") << " replicates: " << HtmlEscaped(anova.value("replicates_are", std::string()))
         << ". Individual: the subjects' differences in shape; side: directional asymmetry (the same side differs in "
            "everyone); individual &times; side: fluctuating asymmetry (each subject's own asymmetry); error: "
            "frame-to-frame variation.</p>\n<table>\n"
         << TableRow({"effect", "SS", "df", "MS", "F", "p"}, "th");
    for (const auto& row : anova.value("table", nlohmann::json::array()))
      html << TableRow({HtmlEscaped(row.value("effect", std::string())), Value(row, "ss"), Value(row, "df"), Value(row, "ms"),
                        Value(row, "f"), Value(row, "p")});
    html << "</table>\n<table>\n" << TableRow({"variance component", "value"}, "th");
    const nlohmann::json components = anova.value("variance_components", nlohmann::json::object());
    for (const auto& [name, value] : components.items())
      html << TableRow({HtmlEscaped(name), Cell(value)});
    html << "</table>\n";
  }

  const nlohmann::json& da = study.value("directional_asymmetry", nlohmann::json());
  html << "<h3>Directional asymmetry per subject</h3>\n";
  if (!da.is_object()) {
    html << "<p>Not computed (see the notes below).</p>\n";
  } else {
    html << "<p>Of " << HtmlEscaped(da.value("column", std::string("movement_laterality")))
         << ", each subject's frames: a one-sample t-test; side is none at p &ge; 0.05.</p>\n<table>\n"
         << TableRow({"subject", "frames", "side", "mean", "sd", "t", "df", "p", "share &gt; 0"}, "th");
    for (const auto& s : da.value("subjects", nlohmann::json::array()))
      html << TableRow({HtmlEscaped(s.value("subject", std::string())), Value(s, "values"), Value(s, "side"), Value(s, "mean"),
                        Value(s, "sd"), Value(s, "t"), Value(s, "df"), Value(s, "p"), Value(s, "share_positive")});
    const nlohmann::json sign = da.value("sign_test", nlohmann::json::object());
    const nlohmann::json sides = da.value("sides", nlohmann::json::object());
    html << "</table>\n<p>Sides: left " << Value(sides, "left") << ", right " << Value(sides, "right") << ", none "
         << Value(sides, "none") << " (majority: " << Value(da, "majority_side") << ", " << Value(da, "same_side")
         << " subjects). Sign test across subjects: " << Value(sign, "positive_means") << " of " << Value(sign, "nonzero_means")
         << " non-zero means &gt; 0, p = " << Value(sign, "p") << ".</p>\n";
  }

  html << "<h3>Condition contrasts</h3>\n";
  const nlohmann::json conditions = study.value("conditions", nlohmann::json::object());
  if (conditions.empty()) html << "<p>None (no complete row has a mean of procrustes_asym or movement_laterality).</p>\n";
  std::vector<std::string> columns;  // procrustes_asym first, then as study.json has them
  for (const auto& [column, c] : conditions.items()) columns.insert(column == "procrustes_asym" ? columns.begin() : columns.end(), column);
  for (const std::string& column : columns) {
    const nlohmann::json& c = conditions[column];
    html << "<p>Each video's mean <code>" << HtmlEscaped(column)
         << "</code>; a subject's videos of one condition averaged first.</p>\n<table>\n"
         << TableRow({"condition", "subjects", "mean", "sd"}, "th");
    for (const auto& s : c.value("conditions", nlohmann::json::array()))
      html << TableRow({HtmlEscaped(s.value("condition", std::string())), Value(s, "subjects"), Value(s, "mean"), Value(s, "sd")});
    html << "</table>\n<table>\n"
         << TableRow({"b &minus; a", "subjects with both", "mean difference", "sd", "t", "df", "p", "Cohen's dz"}, "th");
    for (const auto& p : c.value("contrasts", nlohmann::json::array()))
      html << TableRow({HtmlEscaped(p.value("b", std::string()) + " - " + p.value("a", std::string())), Value(p, "subjects"),
                        Value(p, "mean_difference"), Value(p, "sd_difference"), Value(p, "t"), Value(p, "df"), Value(p, "p"),
                        Value(p, "cohens_dz")});
    html << "</table>\n";
  }
  const nlohmann::json notes = study.value("notes", nlohmann::json::array());
  if (!notes.empty()) {
    html << "<h3>Notes</h3>\n<ul>\n";
    for (const auto& note : notes) html << "<li>" << HtmlEscaped(note.is_string() ? note.get<std::string>() : note.dump()) << "</li>\n";
    html << "</ul>\n";
  }
  return html.str();
}

}  // namespace

std::string UrlPathSegment(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~') {
      out += static_cast<char>(c);
    } else {
      char buffer[4];
      std::snprintf(buffer, sizeof(buffer), "%%%02X", c);
      out += buffer;
    }
  }
  return out;
}

namespace {

// The place of `s` in `list`; list.size() when it is not there.
size_t Place(const std::vector<std::string>& list, const std::string& s) {
  return static_cast<size_t>(std::find(list.begin(), list.end(), s) - list.begin());
}

void AddUnique(std::vector<std::string>* list, const std::string& s) {
  if (Place(*list, s) == list->size()) list->push_back(s);
}

// What the page is made of: the manifest's rows, how each ended, what their summary.json say.
struct Study {
  const Manifest& manifest;
  const std::vector<RowOutcome>& outcomes;
  std::string dir;
  std::vector<RowData> rows;
  std::vector<std::string> subjects, conditions;  // in the manifest's order
  std::vector<std::string> shown_means;           // those of kOtherMeans that a row has

  bool Complete(size_t r) const { return outcomes[r].state == "complete"; }
  size_t RowsWhere(const std::string& state) const {
    size_t count = 0;
    for (size_t r = 0; r < rows.size(); ++r) count += outcomes[r].state == state;
    return count;
  }
  // Row r's summary.json statistics[column][name], or null.
  nlohmann::json Statistic(size_t r, const std::string& column, const std::string& name) const {
    const nlohmann::json& s = rows[r].summary;
    if (!s.is_object()) return nlohmann::json();
    return s.value("statistics", nlohmann::json::object()).value(column, nlohmann::json::object()).value(name, nlohmann::json());
  }
};

// The rows' subjects, conditions and DIR/<folder>/summary.json (where there is one).
Study ReadStudy(const Manifest& manifest, const std::vector<RowOutcome>& outcomes, const std::string& dir) {
  Study study{manifest, outcomes, dir, std::vector<RowData>(manifest.rows.size()), {}, {}, {}};
  for (size_t r = 0; r < manifest.rows.size(); ++r) {
    const ManifestRow& row = manifest.rows[r];
    AddUnique(&study.subjects, row.subject);
    AddUnique(&study.conditions, row.condition);
    const fs::path summary = fs::path(dir) / row.folder() / "summary.json";
    if (!fs::exists(summary)) continue;
    try {
      study.rows[r].summary = ReadJsonFile(summary.string());
    } catch (const Error& e) {
      study.rows[r].summary_error = e.what();
      continue;
    }
    const nlohmann::json statistics = study.rows[r].summary.value("statistics", nlohmann::json::object());
    for (const std::string& column : kOtherMeans)
      if (statistics.contains(column)) AddUnique(&study.shown_means, column);
  }
  return study;
}

using PlotList = std::vector<std::pair<std::string, std::string>>;  // name, gnuplot body

// A subject's plot: why it has none ("" when it has one), and the rows it leaves out and why.
struct SubjectPlot {
  std::string missing;
  std::vector<std::string> left_out;
};

// plots/subject_K.tsv of subject k (0-based), its complete videos' procrustes_asym over time,
// and its gnuplot body, added to *plots.
SubjectPlot PlotSubject(const Study& study, size_t k, const fs::path& plots_dir, PlotList* plots) {
  SubjectPlot plot;
  std::string tsv, clauses;
  int blocks = 0;
  const std::string name = "subject_" + std::to_string(k + 1);
  for (size_t r = 0; r < study.manifest.rows.size(); ++r) {
    const ManifestRow& row = study.manifest.rows[r];
    if (row.subject != study.subjects[k]) continue;
    const std::string label = "session " + row.session + ", " + row.condition;
    const RowOutcome& outcome = study.outcomes[r];
    if (!study.Complete(r)) {
      plot.left_out.push_back(label + ": " + outcome.state + (outcome.reason.empty() ? "" : " (" + outcome.reason + ")"));
      continue;
    }
    VideoSeries series;
    try {
      series = ReadSeries((fs::path(study.dir) / row.folder() / "frames.csv").string(), label);
    } catch (const Error& e) {
      plot.left_out.push_back(label + ": " + e.what());
      continue;
    }
    if (!series.has_column) {
      plot.left_out.push_back(label + ": no procrustes_asym column (the procrustes measure did not run)");
      continue;
    }
    std::ostringstream block;
    block << "# " << blocks << "\n";
    for (size_t i = 0; i < series.time.size(); ++i)
      block << FormatNumber(series.time[i], "%.6f") << "\t"
            << (std::isfinite(series.value[i]) ? FormatNumber(series.value[i], "%.9g") : "NaN") << "\n";
    tsv += (blocks ? "\n\n" : "") + block.str();
    clauses += std::string(blocks ? ", " : "") + "'" + name + ".tsv' index " + std::to_string(blocks) +
               " using 1:2 with lines lw 1.2 title " + GnuplotQuoted(label) + " noenhanced";
    ++blocks;
  }
  if (blocks == 0) {
    plot.missing = "no complete video with procrustes_asym: nothing to plot";
    return plot;
  }
  WriteTsv(plots_dir / (name + ".tsv"), tsv);
  plots->emplace_back(name, "set title " + GnuplotQuoted("Shape asymmetry by frame: " + study.subjects[k]) +
                                " noenhanced\nset xlabel 'time (s)'\nset ylabel 'procrustes asym (/ IOD)'\nset key top left noenhanced\n"
                                "plot " + clauses);
  return plot;
}

// plots/conditions.tsv, each subject's mean of its videos' procrustes_asym means per condition
// (as study.json's contrasts average them), and its gnuplot body, added to *plots. Returns why
// there is no plot, or "".
std::string PlotConditions(const Study& study, const fs::path& plots_dir, PlotList* plots) {
  std::map<std::pair<size_t, size_t>, std::pair<double, int>> sums;  // (subject, condition) -> sum, count
  for (size_t r = 0; r < study.manifest.rows.size(); ++r) {
    const nlohmann::json mean = study.Statistic(r, "procrustes_asym", "mean");
    if (!study.Complete(r) || !mean.is_number()) continue;
    const size_t s = Place(study.subjects, study.manifest.rows[r].subject), c = Place(study.conditions, study.manifest.rows[r].condition);
    sums[{s, c}].first += mean.get<double>();
    ++sums[{s, c}].second;
  }
  if (sums.empty()) return "no complete video has a mean procrustes_asym: nothing to plot";
  const std::vector<std::string>& subjects = study.subjects;
  const std::vector<std::string>& conditions = study.conditions;
  std::ostringstream tsv;
  for (size_t c = 0; c < conditions.size(); ++c) {
    tsv << c + 1;
    for (size_t s = 0; s < subjects.size(); ++s) {
      const auto it = sums.find({s, c});
      tsv << "\t" << (it == sums.end() ? "NaN" : FormatNumber(it->second.first / it->second.second, "%.9g"));
    }
    tsv << "\n";
  }
  WriteTsv(plots_dir / "conditions.tsv", tsv.str());
  std::string tics, clauses;
  for (size_t c = 0; c < conditions.size(); ++c)
    tics += (c ? ", " : "") + GnuplotQuoted(conditions[c]) + " " + std::to_string(c + 1);
  for (size_t s = 0; s < subjects.size(); ++s)
    clauses += std::string(s ? ", " : "") + "'conditions.tsv' using 1:" + std::to_string(s + 2) +
               " with linespoints lw 1.5 pt 7 title " + GnuplotQuoted(subjects[s]) + " noenhanced";
  plots->emplace_back("conditions", "set title 'Mean shape asymmetry of each subject by condition'\nset ylabel "
                                    "'mean procrustes asym (/ IOD)'\nset xrange [0.5:" +
                                        std::to_string(conditions.size()) + ".5]\nset xtics (" + tics +
                                        ") noenhanced\nset key outside right noenhanced\nplot " + clauses);
  return "";
}

// The plot `name` on the page, or why it is missing: `missing` (nothing to plot), else its own
// failure among gnuplot's notes, else no gnuplot at all.
std::string PlotOrWhyNot(const std::string& name, const std::string& missing, const fs::path& plots_dir,
                         const ReportResult& result, const std::vector<std::string>& notes) {
  if (!missing.empty()) return "<p><em>No plot: " + HtmlEscaped(missing) + ".</em></p>\n";
  const std::string png = (plots_dir / (name + ".png")).string();
  if (std::find(result.plots.begin(), result.plots.end(), png) != result.plots.end()) return PlotsHtml({png});
  for (const std::string& note : notes)
    if (note.find(" " + name + ".gp ") != std::string::npos) return "<p><em>No plot: " + HtmlEscaped(note) + ".</em></p>\n";
  return "<p><em>No plot: " + HtmlEscaped(notes.empty() ? "gnuplot wrote no PNG" : notes.front()) + ".</em></p>\n";
}

// The page's head, its title and what the manifest's rows came to.
std::string HeadHtml(const Study& study, size_t n_complete) {
  const size_t n = study.manifest.rows.size(), n_failed = study.RowsWhere("failed");
  std::ostringstream html;
  const std::string title = "hemiface study: " + fs::path(study.manifest.path).filename().string();
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << HtmlEscaped(title) << "</title>\n"
       << kReportStyle << "<style>.rows{font-size:90%}.rows td:nth-child(-n+4){text-align:left}</style>\n</head><body>\n<h1>" << HtmlEscaped(title) << "</h1>\n<p>Manifest "
       << HtmlEscaped(fs::absolute(study.manifest.path).string()) << ": " << n << " rows, " << n_complete << " complete, " << n_failed
       << " failed, " << n - n_complete - n_failed << " not finished. Written " << HtmlEscaped(NowIso8601())
       << ". Tables: <a href=\"study.csv\">study.csv</a> (one row per video), <a href=\"study_frames.csv\">study_frames.csv</a> "
          "(every frame), <a href=\"study.json\">study.json</a> (the statistics), <a href=\"batch.json\">batch.json</a> (this "
          "run).</p>\n";
  return html.str();
}

// `name` with <wbr> after its underscores: a long column name may break there, to keep the
// table within the page.
std::string Breakable(const std::string& name) {
  std::string out;
  for (char c : name) out += c == '_' ? std::string("_<wbr>") : std::string(1, c);
  return out;
}

// The table of the rows: how each ended, its procrustes_asym and other means, its report.
std::string RowsHtml(const Study& study) {
  std::ostringstream html;
  html << "<h2 id=\"rows\">Rows</h2>\n<table class=\"rows\">\n";
  std::vector<std::string> header = {"subject", "session", "condition", "state", "frames tracked",
                                     Breakable("procrustes_asym") + " mean", "median", "p95"};
  for (const std::string& column : study.shown_means) header.push_back(Breakable(column) + " mean");
  header.push_back("report");
  html << TableRow(header, "th");
  for (size_t r = 0; r < study.manifest.rows.size(); ++r) {
    const ManifestRow& row = study.manifest.rows[r];
    const RowData& data = study.rows[r];
    const nlohmann::json frames = data.summary.is_object() ? data.summary.value("frames", nlohmann::json()) : nlohmann::json();
    std::string state = HtmlEscaped(study.outcomes[r].state);
    if (!study.outcomes[r].reason.empty()) state += ": " + HtmlEscaped(study.outcomes[r].reason);
    if (!data.summary_error.empty()) state += " (summary.json: " + HtmlEscaped(data.summary_error) + ")";
    std::vector<std::string> cells = {HtmlEscaped(row.subject), HtmlEscaped(row.session), HtmlEscaped(row.condition), state,
                                      frames.is_object() ? Value(frames, "success") + " of " + Value(frames, "total") : "&ndash;"};
    for (const char* s : {"mean", "median", "p95"}) cells.push_back(Cell(study.Statistic(r, "procrustes_asym", s)));
    for (const std::string& column : study.shown_means) cells.push_back(Cell(study.Statistic(r, column, "mean")));
    if (fs::exists(fs::path(study.dir) / row.folder() / "report.html")) {
      const std::string href = UrlPathSegment(row.subject) + "/" + UrlPathSegment(row.session + "_" + row.condition) + "/report.html";
      cells.push_back("<a href=\"" + href + "\">report</a>");
    } else {
      cells.push_back("none");
    }
    html << TableRow(cells);
  }
  html << "</table>\n<p>Values of procrustes_asym are in interocular distances; movement_laterality &gt; 0: the subject's left "
          "side moves more. A row without a report was measured with <code>--no-report</code> or has not finished.</p>\n";
  return html.str();
}

// The statistics section: DIR/study.json's, or why there are none; and a word when they are
// not of this batch's complete rows.
std::string StatisticsSectionHtml(const std::string& dir, size_t n_complete) {
  std::ostringstream html;
  html << "<h2 id=\"statistics\">Statistics</h2>\n<p>From the complete rows, as in <a href=\"study.json\">study.json</a>. How to read them: the "
          "ANOVA's replicates are frames of the same videos, which are serially correlated, not independent measurements, so "
          "its F and p of individual &times; side over error are optimistic (p too small); read the effects' sizes and the "
          "variance components rather than that p. Directional asymmetry's t-tests treat frames as independent too; the sign "
          "test across subjects does not. The condition contrasts are paired t-tests on the subjects' means, which are "
          "independent (see docs/batch.md, Statistics).</p>\n";
  const fs::path study_path = fs::path(dir) / "study.json";
  nlohmann::json study;
  std::string study_error;
  if (!fs::exists(study_path)) {
    study_error = "no study.json: the statistics step did not run or failed (its error is on the batch's stderr)";
  } else {
    try {
      study = ReadJsonFile(study_path.string());
    } catch (const Error& e) {
      study_error = e.what();
    }
  }
  if (!study_error.empty()) {
    html << "<p><em>" << HtmlEscaped(study_error) << ".</em></p>\n";
  } else {
    if (study.value("rows_analysed", -1) != static_cast<int>(n_complete))
      html << "<p><em>study.json analysed " << Value(study, "rows_analysed") << " rows where this batch has " << n_complete
           << " complete: it is from an earlier run (the statistics step failed in this one?).</em></p>\n";
    html << StatisticsHtml(study);
  }
  return html.str();
}

}  // namespace

ReportResult WriteStudyReport(const Manifest& manifest, const std::vector<RowOutcome>& outcomes, const std::string& dir) {
  const Study study = ReadStudy(manifest, outcomes, dir);
  ReportResult result;
  std::vector<std::string> notes;
  const fs::path plots_dir = CreatePlotsDir(dir);
  PlotList plots;
  std::vector<SubjectPlot> subject_plots;
  for (size_t k = 0; k < study.subjects.size(); ++k) subject_plots.push_back(PlotSubject(study, k, plots_dir, &plots));
  const std::string conditions_missing = PlotConditions(study, plots_dir, &plots);
  RunGnuplot(plots, plots_dir.string(), &result, &notes);

  const size_t n_complete = study.RowsWhere("complete");
  std::ostringstream html;
  html << HeadHtml(study, n_complete) << RowsHtml(study);
  html << "<h2 id=\"subjects\">Shape asymmetry per subject</h2>\n<p>procrustes_asym of every frame over time, one line per complete video "
          "of the subject.</p>\n";
  for (size_t k = 0; k < study.subjects.size(); ++k) {
    html << "<h3>" << HtmlEscaped(study.subjects[k]) << "</h3>\n";
    html << PlotOrWhyNot("subject_" + std::to_string(k + 1), subject_plots[k].missing, plots_dir, result, notes);
    for (const std::string& left_out : subject_plots[k].left_out) html << "<p><em>Not plotted: " << HtmlEscaped(left_out) << "</em></p>\n";
  }
  html << "<h2 id=\"conditions\">Shape asymmetry by condition</h2>\n<p>Each subject's mean procrustes_asym per condition (the mean of its "
          "videos' means), subjects as lines: the data of the condition contrasts below.</p>\n";
  html << PlotOrWhyNot("conditions", conditions_missing, plots_dir, result, notes);
  html << StatisticsSectionHtml(dir, n_complete);
  html << "</body></html>\n";
  result.html = (fs::path(dir) / "report.html").string();
  WriteHtmlFile(result.html, html.str());
  for (size_t i = 0; i < notes.size(); ++i) result.note += (i ? "; " : "") + notes[i];
  return result;
}

}  // namespace hemiface::cli
